#!/usr/bin/env bash
# Builds everything and runs the whole test suite (unit, CLI end-to-end, install, MPI, Python), then
# the sanitizer stage (scripts/sanitize.sh: ASan + UBSan over the suite, the short fuzzing runs,
# TSan over the threaded tests), each in its own build folder. SAUNTER_SANITIZE=0 skips that stage
# (a quick local check; CI runs it).
set -euo pipefail
cd "$(dirname "$0")/.."
# Each stage's wall time on stderr, so that a slow stage shows in CI's log.
stage() {
  local name=$1 t0=$SECONDS
  shift
  "$@"
  echo "saunter: stage $name took $((SECONDS - t0)) s" >&2
}
stage setup bash scripts/setup.sh
stage tests ctest --test-dir build --output-on-failure -j "$(nproc)"
if [ "${SAUNTER_SANITIZE:-1}" != 0 ]; then
  stage asan+fuzz bash scripts/sanitize.sh asan
  stage tsan bash scripts/sanitize.sh tsan
fi
