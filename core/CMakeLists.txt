# core: pure math on Eigen (no I/O, no OpenCV), the plain data types every
# module shares, and a small std-only thread pool.
file(GLOB LCTRACK_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(lctrack_core STATIC ${LCTRACK_CORE_SOURCES})
# Headers are included by module: "core/se3.hpp", "lctrack/version.hpp";
# installed under include/lctrack (the top-level CMakeLists.txt, "Install").
target_include_directories(lctrack_core PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}>
                                               $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/generated>
                                               $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/lctrack>)
target_link_libraries(lctrack_core PUBLIC Eigen3::Eigen Threads::Threads)
