#!/usr/bin/env bash
# Peak resident memory of a long `rsslam run`, sampled as the run goes.
#   bench/memory/peak_rss.sh [frames] [preset] [work_dir] [runners]
#     frames    length of the simulated sequence (default 3000)
#     preset    simulator motion preset (default slow)
#     work_dir  where the sequence and the run's outputs go (default build/bench_memory)
#     runners   "sync", "threaded" or both (default "sync threaded"), one run each
# Simulates the sequence (kept between calls of the same length and preset), runs
# `rsslam run` on its global-shutter copy under /usr/bin/time -v, and samples VmHWM / VmRSS of the
# process from /proc every second together with the number of poses written so far
# (trajectory.txt is flushed per frame). Prints the peak RSS reached by frame 1000, 2000, ...
# and the overall peak (time -v's "Maximum resident set size"). Samples go to
# work_dir/rss_samples_<runner>.tsv: seconds, poses written, VmRSS kB, VmHWM kB. RSSLAM_RUN_ARGS adds
# options to the run (e.g. "--max-frames 1000" for a shorter run on the same sequence).
set -euo pipefail
cd "$(dirname "$0")/../.."
frames=${1:-3000}
preset=${2:-slow}
work=${3:-build/bench_memory}
runners=${4:-sync threaded}
cli=${RSSLAM_CLI:-build/apps/rsslam/rsslam}
[[ -x $cli ]] || { echo "peak_rss.sh: no $cli (build the rsslam target first)" >&2; exit 2; }

seq="$work/seq_${preset}_${frames}"
if [[ ! -f $seq/gs/times.txt ]]; then
  echo "== simulating $frames frames ($preset) into $seq"
  "$cli" simulate --texture procedural --preset "$preset" --frames "$frames" --seed 3 --quiet --out "$seq"
fi
for runner in $runners; do
  out="$work/run_${preset}_${frames}_${runner}"
  rm -rf "$out"
  samples="$work/rss_samples_${runner}.tsv"
  : >"$samples"

  echo "== rsslam run --runner $runner on $seq/gs"
  /usr/bin/time -v -o "$work/time_v_${runner}.txt" "$cli" run --dataset "$seq/gs" --out "$out" \
    --quiet --seed 1 --runner "$runner" ${RSSLAM_RUN_ARGS:-} >"$work/run_log_${runner}.txt" 2>&1 &
  timer_pid=$!
  start=$(date +%s)
  run_pid=""
  while kill -0 "$timer_pid" 2>/dev/null; do
    [[ -z $run_pid ]] && run_pid=$(pgrep -P "$timer_pid" || true)
    if [[ -n $run_pid && -r /proc/$run_pid/status ]]; then
      rss=$(awk '/^VmRSS:/ {print $2}' "/proc/$run_pid/status" 2>/dev/null || true)
      hwm=$(awk '/^VmHWM:/ {print $2}' "/proc/$run_pid/status" 2>/dev/null || true)
      poses=0
      [[ -f $out/trajectory.txt ]] && poses=$(($(wc -l <"$out/trajectory.txt") - 1))
      [[ -n $rss ]] && echo -e "$(($(date +%s) - start))\t$poses\t$rss\t$hwm" >>"$samples"
    fi
    sleep 1
  done
  wait "$timer_pid" || { echo "peak_rss.sh: the run failed:" >&2; tail -n 5 "$work/run_log_${runner}.txt" >&2; exit 1; }

  echo "poses_written  peak_rss_MB_so_far"
  step=1000
  awk -v step="$step" -F'\t' '
    { while ($2 >= next_mark + step) { next_mark += step; printf "%13d  %18.1f\n", next_mark, $4 / 1024 } }
    END { printf "%13d  %18.1f  (last sample)\n", $2, $4 / 1024 }' next_mark=0 "$samples"
  grep -E "Maximum resident set size|Elapsed \(wall clock\)|User time|System time" "$work/time_v_${runner}.txt"
  grep -E '"(frames|tracked|lost|keyframes)"' "$out/summary.json" | tr -d ' ,' | paste -sd ' '
done
