#!/usr/bin/env bash
# Regenerates the identify goldens: `wmrid identify` on the shipped data (the calibration from
# `wmrid calibrate all` on the shipped bench files), one case per line of CASES below. For each
# case NAME it keeps NAME.json (the --json stdout), NAME.txt (the text report, stderr), NAME.yaml
# (the written parameter file) and, with --report, NAME.report.json / NAME.report.txt and
# NAME.files (the report folder's file names). The scratch folder's path is replaced by @W@ so the
# files do not depend on where they were made. tests/identification/test_golden.cpp runs the same
# cases and compares (estimates and sigma to 1e-9 relative, solver.time_s skipped).
# Usage (from the project root, after building): tests/data/golden/identify/make.sh [build/apps/wmrid]
set -euo pipefail
cd "$(dirname "$0")/../../../.."
BIN=${1:-build/apps/wmrid}
G=tests/data/golden/identify
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
RUNS=datasets/concic3/runs
"$BIN" calibrate all --dir datasets/concic3/calibration --out "$W/cal.yaml" 2>/dev/null
BASE="identify --params datasets/concic3/nominal.yaml --calibration $W/cal.yaml --json"
# The validation (simulation under the logged input) runs with --validate or --report.
CASES=$(sed -n 's/^# case //p' "$G/cases.txt")
while IFS='|' read -r name args; do
  name=$(echo "$name" | xargs)
  args=${args//@RUNS@/$RUNS}
  args=${args//@W@/$W}
  # shellcheck disable=SC2086
  "$BIN" $BASE $args --out "$W/$name.yaml" >"$W/$name.json" 2>"$W/$name.txt"
  for f in json txt yaml; do sed "s#$W#@W@#g" "$W/$name.$f" >"$G/$name.$f"; done
  if [[ -d "$W/$name.report" ]]; then
    sed "s#$W#@W@#g" "$W/$name.report/identification.json" >"$G/$name.report.json"
    sed "s#$W#@W@#g" "$W/$name.report/identification.txt" >"$G/$name.report.txt"
    (cd "$W/$name.report" && LC_ALL=C ls -1) >"$G/$name.files"
  fi
done <<<"$CASES"
