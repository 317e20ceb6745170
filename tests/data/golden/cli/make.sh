#!/usr/bin/env bash
# Regenerates the golden outputs of every subcommand but identify (tests/data/golden/identify/ has
# its own) on the shipped CONCIC III data. tests/apps/test_golden_cli.cpp runs the same commands
# (cases.txt) and compares: numbers to 1e-9 relative, everything else identical.
#   tests/data/golden/cli/make.sh [path/to/wmrid]      (run from the project root)
set -euo pipefail
wmrid=${1:-build/apps/wmrid}
here=tests/data/golden/cli
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# The inputs the cases read that are themselves outputs: the calibration and an identified file.
"$wmrid" calibrate all --dir datasets/concic3/calibration --out "$here/calibration.yaml" >/dev/null
"$wmrid" identify --params datasets/concic3/nominal.yaml --calibration "$here/calibration.yaml" \
  --log-dir datasets/concic3/runs --out "$here/identified.yaml" >/dev/null
while IFS='|' read -r name args; do
  [ -n "$name" ] && [ "${name:0:1}" != "#" ] || continue
  args=${args//@TMP@/$tmp}
  # shellcheck disable=SC2086
  "$wmrid" $args 2>/dev/null | sed "s#$tmp#@TMP@#g" > "$here/$name.out"
done < "$here/cases.txt"
echo "golden: wrote $(ls "$here"/*.out | wc -l) outputs to $here"
