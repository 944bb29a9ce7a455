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

# Sanitizers (docs/reliability.md): e.g. -DLCTRACK_SANITIZE=address,undefined
# with RelWithDebInfo. Every target, tests included, is instrumented; UBSan
# findings abort (no recovery), so a test that trips one fails.
set(LCTRACK_SANITIZE "" CACHE STRING "Comma-separated -fsanitize= list for every target (empty: none)")
if(LCTRACK_SANITIZE)
  add_compile_options(-fsanitize=${LCTRACK_SANITIZE} -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${LCTRACK_SANITIZE})
  if(LCTRACK_SANITIZE MATCHES "undefined")
    add_compile_options(-fno-sanitize-recover=undefined)
  endif()
endif()

# libFuzzer harnesses of every loader (tests/fuzz): clang only.
option(LCTRACK_FUZZ "Build the libFuzzer harnesses (needs clang)" OFF)
if(LCTRACK_FUZZ AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "LCTRACK_FUZZ=ON needs clang (e.g. CXX=clang++), not ${CMAKE_CXX_COMPILER_ID}")
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)

# tinygltf: Debian's libtinygltf-dev ships a shared library and a CMake package.
find_package(TinyGLTF REQUIRED)
# urdfdom (liburdfdom-dev): `lctrack import-urdf` (scenarios/urdf_import.hpp).
find_package(urdfdom REQUIRED)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# Version string shared by the CLI (lctrack --version).
configure_file(${CMAKE_SOURCE_DIR}/core/version.hpp.in ${CMAKE_BINARY_DIR}/generated/lctrack/version.hpp @ONLY)

# Each module folder owns its CMakeLists.txt; arrows only point down this list.
foreach(module core scenarios render synth tracker eval apps)
  if(EXISTS ${CMAKE_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()

# Install: the lctrack executable, the seed scenarios (DATADIR/lctrack/
# scenarios, where `lctrack demo` looks), the module headers (include/lctrack/
# core/..., as the sources include them) and the static libraries with a CMake
# package: find_package(lctrack) gives lctrack::core, ::scenarios, ::render,
# ::synth, ::tracker, ::eval and lctrack_DATA_DIR. Tested by tests/install.
set(lctrack_modules core scenarios render synth tracker eval)
set(LCTRACK_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/lctrack)
foreach(module ${lctrack_modules})
  set_target_properties(lctrack_${module} PROPERTIES EXPORT_NAME ${module})
  file(GLOB module_headers CONFIGURE_DEPENDS ${module}/*.hpp)
  install(FILES ${module_headers} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/lctrack/${module})
endforeach()
list(TRANSFORM lctrack_modules PREPEND lctrack_ OUTPUT_VARIABLE lctrack_libraries)
install(TARGETS ${lctrack_libraries} EXPORT lctrackTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS lctrack RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${CMAKE_BINARY_DIR}/generated/lctrack/version.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/lctrack/lctrack)
# The seed scenarios, and the piston as a URDF package (scenarios/urdf).
foreach(seed piston crank3 fourbar pantograph urdf)
  install(DIRECTORY scenarios/${seed} DESTINATION ${CMAKE_INSTALL_DATADIR}/lctrack/scenarios)
endforeach()
install(EXPORT lctrackTargets NAMESPACE lctrack:: DESTINATION ${LCTRACK_INSTALL_CMAKEDIR})
# The package config finds what the static libraries link, as this file does.
file(WRITE ${CMAKE_BINARY_DIR}/lctrackConfig.cmake.in [=[
@PACKAGE_INIT@
# Before the dependencies: their configs redefine PACKAGE_PREFIX_DIR.
set_and_check(lctrack_DATA_DIR "@PACKAGE_LCTRACK_DATA_DIR@")
include(CMakeFindDependencyMacro)
find_dependency(Eigen3 3.4 NO_MODULE)
find_dependency(OpenCV 4 COMPONENTS core imgproc imgcodecs calib3d)
find_dependency(nlohmann_json 3)
find_dependency(Threads)
find_dependency(TinyGLTF)
find_dependency(urdfdom)
find_dependency(PkgConfig)
pkg_check_modules(OSMESA QUIET IMPORTED_TARGET osmesa)
if(NOT OSMESA_FOUND)
  set(lctrack_FOUND FALSE)
  set(lctrack_NOT_FOUND_MESSAGE "lctrack needs OSMesa (pkg-config osmesa; Debian: libosmesa6-dev)")
  return()
endif()
include("${CMAKE_CURRENT_LIST_DIR}/lctrackTargets.cmake")
check_required_components(lctrack)
]=])
set(LCTRACK_DATA_DIR ${CMAKE_INSTALL_DATADIR}/lctrack)
configure_package_config_file(${CMAKE_BINARY_DIR}/lctrackConfig.cmake.in ${CMAKE_BINARY_DIR}/lctrackConfig.cmake
                              INSTALL_DESTINATION ${LCTRACK_INSTALL_CMAKEDIR} PATH_VARS LCTRACK_DATA_DIR)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/lctrackConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/lctrackConfig.cmake ${CMAKE_BINARY_DIR}/lctrackConfigVersion.cmake
        DESTINATION ${LCTRACK_INSTALL_CMAKEDIR})

# The loaders the fuzzers drive get libFuzzer's coverage counters (only
# they: the rest of a sanitizer build runs at full speed).
if(LCTRACK_FUZZ)
  target_compile_options(lctrack_core PRIVATE -fsanitize=fuzzer-no-link)
  target_compile_options(lctrack_scenarios PRIVATE -fsanitize=fuzzer-no-link)
  # and the tracker's frame reader (fuzz_frames), not the rest of the tracker.
  set_source_files_properties(tracker/frame_io.cpp DIRECTORY tracker PROPERTIES COMPILE_OPTIONS -fsanitize=fuzzer-no-link)
endif()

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
