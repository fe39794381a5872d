#!/usr/bin/env bash
# ThreadSanitizer run of what the threaded runner touches: the threaded-runner tests and one short
# threaded end-to-end run of the CLI on a simulated sequence. Only those targets are built (clang,
# -O1 with line tables). A data race is a failure; scripts/tsan.supp lists the suppressions, each
# with its reason.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=build-tsan BUILD_TYPE=RelWithDebInfo BUILD_TARGETS="system_test rsslam" \
  bash scripts/build.sh -DCMAKE_CXX_COMPILER=clang++ -DRSSLAM_TSAN=ON -DRSSLAM_BUILD_BENCH=OFF \
  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG"
export TSAN_OPTIONS="halt_on_error=1 exitcode=66 suppressions=$PWD/scripts/tsan.supp"
(cd build-tsan && ctest --output-on-failure --timeout 1800 -R 'ThreadedRunner\.')
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
build-tsan/apps/rsslam/rsslam simulate --preset medium --frames 60 --width 320 --height 240 \
  --fx 250 --seed 3 --quiet --out "$tmp/seq"
for mode in off aware; do
  build-tsan/apps/rsslam/rsslam run --dataset "$tmp/seq/rs" --out "$tmp/run-$mode" --quiet \
    --runner threaded --rolling-shutter "$mode"
done
# Keyframes compacted and spilled to disk by the graph thread while tracking relocalises onto
# old ones, and its solves moving the newest two keyframes only.
printf 'map:\n  full_keyframes: 2\n  compact_in_memory: 0\nloop:\n  active_keyframes: 2\n' \
  >"$tmp/compact.yaml"
build-tsan/apps/rsslam/rsslam run --dataset "$tmp/seq/rs" --out "$tmp/run-compact" --quiet \
  --runner threaded --config "$tmp/compact.yaml"
echo "tsan: threaded runner clean"
