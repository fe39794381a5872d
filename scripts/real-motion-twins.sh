#!/usr/bin/env bash
# Makes the project's set of GS/RS twins along recorded camera motion (docs/real-motion-twins.md):
# `rsslam simulate --trajectory` along the motion-capture ground truth of TUM fr1_xyz, fr2_desk
# and fr3_teddy (hand-held) and EuRoC V1_02 (flying, camera = body · cam0's T_BS), plus the
# synthetic `handheld` preset at seeds 0–2. Every twin is OUT/<name>/{gs,rs,sequence.json}.
#
#   scripts/real-motion-twins.sh --out twins/ [--frames 300] [--width 640 --height 480 --fx 500]
#                                [--readout 0.030] [--only NAME[,NAME...]] [--list]
#
# The recordings are read from ../shared/data beside the checkout (or $RSSLAM_DATA_DIR); the CLI
# from build/ (or $RSSLAM_CLI). Twins whose recording is absent are skipped with a note.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
DATA="${RSSLAM_DATA_DIR:-$ROOT/../shared/data}"
CLI="${RSSLAM_CLI:-$ROOT/build/apps/rsslam/rsslam}"
EVO="$DATA/trajectory-eval-data/evo-testdata"
OUT="" FRAMES=300 WIDTH=640 HEIGHT=480 FX=500 READOUT=0.030 ONLY="" LIST=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    --out) OUT="$2"; shift 2 ;;
    --frames) FRAMES="$2"; shift 2 ;;
    --width) WIDTH="$2"; shift 2 ;;
    --height) HEIGHT="$2"; shift 2 ;;
    --fx) FX="$2"; shift 2 ;;
    --readout) READOUT="$2"; shift 2 ;;
    --only) ONLY="$2"; shift 2 ;;
    --list) LIST=1; shift ;;
    *) echo "real-motion-twins: unknown option '$1'" >&2; exit 2 ;;
  esac
done

# name | the recording it needs ("-" for none) | simulate's motion arguments. The stretches
# avoid the recordings' gaps (fr1_xyz at 10.2 s, fr2_desk before 48.6 s); teddy's starts where
# the real images of tum-fr3-teddy-first200 are; V1_02's once the vehicle flies.
TWINS=(
  "fr1_xyz|$EVO/freiburg1_xyz-groundtruth.txt|--trajectory $EVO/freiburg1_xyz-groundtruth.txt --start 12"
  "fr2_desk|$EVO/fr2_desk_groundtruth.txt|--trajectory $EVO/fr2_desk_groundtruth.txt --start 50"
  "teddy|$DATA/tum-fr3-teddy-first200/groundtruth.txt|--trajectory $DATA/tum-fr3-teddy-first200/groundtruth.txt"
  "V1_02|$EVO/V102_groundtruth.csv|--trajectory $EVO/V102_groundtruth.csv --start 20 --body-to-cam $DATA/euroc-v101-micro95/mav0/cam0/sensor.yaml"
  "handheld_s0|-|--preset handheld --seed 0"
  "handheld_s1|-|--preset handheld --seed 1"
  "handheld_s2|-|--preset handheld --seed 2"
)

if [[ $LIST == 1 ]]; then
  for t in "${TWINS[@]}"; do echo "${t%%|*}"; done
  exit 0
fi
[[ -n "$OUT" ]] || { echo "real-motion-twins: --out DIR is required" >&2; exit 2; }
[[ -x "$CLI" ]] || { echo "real-motion-twins: no CLI at $CLI (build first)" >&2; exit 2; }
mkdir -p "$OUT"
failed=()
for t in "${TWINS[@]}"; do
  IFS='|' read -r name needs args <<<"$t"
  if [[ -n "$ONLY" && ",$ONLY," != *",$name,"* ]]; then continue; fi
  if [[ "$needs" != "-" && ! -f "$needs" ]]; then
    echo "real-motion-twins: $name skipped: recording $needs is absent"
    continue
  fi
  echo "real-motion-twins: $name"
  # shellcheck disable=SC2086  # the motion arguments are words
  if ! "$CLI" simulate $args --frames "$FRAMES" --width "$WIDTH" --height "$HEIGHT" --fx "$FX" \
    --readout "$READOUT" --quiet --out "$OUT/$name"; then
    failed+=("$name")
  fi
done
if [[ ${#failed[@]} -gt 0 ]]; then
  echo "real-motion-twins: failed: ${failed[*]}" >&2
  exit 1
fi
