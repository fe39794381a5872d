#!/usr/bin/env bash
# The real-motion baseline (docs/real-motion-twins.md): every twin of scripts/real-motion-twins.sh
# run in every mode — GS off; RS off, rectify-rotation, rectify, aware — with the default
# options (synchronous), once per run seed, each evaluated against the twin's ground truth
# (Sim(3) alignment). Prints a Markdown table of ATE / path length (mean over the run seeds, with
# their range) and lost frames (per seed), and writes OUT/table.md and OUT/results.csv.
#
#   scripts/real-motion-table.sh --out DIR [--frames 300] [--seeds 0,1,2] [--only NAME[,NAME...]]
#                                [--setups gs:off,rs:aware] [any option of `rsslam run` after --]
#
# Twins are made in DIR/twins (kept: a second call reuses them); runs go to DIR/runs.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
CLI="${RSSLAM_CLI:-$ROOT/build/apps/rsslam/rsslam}"
OUT="" FRAMES=300 SEEDS=0,1,2 ONLY="" RUN_ARGS=()
SETUPS=gs:off,rs:off,rs:rectify-rotation,rs:rectify,rs:aware
while [[ $# -gt 0 ]]; do
  case "$1" in
    --out) OUT="$2"; shift 2 ;;
    --frames) FRAMES="$2"; shift 2 ;;
    --seeds) SEEDS="$2"; shift 2 ;;
    --only) ONLY="$2"; shift 2 ;;
    --setups) SETUPS="$2"; shift 2 ;;
    --) shift; RUN_ARGS=("$@"); break ;;
    *) echo "real-motion-table: unknown option '$1'" >&2; exit 2 ;;
  esac
done
[[ -n "$OUT" ]] || { echo "real-motion-table: --out DIR is required" >&2; exit 2; }
mkdir -p "$OUT/twins" "$OUT/runs"

TWINS=()
while read -r name; do
  if [[ -z "$ONLY" || ",$ONLY," == *",$name,"* ]]; then TWINS+=("$name"); fi
done < <(bash "$ROOT/scripts/real-motion-twins.sh" --list)
for name in "${TWINS[@]}"; do
  if [[ ! -f "$OUT/twins/$name/sequence.json" ]]; then
    bash "$ROOT/scripts/real-motion-twins.sh" --out "$OUT/twins" --frames "$FRAMES" --only "$name" ||
      echo "real-motion-table: $name: no twin (see above)"
  fi
done

CSV="$OUT/results.csv"
echo "twin,setup,seed,frames,lost,ate_m,path_m,ate_percent,wall_s" > "$CSV"
for name in "${TWINS[@]}"; do
  seq="$OUT/twins/$name"
  [[ -f "$seq/sequence.json" ]] || continue
  for setup in ${SETUPS//,/ }; do
  for SEED in ${SEEDS//,/ }; do
    shutter="${setup%%:*}" mode="${setup#*:}"
    run="$OUT/runs/$name/$shutter-$mode-seed$SEED"
    mkdir -p "$OUT/runs/$name"
    echo "real-motion-table: $name ${shutter^^}/$mode seed $SEED"
    "$CLI" run --dataset "$seq/$shutter" --out "$run" --rolling-shutter "$mode" --seed "$SEED" \
      --quiet "${RUN_ARGS[@]}" > "$run.log" 2>&1 || { echo "  run failed: $run.log"; continue; }
    "$CLI" eval --gt "$seq/$shutter/groundtruth.txt" --est "$run/trajectory.txt" \
      --json "$run/eval.json" > /dev/null 2>&1 || echo "  eval failed"
    python3 - "$seq/sequence.json" "$run/summary.json" "$run/eval.json" \
      "$name" "${shutter^^}/$mode" "$SEED" >> "$CSV" <<'EOF'
import json, sys
seq = json.load(open(sys.argv[1]))
summary = json.load(open(sys.argv[2]))
try:
    ate = json.load(open(sys.argv[3]))["results"][0]["ate_translation_m"]["rmse"]
except (OSError, KeyError, IndexError, ValueError):
    ate = float("nan")
path = seq["path_length_m"]
print(f"{sys.argv[4]},{sys.argv[5]},{sys.argv[6]},{summary['frames']},{summary['lost']},"
      f"{ate:.6f},{path:.4f},{100 * ate / path:.3f},{summary['wall_s']:.1f}")
EOF
  done
  done
done

python3 - "$CSV" "$OUT/twins" > "$OUT/table.md" <<'EOF'
import csv, json, os, sys
rows = list(csv.DictReader(open(sys.argv[1])))
setups = ["GS/off", "RS/off", "RS/rectify-rotation", "RS/rectify", "RS/aware"]
print("| twin | deg/s mean / p95 | path m | " + " | ".join(setups) + " |")
print("|---" * (3 + len(setups)) + "|")
for twin in dict.fromkeys(r["twin"] for r in rows):
    seq = json.load(open(os.path.join(sys.argv[2], twin, "sequence.json")))
    rate = seq["angular_rate_dps"]  # of the rendered motion
    rate_text = f"{rate['mean']:.0f} / {rate['p95']:.0f}"
    cells = []
    for s in setups:
        runs = [r for r in rows if r["twin"] == twin and r["setup"] == s]
        if not runs:
            cells.append("–")
            continue
        ate = [float(r["ate_percent"]) for r in runs]
        lost = [int(r["lost"]) for r in runs]
        text = f"{sum(ate) / len(ate):.2f} %"
        if len(ate) > 1:
            text += f" ({min(ate):.2f}–{max(ate):.2f})"
        if any(lost):
            text += ", " + "/".join(str(n) for n in lost) + " lost"
        cells.append(text)
    print(f"| {twin} | {rate_text} | {seq['path_length_m']:.2f} | " + " | ".join(cells) + " |")
EOF
cat "$OUT/table.md"
