# Tests of the tracking loop (label tracker): sequences rendered in the test
# from the piston scenario and its ground truth (which the tracker never
# sees), and one end to end through `lctrack synth` / `mesh-defects` / `track`.
if(NOT TARGET lctrack_tracker)
  return()
endif()
add_executable(tracking_tests track_sequence_test.cpp sequence_test.cpp cli_end_to_end_test.cpp modality_test.cpp
               segmentation_frame_test.cpp)
target_link_libraries(tracking_tests PRIVATE lctrack_tracker lctrack_synth lctrack_catch_main)
target_compile_definitions(tracking_tests PRIVATE
  LCTRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  LCTRACK_TRACKING_TMP="${LCTRACK_TEST_TMP}/tracking"
  LCTRACK_EXE="$<TARGET_FILE:lctrack>")
add_dependencies(tracking_tests lctrack)
catch_discover_tests(tracking_tests PROPERTIES LABELS tracker)
