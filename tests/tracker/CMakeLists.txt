# Tests of tracker/ segmentation and correspondences (label tracker):
# synthetic cluttered images drawn with OpenCV, known ground-truth masks.
if(NOT TARGET lctrack_tracker)
  return()
endif()
add_executable(tracker_tests
  segmentation_test.cpp
  correspondences_test.cpp
)
target_link_libraries(tracker_tests PRIVATE lctrack_tracker lctrack_catch_main)
catch_discover_tests(tracker_tests PROPERTIES LABELS tracker)
