#!/usr/bin/env bash
# The sanitizer stage: the test binary and the libraries (not the benchmarks) built with clang at
# -O1 under AddressSanitizer + UndefinedBehaviorSanitizer (the whole suite) and ThreadSanitizer (the
# threaded tests), each in its own build folder so that neither rebuilds the other's objects nor
# the Release build's. Any finding fails the stage. Run as root on Debian 12 (installs clang).
#   bash scripts/sanitize.sh [asan|tsan|all]     (default: all)
set -euo pipefail
cd "$(dirname "$0")/.."
stage="${1:-all}"

packages=(clang libclang-rt-14-dev llvm)
bash scripts/install-missing.sh "${packages[@]}"

# $1 build folder, $2 sanitizer flags.
configure_and_build() {
  local dir="$1" flags="$2"
  if [ ! -f "$dir/CMakeCache.txt" ]; then
    cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=Sanitize -DCMAKE_CXX_COMPILER=clang++ \
      -DCMAKE_CXX_FLAGS_SANITIZE="-O1 -g -fno-omit-frame-pointer $flags" \
      -DCMAKE_EXE_LINKER_FLAGS="$flags" -DCMAKE_SHARED_LINKER_FLAGS="$flags" \
      -DSAUNTER_BUILD_BENCHMARKS=OFF -DSAUNTER_BUILD_PYTHON=OFF > "$dir.configure.log"
  fi
  cmake --build "$dir" -j "$(nproc)" --target saunter_tests saunter
}

# Golden outputs and the shipped policy's bit-for-bit reproduction are promises of the reference
# (Release, GCC) build: another compiler rounds differently. The install tests build a consumer.
not_reference='GoldenCli|install\.'

if [ "$stage" = asan ] || [ "$stage" = all ]; then
  configure_and_build build-asan "-fsanitize=address,undefined -fno-sanitize-recover=all"
  export ASAN_OPTIONS="detect_leaks=1:abort_on_error=0:strict_string_checks=1:detect_stack_use_after_return=1"
  export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
  ctest --test-dir build-asan --output-on-failure -j "$(nproc)" -E "$not_reference" --timeout 900
fi

if [ "$stage" = tsan ] || [ "$stage" = all ]; then
  configure_and_build build-tsan "-fsanitize=thread"
  export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$PWD/scripts/tsan.supp"
  # The threaded parts: the trainer and its replay, basins and cell maps, orbit diagrams, the
  # evaluations and the parallel loop itself, in the library and through the CLI.
  ctest --test-dir build-tsan --output-on-failure -j "$(nproc)" --timeout 900 \
    -R 'Trainer|Replay|Apex|Basin|CellMap|Orbit|Bifurcation|Evaluat|Parallel|Compare|LearningStudy'
fi
