# render/ tests: real OSMesa contexts, real images, a CPU reference rasteriser.
set(LCTRACK_RENDER_TEST_SOURCES renderer_test.cpp context_test.cpp culling_test.cpp link_models_test.cpp
                                 mesh_simplify_test.cpp)
# The seed mechanisms' meshes come through scenarios/ when it is built.
if(TARGET lctrack_scenarios)
  list(APPEND LCTRACK_RENDER_TEST_SOURCES seed_mechanisms_test.cpp textured_gltf_test.cpp)
endif()
add_executable(test_render ${LCTRACK_RENDER_TEST_SOURCES})
target_link_libraries(test_render PRIVATE lctrack_render lctrack_test_scenes lctrack_catch_main opencv_core
                                          opencv_calib3d opencv_imgcodecs)
if(TARGET lctrack_scenarios)
  target_link_libraries(test_render PRIVATE lctrack_scenarios)
  target_compile_definitions(test_render PRIVATE LCTRACK_HAVE_SCENARIOS)
endif()
target_compile_definitions(test_render PRIVATE LCTRACK_SOURCE_DIR="${CMAKE_SOURCE_DIR}" LCTRACK_TEST_TMP="${LCTRACK_TEST_TMP}")
catch_discover_tests(test_render TEST_SPEC "~[memory]" PROPERTIES LABELS render)
# [memory] measures resident memory: under ASan, freed blocks wait in its
# quarantine (up to 256 MB) and would count, so that test runs without one.
catch_discover_tests(test_render TEST_SPEC "[memory]" PROPERTIES LABELS render
                     ENVIRONMENT_MODIFICATION "ASAN_OPTIONS=string_append::quarantine_size_mb=0")
