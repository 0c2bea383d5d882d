cmake_minimum_required(VERSION 3.25)
project(laserbt VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(LASERBT_BUILD_TESTS "Build the GoogleTest suites" ON)
option(LASERBT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(LASERBT_FUZZ "Build libFuzzer targets (needs clang)" OFF)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

# Compiler cache when installed (developer machines; CI builds without it).
find_program(LASERBT_CCACHE ccache)
if(LASERBT_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${LASERBT_CCACHE})
endif()

include(cmake/LaserbtOptions.cmake)

add_subdirectory(core)
add_subdirectory(drivers)
add_subdirectory(motion)
add_subdirectory(perception)
add_subdirectory(drivers/sim)
add_subdirectory(bt_nodes)
add_subdirectory(apps)

if(LASERBT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
