# Tests mirror the source folders (tests/core for core/, ...); every Catch2
# TEST_CASE is one CTest entry (catch_discover_tests). The CTest label is the
# folder's name, except core's: unit (core), scenarios, render, synth,
# tracker, eval, apps; tests/gates holds the accuracy gates (gate, in CI) and
# the full-length paper sequences (long, not in CI). Run one with ctest -L NAME.
add_library(lctrack_catch_main STATIC catch_main.cpp)
target_link_libraries(lctrack_catch_main PUBLIC Catch2::Catch2)

# Directory where tests may write scratch files (cleaned by each test itself).
set(LCTRACK_TEST_TMP ${CMAKE_BINARY_DIR}/test-tmp)
file(MAKE_DIRECTORY ${LCTRACK_TEST_TMP})

foreach(dir core scenarios render synth tracker eval apps gates)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
# libFuzzer harnesses (label fuzz), only in a -DLCTRACK_FUZZ=ON clang build.
if(LCTRACK_FUZZ)
  add_subdirectory(fuzz)
endif()

# Every TEST_CASE name must survive catch_discover_tests: a ';' cuts it, and
# the cut name runs no test yet passes (label unit: it runs with the unit tests).
add_test(NAME lint.test_names COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_test_names.sh ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(lint.test_names PROPERTIES LABELS unit)

# `cmake --install` into a scratch prefix, a consumer project built against
# it with find_package(lctrack), the installed demo run from elsewhere (label
# apps). Not in a sanitizer build: the consumer is built without sanitizers.
if(NOT LCTRACK_SANITIZE)
  add_test(NAME install.consumer
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR}
                   ${LCTRACK_TEST_TMP}/install)
  set_tests_properties(install.consumer PROPERTIES LABELS apps TIMEOUT 600)
endif()
