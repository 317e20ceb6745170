#!/usr/bin/env bash
# The fuzz campaign of the reliability issue: each libFuzzer target for a while (default 30 min),
# two at a time, niced, in fork mode (a crash, timeout or out-of-memory input is saved as an
# artifact and fuzzing goes on). Not part of `make test` (that runs `make fuzz-smoke`: seconds).
#   scripts/fuzz-campaign.sh [seconds] [target ...]     (default: 1800 s, all ten targets)
# Work folder: out/fuzz-campaign/<target>/{corpus,artifacts,log.txt}; the corpus starts from
# fuzz/corpus/<target> and fuzz/regressions/<target>. Each log ends with libFuzzer's
# "#N: cov: C ..." line (N executions, C coverage points). Any file in artifacts/ is a finding:
# replay it with build-fuzz/fuzz/fuzz_<target> <file>, fix, and move it to fuzz/regressions/.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-1800}
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(csv run_log params_yaml params_json amplifier noload trajectory_yaml
                                     trajectory_json preset identify_config import_mapping cdr mcap)
make fuzz-smoke > /dev/null
run() {
  local t=$1 dir=out/fuzz-campaign/$1
  mkdir -p "$dir/corpus" "$dir/artifacts"
  cp -n fuzz/corpus/"$t"/* "$dir/corpus/" 2> /dev/null || true
  [ -d fuzz/regressions/"$t" ] && cp -n fuzz/regressions/"$t"/* "$dir/corpus/" 2> /dev/null || true
  nice -n 19 build-fuzz/fuzz/fuzz_"$t" -fork=1 -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1 \
    -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$dir/artifacts/" "$dir/corpus" > "$dir/log.txt" 2>&1 || true
  echo "$t: $(grep -E '^#[0-9]+: cov' "$dir/log.txt" | tail -1)  artifacts: $(ls "$dir/artifacts" | wc -l)"
}
for ((i = 0; i < ${#targets[@]}; i += 2)); do
  run "${targets[i]}" &
  [ $((i + 1)) -lt ${#targets[@]} ] && run "${targets[i + 1]}" &
  wait
done
