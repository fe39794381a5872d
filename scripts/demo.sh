#!/usr/bin/env bash
# Sets up everything and runs the demo: installs missing Debian packages, builds, then shows the
# point of rsslam on the built-in synthetic sequence:
#   1. `rsslam simulate` renders one hand-held motion twice, global shutter and rolling shutter
#      (30 ms readout at 30 fps), with exact ground truth;
#   2. `rsslam run` on the global-shutter sequence, and on the rolling-shutter sequence with
#      rolling-shutter handling off (plain LSD-SLAM) and with the thesis' row-wise rectification;
#   3. `rsslam eval` compares all three with the ground truth in one table and one plot.
# Outputs go to ./demo-output/. (The single-command `rsslam demo` with the stability experiment
# and report is not built yet; this script runs the same comparison without it.)
#   scripts/demo.sh [--preset slow|medium|fast|shake|loop] [--frames N]
set -euo pipefail
cd "$(dirname "$0")/.."
preset=slow
frames=240
while [[ $# -gt 0 ]]; do
  case "$1" in
    --preset) preset=$2; shift 2 ;;
    --frames) frames=$2; shift 2 ;;
    *) echo "demo.sh: unknown option $1" >&2; exit 2 ;;
  esac
done

bash scripts/install-deps.sh
bash scripts/build.sh
rsslam=./build/apps/rsslam/rsslam
out=demo-output
mkdir -p "$out"

seq="$out/sequence-$preset-$frames"
if [[ ! -f "$seq/rs/groundtruth.txt" ]]; then
  echo "== simulating '$preset' ($frames frames, global and rolling shutter)"
  "$rsslam" simulate --preset "$preset" --frames "$frames" --seed 1 --out "$seq"
fi

echo "== GS / off"
"$rsslam" run --dataset "$seq/gs" --out "$out/gs-off" --seed 0
echo "== RS / off (plain LSD-SLAM on a rolling-shutter camera)"
"$rsslam" run --dataset "$seq/rs" --out "$out/rs-off" --seed 0 --rolling-shutter off
echo "== RS / rectify-rotation (eq. 3.2)"
"$rsslam" run --dataset "$seq/rs" --out "$out/rs-rectify-rotation" --seed 0 --rolling-shutter rectify-rotation
echo "== RS / rectify (eq. 3.5)"
"$rsslam" run --dataset "$seq/rs" --out "$out/rs-rectify" --seed 0 --rolling-shutter rectify

echo "== comparison against ground truth (Sim(3) alignment)"
# Copies named after the setup, so the table and the plot say which run is which.
for d in gs-off rs-off rs-rectify-rotation rs-rectify; do cp "$out/$d/trajectory.txt" "$out/$d.txt"; done
"$rsslam" eval --gt "$seq/gs/groundtruth.txt" \
  --est "$out/gs-off.txt" "$out/rs-off.txt" "$out/rs-rectify-rotation.txt" "$out/rs-rectify.txt" \
  --align sim3 --json "$out/comparison.json" --plot "$out/comparison.svg"
echo "table: $out/comparison.json   plot: $out/comparison.svg"
