cmake_minimum_required(VERSION 3.20)
project(saunter VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(SAUNTER_BUILD_TESTS "Build the unit and CLI tests" ON)
option(SAUNTER_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(SaunterDependencies)

# Warnings on everywhere; never -ffast-math (NaN checks detect divergence).
add_library(saunter_warnings INTERFACE)
target_compile_options(saunter_warnings INTERFACE -Wall -Wextra -Wpedantic)

add_subdirectory(lib)
add_subdirectory(analysis)
add_subdirectory(cli)

if(SAUNTER_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
