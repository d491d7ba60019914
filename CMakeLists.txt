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
option(SAUNTER_BUILD_FUZZERS "Build the libFuzzer targets (fuzz/; clang; scripts/sanitize.sh asan turns it on)" OFF)
# The learner's matrix products run 2-3x faster with AVX2 and FMA. x86-64-v3 (not -march=native):
# GCC 12 emits false -Wmaybe-uninitialized warnings inside its own AVX-512 intrinsics (GCC PR 105593),
# and AVX-512 gained only ~25% more here. Applied to every target alike (below: saunter_arch), because
# Eigen's alignment and ABI must agree across translation units; only if the building machine runs such code.
# Note: GCC 12 contracts a*b+c into FMA in C++ even in ISO mode (-ffp-contract=fast is its C++ default,
# unlike ISO C; checked with -std=c++20 -march=x86-64-v3), so the recorded results include FMA
# contraction. A consumer compiling our inline code with the same -march and GCC contracts alike.
set(SAUNTER_ARCH "x86-64-v3" CACHE STRING "-march value for all targets (empty: the compiler's default)")

# The Python module (python/, docs/python.md): on by default when pybind11 and the Python headers are found.
include(python/cmake/SaunterPython.cmake)
option(SAUNTER_BUILD_PYTHON "Build the Python module saunter (pybind11-dev, python3-dev)" ${SAUNTER_PYTHON_FOUND})
if(SAUNTER_BUILD_PYTHON)
  if(NOT SAUNTER_PYTHON_FOUND)
    message(FATAL_ERROR "saunter: SAUNTER_BUILD_PYTHON needs pybind11 and the Python headers (apt-get install pybind11-dev python3-dev)")
  endif()
  # The module is a shared object linking our static libraries, so they are compiled -fPIC; with
  # -fno-semantic-interposition GCC inlines as it does without -fPIC, so the code (and every
  # recorded result) stays that of the non-PIC build.
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    add_compile_options(-fno-semantic-interposition)
  endif()
endif()

# MPI (docs/distributed.md): `mpirun -np N saunter <sweep>` shares a sweep's items over ranks. Optional:
# without it the build is the single-process program, unchanged.
option(SAUNTER_WITH_MPI "Build the MPI driver (dist/) if MPI is found" ON)
set(SAUNTER_HAVE_MPI OFF)
if(SAUNTER_WITH_MPI)
  find_package(MPI COMPONENTS CXX)
  if(MPI_CXX_FOUND)
    set(SAUNTER_HAVE_MPI ON)
    message(STATUS "saunter: MPI found (MPI ${MPI_CXX_VERSION}): mpirun -np N saunter ... shares sweeps over ranks")
  else()
    message(STATUS "saunter: MPI not found: single-process build (apt-get install libopenmpi-dev openmpi-bin for mpirun -np N saunter ...)")
  endif()
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(SaunterDependencies)

# The -march choice travels with the targets as an INTERFACE compile option of saunter_arch, which
# saunter::util links PUBLIC, so every saunter target and every consumer of the installed package
# (saunter::arch is exported with them) compiles with the same -march. A consumer built without it
# would see other vector widths and alignments in the fixed-size Eigen types of our headers (an ODR
# and ABI mismatch that fails at run time, not at link time).
add_library(saunter_arch INTERFACE)
# The ensemble's kernels are compiled for wider targets than the rest (lib/CMakeLists.txt); Eigen
# would align its fixed-size types to each target's register width. One bound for all keeps their
# layouts, and so the ABI between those translation units, the same (Eigen's documented switches for
# this); 32 is what AVX2 builds use anyway, so no result changes.
target_compile_definitions(saunter_arch INTERFACE EIGEN_MAX_ALIGN_BYTES=32 EIGEN_MAX_STATIC_ALIGN_BYTES=32)
if(SAUNTER_ARCH)
  include(CheckCXXSourceRuns)
  set(CMAKE_REQUIRED_FLAGS "-march=${SAUNTER_ARCH}")
  check_cxx_source_runs("#include <immintrin.h>
    int main() { volatile float a = 1.0f; __m256 v = _mm256_fmadd_ps(_mm256_set1_ps(a), _mm256_set1_ps(a), _mm256_set1_ps(a));
    return _mm256_cvtss_f32(v) == 2.0f ? 0 : 1; }" SAUNTER_ARCH_RUNS)
  unset(CMAKE_REQUIRED_FLAGS)
  if(SAUNTER_ARCH_RUNS)
    target_compile_options(saunter_arch INTERFACE -march=${SAUNTER_ARCH})
  else()
    message(STATUS "saunter: -march=${SAUNTER_ARCH} does not run on this machine; using the compiler's default")
  endif()
endif()

# Warnings on everywhere; never -ffast-math (NaN checks detect divergence).
add_library(saunter_warnings INTERFACE)
target_compile_options(saunter_warnings INTERFACE -Wall -Wextra -Wpedantic)

# Precompiled headers: through our headers every translation unit parses Eigen, nlohmann/json and
# much of the standard library (about 200,000 lines, a third to three quarters of its compile time
# at -O3); each target parses them once. Build-only (PRIVATE: not in the installed package). OFF
# checks that every file includes what it uses; ccache caches these builds only with
# `sloppiness = pch_defines,time_macros` (docs/performance.md, the build).
option(SAUNTER_PCH "Precompile the third-party headers every target parses" ON)
function(saunter_precompile target)
  if(SAUNTER_PCH)
    target_precompile_headers(${target} PRIVATE <algorithm> <filesystem> <functional> <map> <memory> <optional>
      <string> <vector> <Eigen/Core> <Eigen/LU> <nlohmann/json.hpp> ${ARGN})
  endif()
endfunction()

add_subdirectory(lib)
add_subdirectory(analysis)
add_subdirectory(app)
if(SAUNTER_HAVE_MPI)
  add_subdirectory(dist)
endif()
add_subdirectory(cli)
if(SAUNTER_BUILD_PYTHON)
  add_subdirectory(python)
endif()

# cmake --install: the libraries, their headers and the CMake package saunter (cmake/SaunterInstall.cmake).
include(SaunterInstall)
saunter_install_library(saunter_arch)
saunter_install_library(saunter_warnings)  # build-only flags; in the set only because static libraries name it
saunter_install_library(saunter_util)
saunter_install_library(saunter_core)
saunter_install_library(saunter_learn)
saunter_install_library(saunter_analysis)
saunter_install_library(saunter_app)
saunter_install_package()

if(SAUNTER_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SAUNTER_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "saunter: SAUNTER_BUILD_FUZZERS needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_subdirectory(fuzz)
endif()
