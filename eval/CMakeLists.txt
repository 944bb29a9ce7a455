# eval: metrics against ground truth, report.json, plots, accuracy gates
# (lctrack_eval; reads track.json, needs nothing of tracker/).
file(GLOB LCTRACK_EVAL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(lctrack_eval STATIC ${LCTRACK_EVAL_SOURCES})
target_link_libraries(lctrack_eval PUBLIC lctrack_core opencv_core opencv_imgproc opencv_imgcodecs)
if(TARGET lctrack_scenarios)
  target_link_libraries(lctrack_eval PUBLIC lctrack_scenarios)
endif()
