# synth: motion laws → ground-truth states, scene dressing, stereo rendering,
# the sequence writer.
file(GLOB LCTRACK_SYNTH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(lctrack_synth STATIC ${LCTRACK_SYNTH_SOURCES})
target_link_libraries(lctrack_synth PUBLIC lctrack_core opencv_core opencv_imgproc opencv_imgcodecs opencv_calib3d
                                           Threads::Threads)
foreach(lib lctrack_scenarios lctrack_render)
  if(TARGET ${lib})
    target_link_libraries(lctrack_synth PUBLIC ${lib})
  endif()
endforeach()
