#!/usr/bin/env bash
# The libFuzzer targets of fuzz/ (docs/reliability.md), built by `scripts/sanitize.sh asan` in
# build-asan/ (ASan + UBSan + libFuzzer coverage).
#   bash scripts/fuzz.sh campaign [SECONDS]   every target for SECONDS (default 600), one after the
#                                             other, two at a time; a log per target in build-asan/fuzz/logs
#   bash scripts/fuzz.sh seeds                remakes the generated seeds in fuzz/corpus (a training
#                                             checkpoint, partial results of interrupted runs, a
#                                             learning study's run record, a small policy) with build/saunter
# A crash, leak or sanitizer report leaves its input as build-asan/fuzz/crash-* and fails.
set -euo pipefail
cd "$(dirname "$0")/.."
what="${1:-}"
fz=build-asan/fuzz
targets=(model_toml policy_json linear_feedback_json controller_spec training_checkpoint compare_checkpoint partial_results sealed_json cli_arguments)

case "$what" in
campaign)
  secs="${2:-600}"
  [ -x "$fz/fuzz_model_toml" ] || { echo "fuzz.sh: no fuzz targets in $fz; run bash scripts/sanitize.sh asan first" >&2; exit 2; }
  mkdir -p "$fz/logs"
  run() {
    local t="$1"
    mkdir -p "$fz/campaign/$t"
    ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=1:detect_stack_use_after_return=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
      "$fz/fuzz_$t" -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=2048 \
      -print_final_stats=1 -artifact_prefix="$fz/crash-$t-" "$fz/campaign/$t" "fuzz/corpus/$t" > "$fz/logs/$t.log" 2>&1 \
      && echo "fuzz.sh: $t: $(grep -o 'stat::number_of_executed_units: *[0-9]*' "$fz/logs/$t.log" | grep -o '[0-9]*$') runs in ${secs} s, no finding" \
      || { echo "fuzz.sh: $t: FINDING, see $fz/logs/$t.log" >&2; return 1; }
  }
  status=0
  for ((i = 0; i < ${#targets[@]}; i += 2)); do
    run "${targets[i]}" & a=$!
    if [ $((i + 1)) -lt ${#targets[@]} ]; then run "${targets[i + 1]}" & b=$!; else b=; fi
    wait $a || status=1
    [ -z "$b" ] || wait $b || status=1
  done
  exit $status
  ;;
seeds)
  exe=build/cli/saunter
  [ -x "$exe" ] || { echo "fuzz.sh: no $exe; run bash scripts/setup.sh first" >&2; exit 2; }
  [ -x "$fz/fuzz_training_checkpoint" ] || { echo "fuzz.sh: no $fz/fuzz_training_checkpoint; run bash scripts/sanitize.sh asan first" >&2; exit 2; }
  c=fuzz/corpus
  tmp=$(mktemp -d)
  trap 'rm -rf "$tmp"' EXIT
  SAUNTER_FUZZ_WRITE_SEED="$c/training_checkpoint/apex.ckpt" "$fz/fuzz_training_checkpoint"
  mkdir -p "$c/compare_checkpoint"
  SAUNTER_FUZZ_WRITE_SEED="$c/compare_checkpoint/two_slopes.partial" "$fz/fuzz_compare_checkpoint"
  # A partial result of each resumable sweep: the run is stopped with SIGINT part-way.
  bundle() {  # $1 kind, $2 out, $3 bundle file
    python3 - "$1" "$2" "$3" <<'PY'
import glob, json, os, sys
kind, out, dest = sys.argv[1:]
keep = 80
meta = json.load(open(out + ".partial.meta.json"))
parts = [kind, json.dumps(meta, separators=(",", ":"))]
for f in sorted(glob.glob(out + ".partial*")):
    if f.endswith(".meta.json"):
        continue
    suffix = f[len(out + ".partial"):].lstrip(".")
    parts.append("--- " + suffix)
    parts.extend(open(f).read().splitlines()[:keep])  # a checkpoint's first lines are one too
open(dest, "w").write("\n".join(parts) + "\n")
PY
  }
  # Each run is long enough to be stopped part-way on any machine; the bundle keeps its first lines.
  (cd "$tmp" && timeout -s INT 1.5 "$OLDPWD/$exe" bifurcation --slope-min 0.09 --slope-max 0.13 --slopes 4000 \
    --record 8 --transient 50 --threads 1 --out o.csv > /dev/null 2>&1 || true)
  bundle orbit "$tmp/o.csv" "$c/partial_results/orbit"
  (cd "$tmp" && timeout -s INT 1.5 "$OLDPWD/$exe" basin --slope 0.078 --cells 2000 --threads 1 --no-png --out b.csv \
    > /dev/null 2>&1 || true)
  bundle basin "$tmp/b.csv" "$c/partial_results/basin"
  (cd "$tmp" && timeout -s INT 3 "$OLDPWD/$exe" basin-sweep --slope-min 0.07 --slope-max 0.09 --slopes 200 --cells 30 \
    --threads 1 --out s.csv > /dev/null 2>&1 || true)
  bundle basin-sweep "$tmp/s.csv" "$c/partial_results/basin-sweep"
  # A learning study's run record and a small policy.
  (cd "$tmp" && "$OLDPWD/$exe" learning-study --presets ddpg --seeds 1 --budget 200-updates --hidden 8 \
    --out st > /dev/null 2>&1)
  cp "$(ls "$tmp"/st/runs/*.json | grep -v -e policy -e meta | head -1)" "$c/sealed_json/run.json"
  (cd "$tmp" && "$OLDPWD/$exe" train --budget 200-updates --hidden 4 --out p.json > /dev/null 2>&1)
  cp "$tmp/p.json" "$c/policy_json/small.json"
  ls -l "$c"/*/ | grep -v '^total'
  ;;
*)
  echo "usage: bash scripts/fuzz.sh campaign [SECONDS] | seeds" >&2
  exit 2
  ;;
esac
