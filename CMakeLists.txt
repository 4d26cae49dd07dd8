cmake_minimum_required(VERSION 3.25)
project(floe VERSION 0.1.0 LANGUAGES C CXX)

# Release unless the user asks for something else.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(FLOE_BUILD_TESTS "Build the GoogleTest unit and integration tests" ON)
option(FLOE_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(FloeWarnings)
include(FloeDependencies)
include(FloeLcm)

# All executables land in one place so the launcher and the tests find them.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(FLOE_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR})
# Reference data to test against (a copy lives in test/data/shared; see its README).
set(FLOE_SHARED_DIR "${CMAKE_CURRENT_SOURCE_DIR}/test/data/shared" CACHE PATH "Folder holding reference/")

add_subdirectory(lcmtypes)
add_subdirectory(src)
add_subdirectory(apps)

if(FLOE_BUILD_TESTS)
  enable_testing()
  include(FloeTesting)
  add_subdirectory(test)
endif()
