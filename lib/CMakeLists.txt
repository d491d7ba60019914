# Utilities that depend on nothing of ours: number formatting and parsing, atomic files, the
# parallel loop (on oneTBB, which stays out of the public headers).
add_library(saunter_util
  src/util/format.cpp
  src/util/atomic_file.cpp
  src/util/binary_codec.cpp
  src/util/parse_number.cpp
  src/util/option_error.cpp
  src/util/output_path.cpp
  src/util/output_set.cpp
  src/util/json_file.cpp
  src/util/resources.cpp
  src/util/output_lock.cpp
  src/util/parallel.cpp
  src/util/item_distributor.cpp
  src/util/seed_mix.cpp
)
add_library(saunter::util ALIAS saunter_util)
target_link_libraries(saunter_util PUBLIC saunter_arch)  # the -march of every target and consumer (top CMakeLists.txt)
target_compile_features(saunter_util PUBLIC cxx_std_20)  # our headers are C++20, for consumers too
target_include_directories(saunter_util PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(saunter_util PRIVATE saunter_warnings TBB::tbb)

add_library(saunter_core
  src/model/fall_reason.cpp
  src/model/arc_foot_biped.cpp
  src/model/parameter_direction.cpp
  src/model/walker_model.cpp
  src/model/simplest_walker.cpp
  src/model/rimless_wheel.cpp
  src/sim/integrator_options.cpp
  src/sim/sundials_swing_integrator.cpp
  src/sim/fast_integrator_factory.cpp
  src/sim/step_map.cpp
  src/sim/ensemble_step_map.cpp
  src/sim/simd_target.cpp
  src/sim/walk.cpp
  src/sim/terrain.cpp
  src/control/controller.cpp
  src/control/passive_controller.cpp
  src/control/constant_torque_controller.cpp
  src/control/energy_schedule.cpp
  src/control/energy_shaping_controller.cpp
  src/control/linear_feedback_controller.cpp
  src/control/policy_network.cpp
  src/control/policy_controller.cpp
  src/control/slope_blind_controller.cpp
  src/io/csv_writer.cpp
  src/io/model_file.cpp
  src/io/initial_states.cpp
  src/io/run_metadata.cpp
  src/io/progress_reporter.cpp
  src/io/png_image.cpp
  src/io/partial_results.cpp
  src/io/sealed_json.cpp
)
add_library(saunter::core ALIAS saunter_core)
target_include_directories(saunter_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# What made the numbers: another compiler, optimisation level, vector width or sanitizer changes the
# floating-point rounding, so outputs record it (bit-for-bit promises hold within one build).
string(TOUPPER "${CMAKE_BUILD_TYPE}" _saunter_config)
string(STRIP "${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}, ${CMAKE_BUILD_TYPE}, -march=${SAUNTER_ARCH} ${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_saunter_config}}" SAUNTER_BUILD_ID)
string(REGEX REPLACE " +" " " SAUNTER_BUILD_ID "${SAUNTER_BUILD_ID}")
string(REPLACE "\"" "'" SAUNTER_BUILD_ID "${SAUNTER_BUILD_ID}")
target_compile_definitions(saunter_core PRIVATE SAUNTER_VERSION="${PROJECT_VERSION}" SAUNTER_BUILD="${SAUNTER_BUILD_ID}")
target_link_libraries(saunter_core
  PUBLIC saunter::util Eigen3::Eigen nlohmann_json::nlohmann_json Boost::headers
  PRIVATE saunter_warnings SUNDIALS::cvodes_shared SUNDIALS::nvecserial_shared tomlplusplus::tomlplusplus PNG::PNG
)
# xsimd: header-only, included by private headers only, so consumers need none. Its headers alone:
# Debian's target also names xtl for link, which xsimd's batch types do not need.
target_include_directories(saunter_core PRIVATE $<TARGET_PROPERTY:xsimd,INTERFACE_INCLUDE_DIRECTORIES>)
saunter_precompile(saunter_core)

# The ensemble's kernels, one object per SIMD target, each compiled with its own extensions on top of
# SAUNTER_ARCH; SimdTarget (src/sim/simd_target.cpp) picks one at run time from what the processor
# has. Nothing else is compiled with these extensions, so the binary runs on any CPU that runs
# SAUNTER_ARCH (scripts/check_simd_dispatch.py checks that no such instruction leaks out of the
# kernels). EIGEN_MAX_ALIGN_BYTES (top CMakeLists.txt) keeps Eigen's layouts the same in all of them.
# SAUNTER_SIMD_TARGETS: the kernels to build. By default avx2 and avx512, and sse2 too unless the
# rest is built for x86-64-v3 or v4: such a binary refuses a CPU without AVX2 (cli/cpu_check.cpp),
# so its sse2 kernel would only ever run when forced, and compiled with the rest's FMA it would not
# even be SSE2's arithmetic. The sanitizer stages build one, since a memory or race check needs the
# kernel's code once, not once per instruction set.
set(_saunter_simd_default "sse2;avx2;avx512")
if(SAUNTER_ARCH_RUNS AND SAUNTER_ARCH MATCHES "^x86-64-v[34]$")
  set(_saunter_simd_default "avx2;avx512")
endif()
set(SAUNTER_SIMD_TARGETS "${_saunter_simd_default}" CACHE STRING "SIMD kernels of the ensemble to build (x86-64: sse2, avx2, avx512)")
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  foreach(_t ${SAUNTER_SIMD_TARGETS})
    if(NOT _t MATCHES "^(sse2|avx2|avx512)$")
      message(FATAL_ERROR "saunter: SAUNTER_SIMD_TARGETS: unknown target ${_t} (allowed: sse2, avx2, avx512)")
    endif()
  endforeach()
  set(_saunter_simd_flags_sse2 "")
  set(_saunter_simd_flags_avx2 -mavx2 -mfma)
  set(_saunter_simd_flags_avx512 -mavx512f -mavx512cd -mavx512dq -mavx512bw -mavx512vl -mavx2 -mfma)
  foreach(_t ${SAUNTER_SIMD_TARGETS})
    add_library(saunter_simd_${_t} OBJECT src/sim/ensemble_engine_target.cpp)
    # EIGEN_DONT_VECTORIZE: Eigen's per-lane bookkeeping is then the same scalar code on every
    # target, so the targets differ only in the xsimd batches (bit-identity, docs/performance.md).
    target_compile_definitions(saunter_simd_${_t} PRIVATE SAUNTER_SIMD_TARGET=${_t} SAUNTER_SIMD_TARGET_${_t} EIGEN_DONT_VECTORIZE)
    target_compile_options(saunter_simd_${_t} PRIVATE ${_saunter_simd_flags_${_t}})
    target_include_directories(saunter_simd_${_t} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include
                               $<TARGET_PROPERTY:xsimd,INTERFACE_INCLUDE_DIRECTORIES>)
    target_link_libraries(saunter_simd_${_t} PRIVATE saunter::util Eigen3::Eigen nlohmann_json::nlohmann_json Boost::headers saunter_warnings)
    target_sources(saunter_core PRIVATE $<TARGET_OBJECTS:saunter_simd_${_t}>)
    target_compile_definitions(saunter_core PRIVATE SAUNTER_SIMD_KERNEL_${_t})
  endforeach()
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND TARGET saunter_simd_avx512)
    # GCC 12's false warnings inside its own AVX-512 intrinsics (_mm512_undefined_pd, GCC PR 105593).
    target_compile_options(saunter_simd_avx512 PRIVATE -Wno-maybe-uninitialized -Wno-uninitialized)
  endif()
endif()

# Learning: small float networks on Eigen, replay, DDPG, Ape-X DPG, the walking MDP.
add_library(saunter_learn
  src/learn/sum_tree.cpp src/learn/replay_buffer.cpp
  src/learn/mlp.cpp src/learn/adam.cpp src/learn/exploration_noise.cpp src/learn/ddpg_learner.cpp
  src/learn/interaction_unit.cpp src/learn/trainer.cpp src/learn/trainer_checkpoint.cpp src/learn/unit_allocation.cpp
  src/learn/walking_env.cpp src/learn/unit_lanes.cpp
)
add_library(saunter::learn ALIAS saunter_learn)
target_include_directories(saunter_learn PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(saunter_learn PUBLIC saunter::core PRIVATE saunter_warnings)
saunter_precompile(saunter_learn)
