#!/usr/bin/env bash
# Whole-process wall time of `wmrid identify` against the scipy peer (../shared/peer/peer_id.py),
# same inputs, same machine, A/B interleaved pairs; prints per workload the median of each side
# and the median of the per-pair ratios peer / wmrid (> 1: wmrid is faster), and checks that the
# peer's estimates equal wmrid's least squares to 1e-6 relative.
#   bench/peer-ratio.sh                      5 pairs, shipped runs and a 60-minute 100 Hz log
#   PAIRS=9 MINUTES="6 60" BUILD=build bench/peer-ratio.sh
# Workloads (the long log is SYNTHETIC: `wmrid simulate` of datasets/concic3/truth.yaml at 100 Hz,
# no load, seed 7, under two sums of sines on the DAC, the command table made by this script):
#   shipped-ls   wmrid with instruments none      vs the peer
#   shipped      wmrid's default (instruments)    vs the peer
#   long-N       wmrid with instruments none, span 30, chunks of 500, vs the peer with --span 30,
#                the load-free set in its first pass and the set wmrid ends with in its second
# Run it on a quiet machine: other load inflates both sides, but not equally.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${BUILD:-build}
PAIRS=${PAIRS:-5}
MINUTES=${MINUTES:-60}
PEER=${PEER:-../shared/peer/peer_id.py}
PY=${PY:-/usr/bin/python3}
WMRID="$BUILD/apps/wmrid"
[ -x "$WMRID" ] || { echo "peer-ratio: $WMRID not built (cmake --build $BUILD --target wmrid)" >&2; exit 2; }
[ -f "$PEER" ] || { echo "peer-ratio: the peer $PEER is absent" >&2; exit 2; }
work=$(mktemp -d)
if [ -n "${KEEP:-}" ]; then echo "peer-ratio: inputs and outputs kept in $work"; else trap 'rm -rf "$work"' EXIT; fi

"$WMRID" calibrate all --dir datasets/concic3/calibration --out "$work/cal.yaml" >/dev/null 2>&1

# The peer reads the parameter schema from before the robot descriptions: the nominal model in it
# (bench/peer-nominal-old-schema.yaml, checked here to convert to the shipped model value for
# value) and the calibration's drive constants under its key 'drive' (wmrid writes 'drives').
PEER_NOMINAL=bench/peer-nominal-old-schema.yaml
"$WMRID" convert-params --in "$PEER_NOMINAL" --out "$work/nominal-converted.yaml" >/dev/null
"$PY" - "$work/nominal-converted.yaml" datasets/concic3/nominal.yaml "$work/cal.yaml" "$work/peer-cal.json" <<'PYEOF'
import json, sys, yaml
def read(path):
    text = open(path).read()
    return yaml.safe_load(text.split("\n", 1)[1] if text.startswith("%YAML") else text)
def same(a, b):
    if isinstance(a, dict):
        return isinstance(b, dict) and a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
    if isinstance(a, list):
        return isinstance(b, list) and len(a) == len(b) and all(same(u, v) for u, v in zip(a, b))
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return float(a) == float(b)
    return a == b
if not same(read(sys.argv[1]), read(sys.argv[2])):
    sys.exit("peer-ratio: bench/peer-nominal-old-schema.yaml is not datasets/concic3/nominal.yaml in the old schema")
json.dump({"drive": read(sys.argv[3])["drives"]}, open(sys.argv[4], "w"))
PYEOF
sed 's/^\(instruments:\).*/\1 { type: none }/' datasets/concic3/identify.yaml > "$work/ls.yaml"
grep -q '^instruments: { type: none }' "$work/ls.yaml" || { echo "peer-ratio: cannot set instruments: none" >&2; exit 2; }

# wall seconds of one command, its stdout to $2
wall() {
  local out=$1
  shift
  local t0 t1
  t0=$(date +%s%N)
  "$@" >"$out" 2>"$out.err" || { echo "peer-ratio: failed: $*" >&2; cat "$out.err" >&2; exit 1; }
  t1=$(date +%s%N)
  echo "$(( (t1 - t0) / 1000 ))e-6"
}

# workload NAME -- WMRID_ARGS... -- PEER_ARGS...
workload() {
  local name=$1
  shift
  local -a a=() b=()
  shift  # --
  while [ "$1" != "--" ]; do a+=("$1"); shift; done
  shift
  b=("$@")
  if [ -n "${FREE_FROM_WMRID:-}" ]; then
    # The peer has no identifiability analysis: give it the set wmrid ends with (an untimed run).
    "$WMRID" identify "${a[@]}" --out "$work/$name.yaml" --json >"$work/$name.free.json" 2>/dev/null
    local free
    free=$("$PY" -c '
import json, sys
names = ["base.effective_mass_kg", "base.effective_yaw_inertia_kgm2", "tire.rolling_coefficient",
         "tire.speed_coefficient_s_per_m", "load.mass_kg", "base.load_first_moment_kgm", "load.pivot_damping_Nms"]
w = json.load(open(sys.argv[1]))["parameters"]
print(",".join(str(i) for i, n in enumerate(names) if w.get(n, {}).get("estimated")))' "$work/$name.free.json")
    b+=(--free1 "$FREE_FROM_WMRID" --free "$free")
  fi
  local -a ta=() tb=()
  for ((k = 0; k < PAIRS; ++k)); do
    ta+=("$(wall "$work/$name.wmrid.json" "$WMRID" identify "${a[@]}" --out "$work/$name.yaml" --json)")
    tb+=("$(wall "$work/$name.peer.json" "$PY" "$PEER" "${b[@]}")")
  done
  "$PY" - "$name" "$work/$name.wmrid.json" "$work/$name.peer.json" "${ta[*]}" "${tb[*]}" "$COMPARE" <<'PYEOF'
import json, statistics, sys
name, fw, fp, ta, tb, compare = sys.argv[1:7]
ta = [float(v) for v in ta.split()]; tb = [float(v) for v in tb.split()]
ratios = [b / a for a, b in zip(ta, tb)]
line = f"{name:12s} wmrid {statistics.median(ta):7.3f} s  peer {statistics.median(tb):7.3f} s  ratio peer/wmrid {statistics.median(ratios):6.2f}  ({len(ta)} pairs)"
if compare == "1":
    w = json.load(open(fw))["parameters"]; p = json.load(open(fp))["estimates"]
    worst, which = 0.0, ""
    for k, v in p.items():
        if k in w and w[k].get("estimated") and "std_gn" in v:
            d = abs(v["value"] - w[k]["value"]) / abs(w[k]["value"])
            if d >= worst:
                worst, which = d, k
    line += f"  estimates max rel diff {worst:.1e} ({which})" + ("" if worst <= 1e-6 else "  ABOVE 1e-6")
print(line)
PYEOF
}

echo "peer-ratio: $(nproc) cores, $(uname -m), $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), load $(cut -d' ' -f1-3 /proc/loadavg)"
common=(--params datasets/concic3/nominal.yaml --calibration "$work/cal.yaml" --log-dir datasets/concic3/runs)
peer_common=(--params "$PEER_NOMINAL" --calibration "$work/peer-cal.json" --log-dir datasets/concic3/runs)
COMPARE=1 workload shipped-ls -- "${common[@]}" --config "$work/ls.yaml" -- "${peer_common[@]}"
COMPARE=0 workload shipped -- "${common[@]}" -- "${peer_common[@]}"

sed 's/^   period_s: 0.1$/   period_s: 0.01/' datasets/concic3/truth.yaml > "$work/truth100.yaml"
sed 's/^   period_s: 0.1$/   period_s: 0.01/' datasets/concic3/nominal.yaml > "$work/nominal100.yaml"
sed 's/^wheel_difference_span: 3$/wheel_difference_span: 30/; s/^chunk_samples: 50$/chunk_samples: 500/' "$work/ls.yaml" > "$work/long.yaml"
for m in $MINUTES; do
  "$PY" - "$m" "$work/commands$m.csv" <<'PYEOF'
import math, sys
n = int(sys.argv[1]) * 6000
with open(sys.argv[2], "w") as f:
    f.write("t_s,dac_left_V,dac_right_V\n")
    for k in range(n):
        t = 0.01 * k
        fw = 4.0 * math.sin(2 * math.pi * t / 23.0) + 1.5 * math.sin(2 * math.pi * t / 5.3)
        tu = 2.5 * math.sin(2 * math.pi * t / 7.7) + 1.0 * math.sin(2 * math.pi * t / 2.9)
        f.write(f"{t:.2f},{fw - tu:.6f},{fw + tu:.6f}\n")
PYEOF
  "$WMRID" simulate --params "$work/truth100.yaml" --commands "$work/commands$m.csv" --log "$work/run$m.csv" --seed 7 --no-load >/dev/null
  COMPARE=1 FREE_FROM_WMRID=0,1,2,3 workload "long-$m" -- --params "$work/nominal100.yaml" --calibration "$work/cal.yaml" \
      --log "$work/run$m.csv" --config "$work/long.yaml" -- \
      --params "$PEER_NOMINAL" --calibration "$work/peer-cal.json" --period 0.01 --span 30 \
      --log "$work/run$m.csv"
done
