#!/usr/bin/env bash
# The sanitizer stage: the test binary, the CLI and the libraries (not the benchmarks, the Python
# module or the MPI driver) built with clang at -O1, each build in its own folder so that neither
# rebuilds the other's objects nor the Release build's:
#   asan   AddressSanitizer + UndefinedBehaviorSanitizer (+ LeakSanitizer): the whole suite, then a
#          short run of every libFuzzer target (fuzz/, built in the same folder: its libraries carry
#          libFuzzer's coverage hooks, which cost the tests little and save a third build)
#   tsan   ThreadSanitizer: the threaded tests
# Any finding fails the stage. Run as root on Debian 12 (installs clang).
#   bash scripts/sanitize.sh [asan|tsan|all]     (default: all)
#   SAUNTER_FUZZ_SECONDS=600 bash scripts/sanitize.sh asan   (a longer fuzzing run)
set -euo pipefail
cd "$(dirname "$0")/.."
stage="${1:-all}"
case "$stage" in asan|tsan|all) ;; *) echo "sanitize.sh: stage '$stage' is not asan, tsan or all" >&2; exit 2 ;; esac

packages=(clang libclang-rt-14-dev llvm)
bash scripts/install-missing.sh "${packages[@]}"

# $1 build folder, $2 sanitizer flags, then extra cmake arguments.
configure() {
  local dir="$1" flags="$2"
  shift 2
  if [ ! -f "$dir/CMakeCache.txt" ]; then
    cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=Sanitize -DCMAKE_CXX_COMPILER=clang++ \
      -DCMAKE_CXX_FLAGS_SANITIZE="-O1 -g1 -fno-omit-frame-pointer $flags" \
      -DCMAKE_EXE_LINKER_FLAGS="$flags" -DCMAKE_SHARED_LINKER_FLAGS="$flags" \
      -DSAUNTER_BUILD_BENCHMARKS=OFF -DSAUNTER_BUILD_PYTHON=OFF -DSAUNTER_WITH_MPI=OFF "$@" > "$dir.configure.log"
  fi
}

# Golden outputs and the shipped policy's bit-for-bit reproduction are promises of the reference
# (Release, GCC) build: another compiler rounds differently. The install tests build a consumer.
not_reference='GoldenCli|install\.'

if [ "$stage" = asan ] || [ "$stage" = all ]; then
  flags="-fsanitize=address,undefined -fno-sanitize-recover=all"
  configure build-asan "$flags -fsanitize=fuzzer-no-link" -DSAUNTER_BUILD_FUZZERS=ON \
    -DSAUNTER_FUZZ_SECONDS="${SAUNTER_FUZZ_SECONDS:-20}"
  cmake --build build-asan -j "$(nproc)"
  export ASAN_OPTIONS="detect_leaks=1:abort_on_error=0:strict_string_checks=1:detect_stack_use_after_return=1"
  export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
  ctest --test-dir build-asan --output-on-failure -j "$(nproc)" -E "$not_reference" -LE fuzz --timeout 900
  ctest --test-dir build-asan --output-on-failure -j "$(nproc)" -L fuzz
fi

if [ "$stage" = tsan ] || [ "$stage" = all ]; then
  configure build-tsan "-fsanitize=thread"
  cmake --build build-tsan -j "$(nproc)" --target saunter_tests saunter
  export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$PWD/scripts/tsan.supp"
  # The threaded parts: the trainer and its replay, basins and cell maps, orbit diagrams, the
  # evaluations and the parallel loop itself, in the library and through the CLI.
  ctest --test-dir build-tsan --output-on-failure -j "$(nproc)" --timeout 900 \
    -R 'Trainer|Replay|Apex|Basin|CellMap|Orbit|Bifurcation|Evaluat|Parallel|Compare|LearningStudy'
fi
