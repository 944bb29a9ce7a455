file(GLOB LCTRACK_SYNTH_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(synth_tests ${LCTRACK_SYNTH_TESTS})
target_link_libraries(synth_tests PRIVATE lctrack_synth lctrack_catch_main)
target_compile_definitions(synth_tests PRIVATE LCTRACK_TEST_TMP="${LCTRACK_TEST_TMP}"
                                               LCTRACK_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                               )
catch_discover_tests(synth_tests PROPERTIES LABELS synth)
