#!/usr/bin/env bash
# The main job on the built-in defaults: the seed paper's study (docs/study.md), reproduced and
# extended, as out/study/report.md and a self-contained out/study/report.html with every figure's
# CSV, meta.json and gnuplot script beside it. A rerun reuses the stages whose inputs are unchanged.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
build/cli/saunter study --out out/study
echo "the report: $(pwd)/out/study/report.html (and report.md)"
