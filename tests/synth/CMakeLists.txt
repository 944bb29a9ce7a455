file(GLOB LCTRACK_SYNTH_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(synth_tests ${LCTRACK_SYNTH_TESTS})
target_link_libraries(synth_tests PRIVATE lctrack_synth lctrack_render lctrack_scenarios lctrack_catch_main)
target_compile_definitions(synth_tests PRIVATE LCTRACK_TEST_TMP="${LCTRACK_TEST_TMP}"
                                               LCTRACK_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                               )
catch_discover_tests(synth_tests PROPERTIES LABELS synth)

# Command-line contract of `lctrack synth`: bad flags exit 2.
set(expect_exit ${CMAKE_SOURCE_DIR}/tests/apps/expect_exit.sh)
set(piston ${CMAKE_SOURCE_DIR}/scenarios/piston/scenario.json)
set(synth_out ${LCTRACK_TEST_TMP}/synth-cli)
add_test(NAME synth.cli.size_zero COMMAND ${expect_exit} 2 $<TARGET_FILE:lctrack> synth --scenario ${piston} --out ${synth_out}/a --size 0x240)
add_test(NAME synth.cli.unknown_preset COMMAND ${expect_exit} 2 $<TARGET_FILE:lctrack> synth --scenario ${piston} --out ${synth_out}/b --preset no-such-preset)
add_test(NAME synth.cli.frames_zero COMMAND ${expect_exit} 2 $<TARGET_FILE:lctrack> synth --scenario ${piston} --out ${synth_out}/c --frames 0)
add_test(NAME synth.cli.missing_scenario COMMAND ${expect_exit} 2 $<TARGET_FILE:lctrack> synth --scenario ${synth_out}/none.json --out ${synth_out}/d)
add_test(NAME synth.cli.bad_shard COMMAND ${expect_exit} 2 $<TARGET_FILE:lctrack> synth --scenario ${piston} --out ${synth_out}/e --shard 3/2)
add_test(NAME synth.cli.writes_sequence COMMAND $<TARGET_FILE:lctrack> synth --scenario ${piston} --out ${synth_out}/ok --frames 2 --size 160x120 --force)
set_tests_properties(synth.cli.size_zero synth.cli.unknown_preset synth.cli.frames_zero synth.cli.missing_scenario
                     synth.cli.bad_shard synth.cli.writes_sequence PROPERTIES LABELS synth)
set_tests_properties(synth.cli.writes_sequence PROPERTIES PASS_REGULAR_EXPRESSION "wrote 2 of 2 frames")

# `lctrack synth --depth` writes depth0/ and depth1/ (16-bit PNGs) and depth_scale_mm_i in calib.yaml.
add_test(NAME synth.cli.depth
         COMMAND ${CMAKE_COMMAND} -DLCTRACK=$<TARGET_FILE:lctrack> -DSRC=${CMAKE_SOURCE_DIR} -DTMP=${synth_out}/depth
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/synth_depth_cli.cmake)
set_tests_properties(synth.cli.depth PROPERTIES LABELS synth)

# A synth killed with SIGKILL: track and eval refuse the directory (exit 2),
# `synth --resume` completes it byte for byte as an uninterrupted run.
add_test(NAME synth.cli.kill_resume
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/synth_kill_resume.sh $<TARGET_FILE:lctrack> ${CMAKE_SOURCE_DIR} ${synth_out}/kill_resume)
set_tests_properties(synth.cli.kill_resume PROPERTIES LABELS synth TIMEOUT 300)

# `lctrack export-bop` on a dressed 640x480 stereo sequence (clutter, two
# distractor arms): every visible label pixel must lie in its link's
# silhouette rendered alone (the export checks it and exits 1 otherwise; a
# region-of-interest render once broke it at 1 pixel of frame 44).
add_test(NAME synth.cli.export_bop_dressed
         COMMAND bash -c "set -e; rm -rf \"$2\"; \"$1\" synth --scenario \"$3\" --out \"$2/seq\" --frames 60 --size 640x480 --background clutter --distractors 2 --force >/dev/null; \"$1\" export-bop --sequence \"$2/seq\" --out \"$2/bop\"; test -f \"$2/bop/test/000002/mask_visib/000059_000003.png\""
                 _ $<TARGET_FILE:lctrack> ${synth_out}/export_bop ${piston})
set_tests_properties(synth.cli.export_bop_dressed PROPERTIES LABELS synth PASS_REGULAR_EXPRESSION "2 scene\\(s\\) 000001..000002, 60 images each")
# Two shards of one sequence started together into one folder: the second
# waits for the first one's scenario.json instead of refusing the folder; a
# stale starting manifest is refused at once; --resume keeps a running
# process's temporaries.
add_test(NAME synth.cli.shards_start_together
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/synth_shards_start_together.sh $<TARGET_FILE:lctrack> ${CMAKE_SOURCE_DIR}
                 ${synth_out}/shards_start_together)
set_tests_properties(synth.cli.shards_start_together PROPERTIES LABELS synth TIMEOUT 120)
