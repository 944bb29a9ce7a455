# A project outside lctrack's tree that uses an installed lctrack as a user
# would: find_package(lctrack), the module headers, the installed seed
# scenarios (lctrack_DATA_DIR). Built and run by tests/install/install_test.sh.
cmake_minimum_required(VERSION 3.22)
project(lctrack_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(lctrack 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE lctrack::tracker)
target_compile_definitions(consumer PRIVATE LCTRACK_DATA_DIR="${lctrack_DATA_DIR}")
