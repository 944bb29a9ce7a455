# tracker: sequence reader, segmentation (eq. 8-9), contour correspondences,
# the per-frame tracking loop, debug dumps.
file(GLOB LCTRACK_TRACKER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(LCTRACK_TRACKER_SOURCES)
  add_library(lctrack_tracker STATIC ${LCTRACK_TRACKER_SOURCES})
  target_link_libraries(lctrack_tracker PUBLIC lctrack_core opencv_core opencv_imgproc opencv_imgcodecs
                                               opencv_calib3d Threads::Threads)
  foreach(lib lctrack_scenarios lctrack_render)
    if(TARGET ${lib})
      target_link_libraries(lctrack_tracker PUBLIC ${lib})
    endif()
  endforeach()
endif()
