#!/usr/bin/env bash
# Times one experiment three ways on this machine, one after the other (docs/scale-out.md,
# "Measurements"): local `rsslam stability --jobs 2` per setup, the same experiment planned and run
# by GNU parallel --jobs 2, and planned and run by a one-node Slurm (scripts/slurm-local.sh).
# Every run is needed (--successes = --max-runs), so the three do the same runs.
#   scripts/scale-out-timing.sh BUILD_DIR OUT_DIR [FRAMES] [RUNS]
# Prints one line per way: wall seconds (plan, incl. its measured run, + launcher) and the load.
set -euo pipefail
build=$(cd "$1" && pwd)
out=$2
frames=${3:-150}
runs=${4:-5}
rsslam=$build/apps/rsslam/rsslam
here=$(cd "$(dirname "$0")" && pwd)
rm -rf "$out"
mkdir -p "$out"
out=$(cd "$out" && pwd)
"$rsslam" simulate --texture procedural --preset slow --frames "$frames" --seed 1 --quiet \
  --out "$out/seq"
data=(--dataset "$out/seq/rs" --gt "$out/seq/rs/groundtruth.txt" --successes "$runs"
  --max-runs "$runs")
now() { date +%s.%N; }
load() { awk '{print $1}' /proc/loadavg; }
elapsed() { awk -v a="$1" -v b="$2" 'BEGIN {printf "%.1f", b - a}'; }

t0=$(now); l0=$(load)
for mode in off rectify; do
  "$rsslam" stability "${data[@]}" --rolling-shutter "$mode" --jobs 2 --out "$out/local-$mode" >/dev/null
done
t1=$(now)
echo "local stability --jobs 2: $(elapsed "$t0" "$t1") s (load before $l0, after $(load))"

t0=$(now); l0=$(load)
"$rsslam" stability "${data[@]}" --rolling-shutter off,rectify --plan "$out/parallel" >/dev/null
t1=$(now)
bash "$out/parallel/run-parallel.sh" --jobs 2 >/dev/null
t2=$(now)
echo "GNU parallel --jobs 2: $(elapsed "$t0" "$t2") s = plan $(elapsed "$t0" "$t1") + run $(elapsed "$t1" "$t2") (load before $l0, after $(load))"

conf=$(bash "$here/slurm-local.sh" start | tail -1)
export "${conf?}"
trap 'bash "$here/slurm-local.sh" stop "$(dirname "$SLURM_CONF")" >/dev/null' EXIT
t0=$(now); l0=$(load)
"$rsslam" stability "${data[@]}" --rolling-shutter off,rectify --plan "$out/slurm" >/dev/null
t1=$(now)
sbatch --wait --quiet "$out/slurm/run-slurm.sbatch"
t2=$(now)
echo "one-node Slurm: $(elapsed "$t0" "$t2") s = plan $(elapsed "$t0" "$t1") + sbatch --wait $(elapsed "$t1" "$t2") (load before $l0, after $(load))"
"$rsslam" stability --collect "$out/slurm" | grep -E "^seq/rs"
