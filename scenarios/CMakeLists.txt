# scenarios: mechanism and scenario files (JSON + meshes: glTF, OBJ, PLY, STL; URDF import) and every file
# format of the contract (scenarios, meshes, state files, calib.yaml).
file(GLOB LCTRACK_SCENARIOS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(lctrack_scenarios STATIC ${LCTRACK_SCENARIOS_SOURCES})
target_link_libraries(lctrack_scenarios PUBLIC lctrack_core nlohmann_json::nlohmann_json opencv_core
                      PRIVATE TinyGLTF::TinyGLTF opencv_imgcodecs opencv_imgproc urdfdom::urdfdom_model)

# lctrack-meshgen: regenerates the seed mechanisms' meshes (and the engine /
# lazy-tongs mechanism files) from the dimension files beside them.
add_executable(lctrack-meshgen tools/meshgen.cpp)
target_link_libraries(lctrack-meshgen PRIVATE lctrack_scenarios)
