# libFuzzer harnesses of every loader (-DLCTRACK_FUZZ=ON, clang; see
# docs/reliability.md). Each harness is an executable fuzz_NAME; the CTest
# test fuzz.NAME (label fuzz) runs it for LCTRACK_FUZZ_SECONDS, seeded with
# the project's own files and the bad-input catalogue's fixtures. A finding
# fails the test and leaves its input in the test's work folder.
set(LCTRACK_FUZZ_SECONDS 60 CACHE STRING "Seconds of each fuzz.* smoke test")
set(fx ${LCTRACK_TEST_TMP}/bad_inputs/fx)
set(src ${PROJECT_SOURCE_DIR})

function(lctrack_fuzzer name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "LIBRARY" "SEEDS")
  if(NOT arg_LIBRARY)
    set(arg_LIBRARY lctrack_scenarios)
  endif()
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE ${arg_LIBRARY})
  target_compile_definitions(fuzz_${name} PRIVATE LCTRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  add_test(NAME fuzz.${name}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.sh $<TARGET_FILE:fuzz_${name}> ${LCTRACK_FUZZ_SECONDS}
                   ${LCTRACK_TEST_TMP}/fuzz/${name} ${arg_SEEDS})
  set_tests_properties(fuzz.${name} PROPERTIES LABELS fuzz FIXTURES_REQUIRED bad_inputs
                       TIMEOUT 600)
endfunction()

# Seeds: globs, expanded by run_fuzz.sh (the fixtures exist only at test time).
lctrack_fuzzer(scenario SEEDS "${src}/scenarios/*/scenario.json" "${src}/scenarios/*/mechanism.json"
               "${src}/tests/scenarios/data/*.json" "${fx}/scen/*.json" "${fx}/mech/*.json")
lctrack_fuzzer(gltf SEEDS "${src}/scenarios/piston/meshes/*.glb" "${fx}/scen/meshes/*.gl*" "${fx}/scen/meshes/ext/*.gltf")
lctrack_fuzzer(mesh SEEDS "${fx}/mesh_seeds/*" "${fx}/scen/meshes/*.obj" "${fx}/scen/meshes/*.ply" "${fx}/scen/meshes/*.stl")
lctrack_fuzzer(calib SEEDS "${fx}/*/calib.yaml" "${fx}/*/intrinsics.yml" "${fx}/*/extrinsics.yml")
lctrack_fuzzer(state SEEDS "${fx}/*/init.json" "${fx}/*/gt.json")
lctrack_fuzzer(track_json SEEDS "${fx}/track/track.json" "${fx}/tracks/*.json")
lctrack_fuzzer(frames LIBRARY lctrack_tracker
               SEEDS "${fx}/seq/cam0/*.png" "${fx}/seq_depth/depth0/*.png" "${fx}/images_grey/cam0/000000.png"
                     "${fx}/images_rgba/cam0/000000.png" "${fx}/images_wrong_size/cam0/000000.png"
                     "${fx}/images_bmp/cam0/000000.png")
lctrack_fuzzer(urdf SEEDS "${src}/scenarios/urdf/*/urdf/*.urdf" "${src}/tests/fuzz/seeds/urdf/*.urdf")
lctrack_fuzzer(manifest SEEDS "${fx}/seq/manifest.json" "${fx}/*/manifest*.json")
