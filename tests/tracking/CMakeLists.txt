# Tests of the tracking loop (label tracker): sequences rendered in the test
# from the piston scenario and its ground truth (which the tracker never sees).
if(NOT TARGET lctrack_tracker)
  return()
endif()
add_executable(tracking_tests track_sequence_test.cpp sequence_test.cpp)
target_link_libraries(tracking_tests PRIVATE lctrack_tracker lctrack_catch_main)
target_compile_definitions(tracking_tests PRIVATE
  LCTRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  LCTRACK_TRACKING_TMP="${LCTRACK_TEST_TMP}/tracking")
catch_discover_tests(tracking_tests PROPERTIES LABELS tracker)
