# Tests of tracker/ (label tracker): segmentation and correspondences on
# synthetic cluttered images drawn with OpenCV (known ground-truth masks); the
# sequence reader and the tracking loop on sequences rendered in the test from
# the piston scenario and its ground truth (which the tracker never sees); one
# run end to end through `lctrack synth` / `mesh-defects` / `track`.
if(NOT TARGET lctrack_tracker)
  return()
endif()
add_executable(tracker_tests
  segmentation_test.cpp
  correspondences_test.cpp
  segmentation_frame_test.cpp
  sequence_test.cpp
  track_sequence_test.cpp
  cli_end_to_end_test.cpp
  modality_test.cpp
  depth_modality_test.cpp
  depth_sequence_test.cpp
  round_extrapolation_test.cpp
  region_modality_test.cpp
)
target_link_libraries(tracker_tests PRIVATE lctrack_tracker lctrack_synth lctrack_test_scenes lctrack_catch_main)
target_compile_definitions(tracker_tests PRIVATE
  LCTRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  LCTRACK_TRACKER_TMP="${LCTRACK_TEST_TMP}/tracker"
  LCTRACK_EXE="$<TARGET_FILE:lctrack>")
add_dependencies(tracker_tests lctrack)
catch_discover_tests(tracker_tests PROPERTIES LABELS tracker)
