# CI accuracy gates (label `gate`) and the full-length paper sequences (label
# `long`, not in CI: scripts/test.sh --long). Each gate runs the real CLI:
# synth -> mesh-defects model -> track soft --compare-hard -> track off ->
# eval --gate --compare (gate_run.sh); the thresholds are the scenario files'.
# Scratch folders: ${LCTRACK_TEST_TMP}/gates/NAME (kept for inspection).
add_executable(gate_offset_joint offset_joint.cpp)
target_link_libraries(gate_offset_joint PRIVATE lctrack_scenarios)
add_executable(gate_shift_scenario shift_scenario.cpp)
target_link_libraries(gate_shift_scenario PRIVATE lctrack_scenarios)

set(gate_run ${CMAKE_CURRENT_SOURCE_DIR}/gate_run.sh)
set(gate_tmp ${LCTRACK_TEST_TMP}/gates)
set(scen ${CMAKE_SOURCE_DIR}/scenarios)
# Dressing of every reduced gate: cluttered background, image noise.
set(dressing --background clutter --noise 3)

# NAME SCENARIO PRESET FRAMES SIZE LABEL [extra synth flags...]
function(lctrack_gate name scenario preset frames size label)
  add_test(NAME ${name}
           COMMAND ${gate_run} $<TARGET_FILE:lctrack> ${gate_tmp}/${name} ${scenario} ${preset} ${frames} ${size}
                   ${ARGN})
  set_tests_properties(${name} PROPERTIES LABELS ${label})
  if(label STREQUAL "long")
    set_tests_properties(${name} PROPERTIES TIMEOUT 7200)
  else()
    set_tests_properties(${name} PROPERTIES TIMEOUT 600)
  endif()
endfunction()

lctrack_gate(gate.piston ${scen}/piston/scenario.json - 100 320x240 gate ${dressing})
lctrack_gate(gate.crank3 ${scen}/crank3/scenario.json - 100 320x240 gate ${dressing})
lctrack_gate(gate.pantograph_free ${scen}/pantograph/scenario.json pantograph-free 100 320x240 gate ${dressing})
# With depth images (synth --depth) and the depth modality, which the track
# then uses by default: the same sequence as gate.pantograph_free.
lctrack_gate(gate.pantograph_free_depth ${scen}/pantograph/scenario.json pantograph-free-depth 100 320x240 gate ${dressing}
             --depth)
# Fast motion (up to 46 px per frame): at 640x480, since the contour's motion in
# pixels is what the tracker must follow; the crank at 66 deg per frame
# from rest, and swinging +-165 deg every 15 frames (two periods).
lctrack_gate(gate.piston_fast ${scen}/piston/scenario.json piston-fast 20 640x480 gate ${dressing})
lctrack_gate(gate.piston_swing_fast ${scen}/piston/scenario.json piston-swing-fast 30 640x480 gate ${dressing})
# Leave and return (the loss issue's re-detection): out of view for frames
# 10-29, back with the crank 120 deg further; the lost flag's honesty, the
# recovery within 3 frames and the angles of the frames not lost. At
# 640x480: at 320x240 the mesh-defects model's return frame ends 5 deg off.
lctrack_gate(gate.piston_leave_return ${scen}/piston/scenario.json piston-leave-return 40 640x480 gate ${dressing})
# The fast profile (track --profile fast) on three of the gates above, with
# their thresholds: it holds those three (and crank3's, pantograph-free-depth's,
# piston-fast's, piston-swing-fast's), not pantograph-plane's lost frames
# (BENCHMARKS.md "The fast profile").
lctrack_gate(gate.piston.fast_profile ${scen}/piston/scenario.json - 100 320x240 gate ${dressing} --track --profile fast)
lctrack_gate(gate.pantograph_free.fast_profile ${scen}/pantograph/scenario.json pantograph-free 100 320x240 gate ${dressing}
             --track --profile fast)
lctrack_gate(gate.piston_leave_return.fast_profile ${scen}/piston/scenario.json piston-leave-return 40 640x480 gate
             ${dressing} --track --profile fast)

# pantograph-plane: the last 185 of its 585 frames (400..584: stretched and
# squeezed along the plane, then still behind the moving hand from 485 on),
# so the gate covers the occluded end.
add_test(NAME gate.pantograph_plane.scenario
         COMMAND $<TARGET_FILE:gate_shift_scenario> ${scen}/pantograph/scenario.json pantograph-plane 400
                 ${gate_tmp}/pantograph_plane_end.json)
set_tests_properties(gate.pantograph_plane.scenario PROPERTIES LABELS gate FIXTURES_SETUP pantograph_plane_end)
lctrack_gate(gate.pantograph_plane ${gate_tmp}/pantograph_plane_end.json - 185 320x240 gate ${dressing})
set_tests_properties(gate.pantograph_plane PROPERTIES FIXTURES_REQUIRED pantograph_plane_end)

# A gate can fail: the truth with the crank 10 deg off makes eval --gate exit 3.
add_test(NAME gate.wrong_track_misses
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/gate_wrong_track.sh $<TARGET_FILE:lctrack>
                 $<TARGET_FILE:gate_offset_joint> ${gate_tmp}/wrong_track ${scen}/piston/scenario.json)
# Also label eval: it is the exit-code test of `lctrack eval --gate` (a few seconds).
set_tests_properties(gate.wrong_track_misses PROPERTIES LABELS "gate;eval" TIMEOUT 300)

# The paper's sequences at full length and 640x480 (label long).
lctrack_gate(long.piston ${scen}/piston/scenario.json piston 730 640x480 long)
lctrack_gate(long.pantograph_free ${scen}/pantograph/scenario.json pantograph-free 250 640x480 long)
lctrack_gate(long.pantograph_free_depth ${scen}/pantograph/scenario.json pantograph-free-depth 250 640x480 long --depth)
lctrack_gate(long.pantograph_plane ${scen}/pantograph/scenario.json pantograph-plane 585 640x480 long)
