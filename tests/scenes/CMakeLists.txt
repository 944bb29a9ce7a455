# lctrack_test_scenes: the scene generators the tests and the benchmarks share
# (generated meshes and a CPU reference rasteriser, the seed scenarios ready to
# render, synthetic cluttered crank images), so that bench/ compiles no test file.
add_library(lctrack_test_scenes STATIC test_scenes.cpp)
target_link_libraries(lctrack_test_scenes PUBLIC lctrack_render opencv_core opencv_imgproc PRIVATE opencv_calib3d)
if(TARGET lctrack_scenarios)
  target_sources(lctrack_test_scenes PRIVATE seed_scenes.cpp)
  target_link_libraries(lctrack_test_scenes PUBLIC lctrack_scenarios)
  target_compile_definitions(lctrack_test_scenes PRIVATE LCTRACK_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endif()
