#!/usr/bin/env bash
# The main job on the built-in defaults: the seed's arc-foot walker from Table 3 state a.
# Writes out/steps.csv, out/trajectory.csv and their .meta.json.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
mkdir -p out
build/cli/saunter simulate --model arc-foot --init a --steps 50 \
  --out out/steps.csv --trajectory out/trajectory.csv --dt 0.01
