# bench_render: the renderer on the seed piston scenario and on a generated
# piston-like mesh set (see bench_render.cpp). The mesh generators are shared
# with the render tests (lctrack_test_scenes).
add_executable(bench_render bench_render.cpp)
target_link_libraries(bench_render PRIVATE lctrack_render lctrack_scenarios lctrack_test_scenes opencv_core
                                           opencv_calib3d benchmark::benchmark_main)
