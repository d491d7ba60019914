#!/usr/bin/env bash
# saunter's scalar arc-foot step against the Boost.odeint peer (../shared/peers/odeint, not part of
# saunter), in one run on one core, alternating A B A B so that a shared machine's load falls on
# both: each round runs the peer's RKF78 bench at slope 0.078 (20,000 steps from the fixed point)
# and saunter's BM_ArcFoot_Fast (the same gait), and prints both rates and their ratio.
#   bash scripts/peer_bench.sh [ROUNDS] [CORE]        (defaults 3 and 1)
# Needs a Release build in build/ (saunter_bench) and the peer's source at SAUNTER_PEER_DIR
# (default ../shared/peers/odeint beside the checkout); builds the peer as its README says.
set -euo pipefail
cd "$(dirname "$0")/.."
rounds="${1:-3}"
core="${2:-1}"
peer_dir="${SAUNTER_PEER_DIR:-../shared/peers/odeint}"
bench=build/tests/saunter_bench
case "$rounds" in ''|*[!0-9]*) echo "peer_bench.sh: ROUNDS '$rounds' is not a positive integer" >&2; exit 2 ;; esac
case "$core" in ''|*[!0-9]*) echo "peer_bench.sh: CORE '$core' is not a core number" >&2; exit 2 ;; esac
[ -f "$peer_dir/arcfoot_odeint.cpp" ] || { echo "peer_bench.sh: no peer at $peer_dir (set SAUNTER_PEER_DIR)" >&2; exit 2; }
[ -x "$bench" ] || { echo "peer_bench.sh: $bench missing: build the Release tree first (README)" >&2; exit 2; }
peer="$(mktemp -d)/arcfoot_odeint"
trap 'rm -rf "$(dirname "$peer")"' EXIT
g++ -O2 -std=c++17 -DNDEBUG "$peer_dir/arcfoot_odeint.cpp" -o "$peer"
"$peer" check | tail -1
for ((i = 1; i <= rounds; ++i)); do
  # RESULT <method> <slope> <steps> <wall s> <cpu s> <steps/s wall> <steps/s cpu> ...
  p=$(taskset -c "$core" "$peer" bench 20000 1 | awk '$2 == "rkf78" && $3 == "0.078" { print $8 }')
  s=$(taskset -c "$core" "$bench" --benchmark_filter='ArcFoot_Fast$' --benchmark_min_time=0.5 2>/dev/null |
      awk '/BM_ArcFoot_Fast/ { for (k = 1; k <= NF; ++k) if ($k ~ /^items_per_second=/) { v = substr($k, 18); sub(/k\/s$/, "", v); print v * 1000 } }')
  awk -v p="$p" -v s="$s" -v i="$i" 'BEGIN { printf "round %d: odeint RKF78 %.0f steps/s, saunter %.0f steps/s, ratio %.3f\n", i, p, s, s / p }'
done
