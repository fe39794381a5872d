#!/usr/bin/env bash
# End-to-end speed and memory of `rsslam run` as a user meets it: the wall time of the whole
# command (reading and decoding PNGs, the bootstrap probe, writing every output), its peak RSS
# and its ATE against the ground truth.
#   scripts/bench-end-to-end.sh [frames] [preset] [work_dir] [runners]
#     frames    length of the simulated sequence (default 300)
#     preset    simulator motion preset (default slow)
#     work_dir  where the sequence and the runs go (default build/bench_e2e)
#     runners   "threaded", "sync" or both (default "threaded sync"), run back to back
# Renders a 640 x 480 sequence with photographs on the walls (`rsslam simulate`, kept between
# calls), runs its global-shutter copy under /usr/bin/time -v, and prints per run: frames/s of the
# whole command, the run's own wall_s, peak RSS, ATE (Sim(3)-aligned RMSE and as a share of the
# path length), lost frames, keyframes, the stage timers of summary.json (timing_s, pipeline_s,
# output_s) and the keyframes' memory (keyframe_memory_mb). Options: RSSLAM_CLI (binary),
# RSSLAM_RUN_ARGS (extra run options), REPEAT (runs per runner, default 1; interleaved so that the
# machine's load hits each alike). Prints `uptime`.
set -euo pipefail
cd "$(dirname "$0")/.."
frames=${1:-300}
preset=${2:-slow}
work=${3:-build/bench_e2e}
runners=${4:-threaded sync}
cli=${RSSLAM_CLI:-build/apps/rsslam/rsslam}
repeat=${REPEAT:-1}
[[ -x $cli ]] || { echo "bench-end-to-end.sh: no $cli (build the rsslam target first)" >&2; exit 2; }
command -v python3 >/dev/null || { echo "bench-end-to-end.sh: needs python3" >&2; exit 2; }

seq="$work/seq_${preset}_${frames}"
if [[ ! -f $seq/gs/times.txt ]]; then
  echo "== simulating $frames frames ($preset, photographic textures) into $seq"
  "$cli" simulate --preset "$preset" --frames "$frames" --seed 3 --quiet --out "$seq"
fi
echo "== load before: $(uptime)"
printf '%-9s %3s %7s %8s %8s %8s %9s %9s %5s %4s\n' runner run frames/s wall_s run_wall peak_MB \
  ate_m ate_path% lost kfs
for ((i = 1; i <= repeat; ++i)); do
  for runner in $runners; do
    out="$work/run_${runner}_$i"
    rm -rf "$out"
    start=$(date +%s.%N)
    /usr/bin/time -v -o "$out.time" "$cli" run --dataset "$seq/gs" --out "$out" --quiet \
      --runner "$runner" ${RSSLAM_RUN_ARGS:-} >"$out.log" 2>&1 ||
      { echo "bench-end-to-end.sh: the run failed:" >&2; tail -n 5 "$out.log" >&2; exit 1; }
    end=$(date +%s.%N)
    "$cli" eval --gt "$seq/gs/groundtruth.txt" --est "$out/trajectory.txt" --no-rpe \
      --json "$out/eval.json" >/dev/null
    python3 - "$runner" "$i" "$start" "$end" "$out" "$seq/sequence.json" <<'EOF'
import json, re, sys
runner, i, start, end, out, seq = sys.argv[1:]
s = json.load(open(out + "/summary.json"))
e = json.load(open(out + "/eval.json"))["results"][0]
path_m = json.load(open(seq))["path_length_m"]
rss_kb = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", open(out + ".time").read()).group(1))
wall = float(end) - float(start)
ate = e["ate_translation_m"]["rmse"]
# ATE is in the reference's units after the Sim(3) alignment: metres of the simulated path.
print("%-9s %3s %7.1f %8.2f %8.2f %8.0f %9.4f %9.3f %5d %4d" % (
    runner, i, s["frames"] / wall, wall, s["wall_s"], rss_kb / 1024, ate, 100 * ate / path_m,
    s["lost"], s["keyframes"]))
def line(name, d):
    return "    %-11s " % name + " ".join("%s %.2f" % (k, v) for k, v in d.items())
for key in ("timing_s", "pipeline_s", "output_s"):
    if key in s:
        print(line(key, s[key]))
if "keyframe_memory_mb" in s:
    mb = s["keyframe_memory_mb"]
    print("    %-11s images and depth maps %.1f MB, %.2f MB per keyframe" % (
        "keyframes", mb, mb / max(1, s["keyframes"])))
EOF
  done
done
echo "== load after: $(uptime)"
