#!/usr/bin/env bash
# Checks the layer arrows of DESIGN.md §1 and §10: every `#include "wmrid/<layer>/..."` in a
# layer's sources, every third-party header a layer may not use, and every wmrid target or
# library a layer's CMakeLists.txt links. Prints each arrow the table does not allow as
# file:line: message and exits 1 if there is one.
#
#   scripts/check-layers.sh [ROOT]     (ROOT: the project's top folder, default: this script's ..)
#
# The table (a layer may use the layers listed after it; apps/, python/, tests/, bench/ and fuzz/
# may use every layer):
#   models:         (none)                     third party: Eigen, Boost headers
#   datasets:       models                     + OpenCV core (cv::FileStorage), sqlite3, zstd, lz4
#   calibration:    models datasets            + Ceres
#   identification: models datasets            + Ceres; OpenCV core's cv::FileNode only, for the
#                   config reader that parses through datasets/structured_file.hpp
#   control:        models datasets            (no Ceres, no OpenCV)
#   report:         models datasets calibration identification control   + OpenCV core, imgproc,
#                   imgcodecs (report draws the results the other layers hand it)
set -euo pipefail
root=${1:-"$(cd "$(dirname "$0")/.." && pwd)"}
cd "$root"

declare -A allowed=(
  [models]=""
  [datasets]="models"
  [calibration]="models datasets"
  [identification]="models datasets"
  [control]="models datasets"
  [report]="models datasets calibration identification control"
)
# Third-party include prefixes a layer may not use (extended regular expressions).
declare -A banned_headers=(
  [models]='^(ceres/|opencv2/|CLI/|nlohmann/|sqlite3|zstd|lz4)'
  [datasets]='^(ceres/|opencv2/(imgproc|imgcodecs|highgui)|CLI/)'
  [calibration]='^(opencv2/|CLI/)'
  [identification]='^(opencv2/(imgproc|imgcodecs|highgui|[a-bd-z])|CLI/)'
  [control]='^(ceres/|opencv2/|CLI/)'
  [report]='^(ceres/|CLI/)'
)
# Libraries a layer's CMakeLists.txt may not link.
declare -A banned_libs=(
  [models]='Ceres::ceres|opencv_|CLI11'
  [datasets]='Ceres::ceres|opencv_imgproc|opencv_imgcodecs|opencv_highgui|CLI11'
  [calibration]='opencv_|CLI11'
  [identification]='opencv_|CLI11'
  [control]='Ceres::ceres|opencv_|CLI11'
  [report]='Ceres::ceres|CLI11'
)

bad=0
report() { echo "$1"; bad=1; }

for layer in "${!allowed[@]}"; do
  [ -d "$layer" ] || continue
  ok=" $layer ${allowed[$layer]} "
  while IFS= read -r -d '' f; do
    # "wmrid/<layer>/..." includes, with their line numbers.
    while IFS=: read -r line used; do
      [ -n "$used" ] || continue
      case "$ok" in
        *" $used "*) ;;
        *) report "$f:$line: layer '$layer' may not include wmrid/$used/ (allowed: ${allowed[$layer]:-none})" ;;
      esac
    done < <(grep -nE '^[[:space:]]*#[[:space:]]*include[[:space:]]*[<"]wmrid/' "$f" |
             sed -E 's/^([0-9]+):.*wmrid\/([a-z_]+)\/.*/\1:\2/')
    # Third-party headers.
    while IFS=: read -r line header; do
      [ -n "$header" ] || continue
      if [[ "$header" =~ ${banned_headers[$layer]} ]]; then
        report "$f:$line: layer '$layer' may not include <$header>"
      fi
    done < <(grep -nE '^[[:space:]]*#[[:space:]]*include[[:space:]]*<' "$f" |
             sed -E 's/^([0-9]+):[^<]*<([^>]+)>.*/\1:\2/')
  done < <(find "$layer" \( -name '*.hpp' -o -name '*.h' -o -name '*.cpp' -o -name '*.cc' \) -print0)

  # CMake: wmrid targets and libraries this layer links (the wmrid_layer DEPS / PRIVATE_DEPS
  # lists and any target_link_libraries).
  cm="$layer/CMakeLists.txt"
  [ -f "$cm" ] || continue
  while IFS=: read -r line text; do
    for dep in $(grep -oE 'wmrid::[a-z_]+' <<<"$text" || true); do
      used=${dep#wmrid::}
      used=${used%_config}  # identification_config is part of identification
      case "$ok" in
        *" $used "*) ;;
        *) report "$cm:$line: layer '$layer' may not link $dep (allowed: ${allowed[$layer]:-none})" ;;
      esac
    done
    lib=$(grep -oE "${banned_libs[$layer]}" <<<"$text" | head -1 || true)
    [ -z "$lib" ] || report "$cm:$line: layer '$layer' may not link $lib"
  done < <(grep -nE 'DEPS|target_link_libraries|^[[:space:]]+(wmrid::|Ceres::|opencv_|CLI11)' "$cm" | grep -v '^[0-9]*:[[:space:]]*#')
done

if [ "$bad" -ne 0 ]; then
  echo "check-layers: an arrow above is not in DESIGN.md §1's table (scripts/check-layers.sh lists it)"
  exit 1
fi
echo "check-layers: every include and link follows DESIGN.md §1"
