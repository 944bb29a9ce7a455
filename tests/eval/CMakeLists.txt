# Tests of eval/ (label eval): statistics, report.json, figures and plots.
file(GLOB LCTRACK_EVAL_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(eval_tests ${LCTRACK_EVAL_TESTS})
target_link_libraries(eval_tests PRIVATE lctrack_eval lctrack_catch_main opencv_calib3d)
target_compile_definitions(eval_tests PRIVATE LCTRACK_TEST_TMP="${LCTRACK_TEST_TMP}")
catch_discover_tests(eval_tests PROPERTIES LABELS eval)
target_compile_definitions(eval_tests PRIVATE LCTRACK_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
