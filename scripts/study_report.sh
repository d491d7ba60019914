#!/usr/bin/env bash
# The committed report of the full study, docs/study/ (report.md and its PNG figures):
#   scripts/study_report.sh update [DIR]   copies them from DIR, or from a fresh `saunter study --full`
#   scripts/study_report.sh check [DIR]    compares DIR/report.md, or a fresh study's, with the
#                                          committed one, wall times ("<number> s wall") apart;
#                                          exit 1 if they differ
# A fresh study takes as long as the full study (about 18 minutes on 2 cores; docs/performance.md). SAUNTER (default
# build/cli/saunter) names the binary; it must be built from the commit being checked, and DIR
# must be a study that binary made from scratch (a reused stage says "reused" in the stage table).
set -euo pipefail
cd "$(dirname "$0")/.."
mode=${1:-}
[[ $mode == update || $mode == check ]] || { echo "usage: $0 update|check [DIR]" >&2; exit 2; }
if [[ -n ${2:-} ]]; then
  study=$2
  [[ -f $study/report.md ]] || { echo "$0: $study/report.md: no such file" >&2; exit 2; }
else
  exe=${SAUNTER:-build/cli/saunter}
  [[ -x $exe ]] || { echo "$0: $exe: not built (cmake --build build --target saunter)" >&2; exit 2; }
  tmp=$(mktemp -d)
  trap 'rm -rf "$tmp"' EXIT
  study=$tmp/study
  "$exe" study --full --out "$study"
fi
strip() { sed -E 's/[0-9][0-9.]*(e[-+]?[0-9]+)? s wall\b/- s wall/g' "$1"; }
if [[ $mode == check ]]; then
  if diff <(strip docs/study/report.md) <(strip "$study/report.md"); then
    echo "docs/study/report.md matches $study/report.md (wall times apart)"
  else
    echo "docs/study/report.md differs from $study/report.md (diff above)" >&2
    exit 1
  fi
  exit 0
fi
rm -rf docs/study.new
mkdir -p docs/study.new
cp "$study/report.md" docs/study.new/
# The figures the report links to, at the same relative paths.
grep -oE '\]\([^)]+\.png\)' "$study/report.md" | sed -E 's/^\]\((.*)\)$/\1/' | while read -r f; do
  mkdir -p "docs/study.new/$(dirname "$f")"
  cp "$study/$f" "docs/study.new/$f"
done
[[ -f docs/study/README.md ]] && cp docs/study/README.md docs/study.new/
rm -rf docs/study
mv docs/study.new docs/study
du -sh docs/study
