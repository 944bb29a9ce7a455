# scenarios/: formats, loaders, seed mechanisms, ground truth, DOF, mesh defects.
file(GLOB LCTRACK_SCENARIOS_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(scenarios_tests ${LCTRACK_SCENARIOS_TESTS})
target_link_libraries(scenarios_tests PRIVATE lctrack_scenarios lctrack_catch_main opencv_core opencv_calib3d opencv_imgcodecs opencv_imgproc)
target_compile_definitions(scenarios_tests PRIVATE
  LCTRACK_SOURCE_DIR="${CMAKE_SOURCE_DIR}" LCTRACK_TEST_TMP="${LCTRACK_TEST_TMP}")
catch_discover_tests(scenarios_tests PROPERTIES LABELS scenarios)

# The `lctrack dof` command on the four seed scenarios, and exit 2 on a broken file.
if(TARGET lctrack)
  foreach(name piston crank3 pantograph fourbar)
    add_test(NAME scenarios.cli.dof_${name}
             COMMAND $<TARGET_FILE:lctrack> dof --scenario ${CMAKE_SOURCE_DIR}/scenarios/${name}/scenario.json)
    set_tests_properties(scenarios.cli.dof_${name} PROPERTIES LABELS scenarios
                         PASS_REGULAR_EXPRESSION "numeric DOF: 1 ")
    add_test(NAME scenarios.cli.dof_json_${name}
             COMMAND $<TARGET_FILE:lctrack> dof --json --scenario ${CMAKE_SOURCE_DIR}/scenarios/${name}/scenario.json)
    set_tests_properties(scenarios.cli.dof_json_${name} PROPERTIES LABELS scenarios
                         PASS_REGULAR_EXPRESSION "\"numeric_dof\": 1")
  endforeach()
  set(broken ${CMAKE_CURRENT_SOURCE_DIR}/data/broken_scenario.json)
  add_test(NAME scenarios.cli.dof_broken_exit_2
           COMMAND ${CMAKE_SOURCE_DIR}/tests/apps/expect_exit.sh 2 $<TARGET_FILE:lctrack> dof --scenario ${broken})
  add_test(NAME scenarios.cli.dof_broken_message
           COMMAND $<TARGET_FILE:lctrack> dof --scenario ${broken})
  set_tests_properties(scenarios.cli.dof_broken_message PROPERTIES LABELS scenarios WILL_FAIL FALSE
                       PASS_REGULAR_EXPRESSION "broken_scenario.json: mechanism.links\\[1\\].joint.axis: expected a non-zero direction")
  set_tests_properties(scenarios.cli.dof_broken_exit_2 PROPERTIES LABELS scenarios)
  add_test(NAME scenarios.cli.mesh_defects
           COMMAND ${CMAKE_COMMAND} -DLCTRACK=$<TARGET_FILE:lctrack> -DSRC=${CMAKE_SOURCE_DIR} -DTMP=${LCTRACK_TEST_TMP}/mesh_defects_cli
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/mesh_defects_cli.cmake)
  set_tests_properties(scenarios.cli.mesh_defects PROPERTIES LABELS scenarios)
endif()

# The seed mechanisms' generated files are what lctrack-meshgen writes now.
foreach(dir piston crank3 fourbar pantograph pantograph/stages4)
  string(REPLACE "/" "_" name ${dir})
  add_test(NAME scenarios.meshgen_reproduces_${name}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/meshgen_reproduces.sh $<TARGET_FILE:lctrack-meshgen>
                   ${CMAKE_SOURCE_DIR}/scenarios/${dir} ${LCTRACK_TEST_TMP}/meshgen_${name})
  set_tests_properties(scenarios.meshgen_reproduces_${name} PROPERTIES LABELS scenarios)
endforeach()
