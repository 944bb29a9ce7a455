cmake_minimum_required(VERSION 3.22)
project(lctrack VERSION 0.1.0 LANGUAGES CXX)

# Release by default: the tracker and the benchmarks are only meaningful optimised.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(LCTRACK_BUILD_TESTS "Build the Catch2 test suite" ON)
option(LCTRACK_BUILD_BENCH "Build the Google Benchmark benchmarks" ON)

add_compile_options(-Wall -Wextra -Wpedantic -Wno-deprecated-enum-enum-conversion)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)

# tinygltf: Debian's libtinygltf-dev ships a shared library and a CMake package.
find_package(TinyGLTF REQUIRED)
# assimp: OBJ, PLY and STL meshes (laser scans, CAD exports); glTF stays on tinygltf.
find_package(assimp REQUIRED)

# Version string shared by the CLI (lctrack --version).
configure_file(${CMAKE_SOURCE_DIR}/core/version.hpp.in ${CMAKE_BINARY_DIR}/generated/lctrack/version.hpp @ONLY)

# Each module folder owns its CMakeLists.txt; arrows only point down this list.
foreach(module core scenarios render synth tracker eval apps)
  if(EXISTS ${CMAKE_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()

# Scene generators shared by the tests and the benchmarks (lctrack_test_scenes).
if(LCTRACK_BUILD_TESTS OR LCTRACK_BUILD_BENCH)
  add_subdirectory(tests/scenes)
endif()

if(LCTRACK_BUILD_TESTS)
  find_package(Catch2 2 REQUIRED)
  include(CTest)
  include(Catch)
  enable_testing()
  add_subdirectory(tests)
endif()

if(LCTRACK_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
