# render/ tests: real OSMesa contexts, real images, a CPU reference rasteriser.
add_executable(test_render renderer_test.cpp context_test.cpp test_scenes.cpp)
target_link_libraries(test_render PRIVATE lctrack_render lctrack_catch_main opencv_core
                                          opencv_calib3d opencv_imgcodecs)
target_compile_definitions(test_render PRIVATE LCTRACK_TEST_TMP="${LCTRACK_TEST_TMP}")
catch_discover_tests(test_render PROPERTIES LABELS render)
