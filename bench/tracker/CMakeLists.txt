# bench_tracker: segmentation (eq. 8-9) and contour correspondences on a
# synthetic 640x480 cluttered frame. Figures and commands: BENCHMARKS.md.
if(NOT TARGET lctrack_tracker)
  return()
endif()
add_executable(bench_tracker bench_tracker.cpp)
target_link_libraries(bench_tracker PRIVATE lctrack_tracker lctrack_test_scenes benchmark::benchmark_main)
