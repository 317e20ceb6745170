#!/usr/bin/env bash
# Tests scripts/check-layers.sh: it passes on the project as it is, and on a copy with a planted
# arrow the table forbids (control/ including identification/, models/ including Ceres, calibration
# linking report) it fails, naming each file and line.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
check="$root/scripts/check-layers.sh"
bash "$check" "$root" >/dev/null || { echo "FAIL: check-layers.sh fails on the project itself"; bash "$check" "$root"; exit 1; }

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for d in models datasets calibration identification control report; do
  [ -d "$root/$d" ] && cp -r "$root/$d" "$tmp/$d"
done
bash "$check" "$tmp" >/dev/null || { echo "FAIL: the copy fails before anything is planted"; exit 1; }

printf '#include "wmrid/identification/identify.hpp"\n' >> "$tmp/control/src/jobs.cpp"
line_c=$(wc -l < "$tmp/control/src/jobs.cpp")
printf '#include <ceres/ceres.h>\n' >> "$tmp/models/include/wmrid/models/params.hpp"
line_m=$(wc -l < "$tmp/models/include/wmrid/models/params.hpp")
printf 'target_link_libraries(wmrid_calibration PUBLIC wmrid::report)\n' >> "$tmp/calibration/CMakeLists.txt"
line_k=$(wc -l < "$tmp/calibration/CMakeLists.txt")

set +e
out=$(bash "$check" "$tmp" 2>&1)
rc=$?
set -e
fail=0
[ "$rc" -eq 1 ] || { echo "FAIL: exit $rc with planted arrows, expected 1"; fail=1; }
for want in "control/src/jobs.cpp:$line_c: layer 'control' may not include wmrid/identification/" \
            "models/include/wmrid/models/params.hpp:$line_m: layer 'models' may not include <ceres/ceres.h>" \
            "calibration/CMakeLists.txt:$line_k: layer 'calibration' may not link wmrid::report"; do
  grep -qF "$want" <<<"$out" || { echo "FAIL: expected the line: $want"; fail=1; }
done
[ "$fail" -eq 0 ] || { echo "$out"; exit 1; }
echo "check-layers: passes on the project, names the 3 planted arrows by file and line"
