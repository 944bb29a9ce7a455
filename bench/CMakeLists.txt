# Google Benchmark micro-benchmarks, one executable per module (bench_core,
# bench_render, ...). Figures and the commands that reproduce them: BENCHMARKS.md.
foreach(dir core scenarios render synth tracker)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
