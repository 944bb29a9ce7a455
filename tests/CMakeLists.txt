# Tests mirror the source folders; every Catch2 TEST_CASE is one CTest entry
# (catch_discover_tests), labelled by folder: unit (core), scenarios, render,
# synth, tracker, gate, long.
add_library(lctrack_catch_main STATIC catch_main.cpp)
target_link_libraries(lctrack_catch_main PUBLIC Catch2::Catch2)

# Directory where tests may write scratch files (cleaned by each test itself).
set(LCTRACK_TEST_TMP ${CMAKE_BINARY_DIR}/test-tmp)
file(MAKE_DIRECTORY ${LCTRACK_TEST_TMP})

foreach(dir core scenarios render synth tracker tracking eval apps gates)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
