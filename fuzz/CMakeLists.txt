# libFuzzer targets for every parser of user input (docs/reliability.md). Built only with clang and
# SAUNTER_BUILD_FUZZERS=ON, in a build whose CMAKE_CXX_FLAGS carry -fsanitize=fuzzer-no-link and the
# sanitizers (scripts/sanitize.sh asan does both, so the fuzzers share the sanitized test build).
# Each target gets a CTest (label fuzz) that runs it for SAUNTER_FUZZ_SECONDS on a copy of its seed
# corpus; any crash, leak, sanitizer report, timeout or out-of-memory fails it.
set(SAUNTER_FUZZ_SECONDS 15 CACHE STRING "Seconds each fuzz target runs in its CTest")

add_library(saunter_fuzz_support STATIC fuzz_support.cpp)
target_link_libraries(saunter_fuzz_support PUBLIC saunter::core PRIVATE saunter_warnings)

set(saunter_fuzz_targets model_toml policy_json linear_feedback_json controller_spec training_checkpoint compare_checkpoint
  partial_results sealed_json cli_arguments terrain_spec)
foreach(t ${saunter_fuzz_targets})
  add_executable(fuzz_${t} ${t}.cpp)
  target_link_libraries(fuzz_${t} PRIVATE saunter_fuzz_support saunter::app saunter::analysis saunter::learn saunter::core
    saunter_warnings)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  if(t STREQUAL "cli_arguments")
    target_link_libraries(fuzz_${t} PRIVATE saunter_cli_objects)
  endif()
  if(SAUNTER_BUILD_TESTS)
    set(work ${CMAKE_CURRENT_BINARY_DIR}/work/${t})
    add_test(NAME fuzz.${t}
      COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=1:detect_stack_use_after_return=1
        $<TARGET_FILE:fuzz_${t}> -max_total_time=${SAUNTER_FUZZ_SECONDS} -timeout=10 -rss_limit_mb=2048
        -malloc_limit_mb=2048 -print_final_stats=1 ${work} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t})
    set_tests_properties(fuzz.${t} PROPERTIES LABELS fuzz TIMEOUT 600 FIXTURES_REQUIRED fuzz_work)
  endif()
endforeach()
if(SAUNTER_BUILD_TESTS)
  # libFuzzer writes new inputs to the first corpus folder: a fresh one in the build tree, so the
  # seeds in the repository stay as committed.
  list(TRANSFORM saunter_fuzz_targets PREPEND ${CMAKE_CURRENT_BINARY_DIR}/work/ OUTPUT_VARIABLE work_dirs)
  add_test(NAME fuzz.work COMMAND ${CMAKE_COMMAND} -E make_directory ${work_dirs})
  set_tests_properties(fuzz.work PROPERTIES LABELS fuzz FIXTURES_SETUP fuzz_work)
endif()
