# The `lctrack` executable: main.cpp plus one cmd_*.cpp per subcommand.
file(GLOB LCTRACK_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_executable(lctrack main.cpp ${LCTRACK_APP_SOURCES})
target_link_libraries(lctrack PRIVATE CLI11::CLI11 lctrack_core)
foreach(lib lctrack_scenarios lctrack_render lctrack_synth lctrack_tracker lctrack_eval)
  if(TARGET ${lib})
    target_link_libraries(lctrack PRIVATE ${lib})
  endif()
endforeach()
# `lctrack demo` finds the seed scenarios in the working directory, in an
# install (BIN/../share/lctrack) or, for a build tree, in this source tree.
target_compile_definitions(lctrack PRIVATE LCTRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                           LCTRACK_INSTALL_DATADIR="${CMAKE_INSTALL_DATADIR}/lctrack")
