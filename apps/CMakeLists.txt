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
# install (DATADIR/lctrack, found from the executable's BINDIR) or, for a
# build tree, in this source tree.
file(RELATIVE_PATH lctrack_data_from_bin ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_DATADIR}/lctrack)
target_compile_definitions(lctrack PRIVATE LCTRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                           LCTRACK_DATA_FROM_BIN="${lctrack_data_from_bin}")
