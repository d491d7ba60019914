#!/usr/bin/env bash
# Builds everything and runs the whole test suite (unit, CLI end-to-end, install, MPI, Python), then
# the sanitizer stage (scripts/sanitize.sh: ASan + UBSan over the suite, the short fuzzing runs,
# TSan over the threaded tests), each in its own build folder. SAUNTER_SANITIZE=0 skips that stage
# (a quick local check; CI runs it).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
ctest --test-dir build --output-on-failure -j "$(nproc)"
if [ "${SAUNTER_SANITIZE:-1}" != 0 ]; then
  bash scripts/sanitize.sh all
fi
