# core: pure math on Eigen (no I/O, no OpenCV), the plain data types every
# module shares, and a small std-only thread pool.
file(GLOB LCTRACK_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(lctrack_core STATIC ${LCTRACK_CORE_SOURCES})
target_include_directories(lctrack_core PUBLIC ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(lctrack_core PUBLIC Eigen3::Eigen Threads::Threads)
