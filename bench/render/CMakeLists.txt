# bench_render: the renderer on the seed piston scenario and on a generated
# piston-like mesh set (see bench_render.cpp). The mesh generators are shared
# with the render tests.
add_executable(bench_render bench_render.cpp ${CMAKE_SOURCE_DIR}/tests/render/test_scenes.cpp
                            ${CMAKE_SOURCE_DIR}/tests/render/seed_scenes.cpp)
target_include_directories(bench_render PRIVATE ${CMAKE_SOURCE_DIR}/tests/render)
target_compile_definitions(bench_render PRIVATE LCTRACK_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_link_libraries(bench_render PRIVATE lctrack_render lctrack_scenarios opencv_core opencv_calib3d
                                           benchmark::benchmark_main)
