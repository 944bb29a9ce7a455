# tracker: sequence reader, segmentation (eq. 8-9), contour correspondences,
# the per-frame tracking loop, debug dumps. tracker/eval/ is its own library
# (lctrack_eval: metrics, reports, plots, gates).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/eval/CMakeLists.txt)
  add_subdirectory(eval)
endif()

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
