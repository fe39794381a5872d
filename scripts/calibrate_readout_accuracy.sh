#!/usr/bin/env bash
# The accuracy of `rsslam calibrate-readout` on simulated sequences whose readout is known:
# for each motion preset and true readout, simulate, estimate, and print the estimate, its
# confidence interval, whether the interval holds the truth, and the curve's shape.
#   scripts/calibrate_readout_accuracy.sh BUILD_DIR WORK_DIR [presets] [readouts] [extra flags]
# e.g. scripts/calibrate_readout_accuracy.sh build cra "slow medium fast" "0.010 0.020 0.030" --seeds 3 --jobs 2
# Environment: FRAMES (default 100), SIM_SEED (0), SIM_FLAGS (more simulate flags, e.g.
# "--texture procedural"). CPU-heavy: one calibrate-readout runs (steps x seeds) SLAM runs.
set -euo pipefail
build=$1
work=$2
presets=${3:-"slow medium fast"}
readouts=${4:-"0.010 0.020 0.030"}
shift $(( $# < 4 ? $# : 4 ))
extra=("$@")
rsslam=$build/apps/rsslam/rsslam
frames=${FRAMES:-100}
sim_seed=${SIM_SEED:-0}
read -r -a sim_flags <<< "${SIM_FLAGS:-}"
mkdir -p "$work"
printf "%-7s %8s %9s %19s %6s %7s %-12s\n" preset true_ms est_ms interval_ms holds err_% shape
for p in $presets; do
  for r in $readouts; do
    seq=$work/${p}_${r}_s${sim_seed}
    [[ -d $seq/rs ]] || "$rsslam" simulate --preset "$p" --frames "$frames" --seed "$sim_seed" \
      --readout "$r" "${sim_flags[@]}" --quiet --out "$seq" > /dev/null
    "$rsslam" calibrate-readout --dataset "$seq/rs" --out "$seq/cal" --quiet "${extra[@]}" \
      > "$seq/cal.log" 2>&1 || { echo "$p $r: calibrate-readout failed (see $seq/cal.log)"; continue; }
    python3 - "$seq/cal/readout.json" "$p" "$r" <<'PY'
import json, sys
j = json.load(open(sys.argv[1])); t = float(sys.argv[3])
lo, hi = j["interval_s"]; e = j["readout_s"]
print("%-7s %8.1f %9.2f %8.2f - %8.2f %6s %+7.1f %-12s" % (sys.argv[2], 1e3 * t, 1e3 * e, 1e3 * lo,
      1e3 * hi, "yes" if lo <= t <= hi else "no", 100 * (e - t) / t, j["shape"]))
PY
  done
done
