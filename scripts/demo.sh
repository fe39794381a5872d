#!/usr/bin/env bash
# Sets up everything and runs the demo: installs missing Debian packages, builds, then
# `rsslam demo` shows the point of rsslam on the built-in synthetic sequence:
#   1. simulates (once; cached in demo-output/cache/) one hand-held motion (the `handheld`
#      preset: turns and jerk as recorded hand-held motion has them; photographs on the walls)
#      twice, global shutter and rolling shutter (30 ms readout at 30 fps), with exact ground truth;
#   2. runs GS/off, RS/off (plain LSD-SLAM), RS/rectify-rotation (eq. 3.2), RS/rectify (eq. 3.5)
#      — and RS/aware once the system has it — each as a short stability experiment
#      (eqs. 3.6–3.7), two runs at once;
#   3. prints one table (ATE, Hedborg error, lost frames, frames/s, mu_runs +- sigma_runs) and
#      writes demo-output/report/ (index.html: the interactive report, rsslam view; table.md /
#      .json, trajectories.svg, example_frame.png).
# Any option is passed on to `rsslam demo`, e.g.
#   scripts/demo.sh --preset fast --frames 240     another motion / length
#   scripts/demo.sh --preset slow --frames 150 --sequence-seed 1 --texture procedural
#                                                  the demo's sequence before the hand-held one
#   scripts/demo.sh --full                         the full stability experiment (slower)
#   scripts/demo.sh --dataset my_seq --gt my_seq/groundtruth.txt   your own sequence
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
exec ./build/apps/rsslam/rsslam demo --out demo-output "$@"
