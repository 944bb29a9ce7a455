# render: GL context (OSMesa behind render::GlContext), mesh upload, the
# colour / link-id / depth / surface-point renderer.
file(GLOB LCTRACK_RENDER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(lctrack_render STATIC ${LCTRACK_RENDER_SOURCES})
target_include_directories(lctrack_render PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}>)
target_link_libraries(lctrack_render PUBLIC lctrack_core opencv_core PRIVATE opencv_imgproc PkgConfig::OSMESA)
