#!/usr/bin/env bash
# Regenerates every shipped run log of this folder, bit for bit (SYNTHETIC data).
# Plant: datasets/concic3/truth.yaml (with floor disturbance and sensor noise);
# controllers: built from datasets/concic3/nominal.yaml; one fixed seed per run.
# Usage (from the project root, after `make`): bash datasets/concic3/runs/generate.sh [WMRID] [OUT_DIR]
set -euo pipefail
WMRID=${1:-build/apps/wmrid}
OUT=${2:-datasets/concic3/runs}
D=datasets/concic3
mkdir -p "$OUT/ff_tables" "$OUT/commands"
seed=101
for traj in SL_1 SL_2 LC_1 LC_2; do
  for ctrl in PD FF CT; do
    "$WMRID" run --plant "$D/truth.yaml" --controller "$ctrl" --controller-params "$D/nominal.yaml" \
      --trajectory "$traj" --log "$OUT/${traj}_${ctrl}.csv" --ff-table "$OUT/ff_tables/${traj}_${ctrl}.csv" \
      --seed "$seed" >/dev/null
    seed=$((seed + 1))
  done
done
# Swing release: the robot at rest, DAC at 0 V for 60 s, the load let go from 0.1 rad.
{
  echo "t_s,dac_left_V,dac_right_V"
  for k in $(seq 0 599); do printf '%d.%d,0,0\n' $((k / 10)) $((k % 10)); done
} > "$OUT/commands/swing_release.csv"
"$WMRID" simulate --params "$D/truth.yaml" --commands "$OUT/commands/swing_release.csv" \
  --initial-swing 0.1 --log "$OUT/swing_release.csv" --seed "$seed" >/dev/null
