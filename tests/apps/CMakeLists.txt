# Command-line contract of apps/ (label apps): help, version, and CLI11 parse
# errors mapped to exit 2.
set(expect_exit ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.sh)
add_test(NAME cli.help COMMAND ${expect_exit} 0 $<TARGET_FILE:lctrack> --help)
add_test(NAME cli.version COMMAND ${expect_exit} 0 $<TARGET_FILE:lctrack> --version)
add_test(NAME cli.no_subcommand_is_usage_error COMMAND ${expect_exit} 2 $<TARGET_FILE:lctrack>)
add_test(NAME cli.unknown_flag_is_usage_error COMMAND ${expect_exit} 2 $<TARGET_FILE:lctrack> --no-such-flag)
set_tests_properties(cli.version PROPERTIES PASS_REGULAR_EXPRESSION "lctrack [0-9]+\\.[0-9]+\\.[0-9]+")
set_tests_properties(cli.help cli.version cli.no_subcommand_is_usage_error cli.unknown_flag_is_usage_error
                     PROPERTIES LABELS apps)

# The bad-input catalogue (bad_inputs/cases.tsv, issue 14): one CTest test
# per case, after one fixture run that synthesises and tracks a tiny
# sequence and writes the mutated inputs (bad_inputs/make_fixtures.py).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
set(bad_inputs ${CMAKE_CURRENT_SOURCE_DIR}/bad_inputs)
set(bad_inputs_fx ${LCTRACK_TEST_TMP}/bad_inputs/fx)
set(bad_inputs_scratch ${LCTRACK_TEST_TMP}/bad_inputs/cases)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${bad_inputs}/cases.tsv)
add_test(NAME bad_inputs.fixtures
         COMMAND ${Python3_EXECUTABLE} ${bad_inputs}/make_fixtures.py $<TARGET_FILE:lctrack> ${PROJECT_SOURCE_DIR} ${bad_inputs_fx})
set_tests_properties(bad_inputs.fixtures PROPERTIES FIXTURES_SETUP bad_inputs LABELS apps TIMEOUT 300)
# Read as text and split by hand: a CMake list would treat '[', ']' and ';'
# in a case's fields as list syntax and silently drop the cases after them.
file(READ ${bad_inputs}/cases.tsv bad_inputs_text)
string(REGEX REPLACE "[][;]" "_" bad_inputs_text "${bad_inputs_text}")
string(REPLACE "\n" ";" bad_input_lines "${bad_inputs_text}")
set(bad_input_cases 0)
foreach(line IN LISTS bad_input_lines)
  if(NOT line MATCHES "^[^#\t][^\t]*\t")
    continue()
  endif()
  math(EXPR bad_input_cases "${bad_input_cases} + 1")
  string(REGEX MATCH "^[^\t]+" case "${line}")
  add_test(NAME bad_inputs.${case}
           COMMAND ${bad_inputs}/run_case.sh ${bad_inputs}/cases.tsv ${case} $<TARGET_FILE:lctrack>
                   ${PROJECT_SOURCE_DIR} ${bad_inputs_fx} ${bad_inputs_scratch})
  set_tests_properties(bad_inputs.${case} PROPERTIES FIXTURES_REQUIRED bad_inputs LABELS apps TIMEOUT 150)
endforeach()
# ASan reserves terabytes of virtual address space for its shadow memory, so
# a case that limits it (ulimit -v) cannot start under ASan; it runs in the
# Release stage.
if(LCTRACK_SANITIZE MATCHES "address")
  set_tests_properties(bad_inputs.env.threads_cannot_start PROPERTIES DISABLED TRUE)
endif()
# Every case line became a test: counted again outside CMake.
add_test(NAME bad_inputs.catalogue_complete
         COMMAND ${bad_inputs}/count_cases.sh ${bad_inputs}/cases.tsv ${bad_input_cases})
set_tests_properties(bad_inputs.catalogue_complete PROPERTIES LABELS apps)

# Meshes from other tools (issue 15): the piston with a PLY in millimetres
# (mesh_transform) and a .gltf with an external .bin, synthesised, tracked
# from its own self-contained sequence and evaluated.
add_test(NAME meshes.piston_ply_mm_gltf_bin_e2e
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/meshes/e2e_piston_meshes.sh $<TARGET_FILE:lctrack> ${PROJECT_SOURCE_DIR}
                 ${LCTRACK_TEST_TMP}/meshes_e2e)
set_tests_properties(meshes.piston_ply_mm_gltf_bin_e2e PROPERTIES LABELS apps TIMEOUT 600)

# URDF import (issue 15): the piston written by hand as a URDF tracks as the
# native piston does, every joint's rms within 0.01 deg.
add_test(NAME urdf.piston_tracks_as_native
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/urdf/e2e_piston_urdf.sh $<TARGET_FILE:lctrack> ${PROJECT_SOURCE_DIR}
                 ${LCTRACK_TEST_TMP}/urdf_e2e)
set_tests_properties(urdf.piston_tracks_as_native PROPERTIES LABELS apps TIMEOUT 600)
# The README's walkthrough "Your own mechanism" (scripts/own_mechanism.sh), as written.
add_test(NAME walkthrough.own_mechanism
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/urdf/walkthrough_test.sh $<TARGET_FILE:lctrack> ${PROJECT_SOURCE_DIR}
                 ${LCTRACK_TEST_TMP}/own_mechanism)
set_tests_properties(walkthrough.own_mechanism PROPERTIES LABELS apps TIMEOUT 600)

# Datasets at scale (issue 17): `lctrack dataset plan` run for real with GNU
# parallel (killed, damaged and unstarted jobs redone by a second run); the
# Slurm array script's task -> job mapping without a cluster; a real
# single-node Slurm when one can be started here (skipped, saying why, when
# it cannot: exit 77).
add_test(NAME dataset.parallel_e2e
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/dataset/parallel_e2e.sh $<TARGET_FILE:lctrack> ${PROJECT_SOURCE_DIR}
                 ${LCTRACK_TEST_TMP}/dataset_parallel)
add_test(NAME dataset.slurm_mapping
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/dataset/slurm_mapping.sh $<TARGET_FILE:lctrack> ${PROJECT_SOURCE_DIR}
                 ${LCTRACK_TEST_TMP}/dataset_slurm_mapping)
add_test(NAME dataset.slurm_single_node
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/dataset/slurm_single_node.sh $<TARGET_FILE:lctrack> ${PROJECT_SOURCE_DIR}
                 ${LCTRACK_TEST_TMP}/dataset_slurm_node)
set_tests_properties(dataset.parallel_e2e dataset.slurm_mapping dataset.slurm_single_node PROPERTIES LABELS apps TIMEOUT 300)
set_tests_properties(dataset.slurm_single_node PROPERTIES SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
