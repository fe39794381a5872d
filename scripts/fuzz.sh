#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/) with clang in build-fuzz/ and runs each for N seconds.
#   scripts/fuzz.sh                 every target, 60 s each (the smoke run)
#   scripts/fuzz.sh 3600            every target, an hour each (a long run)
#   scripts/fuzz.sh 600 ply rgb_txt only these targets
# New inputs that reach new code go to build-fuzz/corpus/<target>/ (the committed seeds in
# fuzz/corpus/<target>/ are only read). A crash leaves its input in build-fuzz/artifacts/<target>/
# and makes this script exit non-zero; reproduce with build-fuzz/fuzz/fuzz_<target> <file>, then
# add the input as a regression test beside the parser's tests (and to fuzz/corpus/<target>/ as
# regression_<what>.<ext>, so every later run replays it first). See fuzz/README.md.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
shift || true
BUILD_DIR=${BUILD_DIR:-build-fuzz}

if [[ $# -gt 0 ]]; then
  targets=("$@")
else
  targets=()
  for f in fuzz/*_fuzzer.cc; do
    n=$(basename "$f" _fuzzer.cc)
    targets+=("$n")
  done
fi

RSSLAM_WITH_CLANG=1 bash scripts/install-deps.sh
san="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  -DRSSLAM_BUILD_FUZZ=ON -DRSSLAM_BUILD_TESTS=OFF -DRSSLAM_BUILD_BENCH=OFF \
  -DCMAKE_CXX_FLAGS="$san" >/dev/null
build_targets=()
for t in "${targets[@]}"; do build_targets+=("fuzz_$t"); done
cmake --build "$BUILD_DIR" --parallel "$(nproc)" --target "${build_targets[@]}"

# The calibration and trajectory targets hand their input to the readers through a scratch file;
# a memory-backed temporary folder keeps that off the disk.
if [[ -z ${TMPDIR:-} && -d /dev/shm && -w /dev/shm ]]; then export TMPDIR=/dev/shm; fi

failed=()
for t in "${targets[@]}"; do
  corpus="$BUILD_DIR/corpus/$t"
  artifacts="$BUILD_DIR/artifacts/$t"
  mkdir -p "$corpus" "$artifacts"
  echo "== fuzz_$t for ${seconds} s"
  if ! UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 "$BUILD_DIR/fuzz/fuzz_$t" \
      -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
      -print_final_stats=1 -artifact_prefix="$artifacts/" "$corpus" "fuzz/corpus/$t" \
      2>"$BUILD_DIR/fuzz_$t.log"; then
    failed+=("$t")
    tail -n 40 "$BUILD_DIR/fuzz_$t.log"
  fi
  grep -E "^stat::(number_of_executed_units|new_units_added)|cov: " "$BUILD_DIR/fuzz_$t.log" | tail -n 3
done

if [[ ${#failed[@]} -gt 0 ]]; then
  echo "fuzz.sh: crashes in: ${failed[*]} (inputs in $BUILD_DIR/artifacts/)" >&2
  exit 1
fi
echo "fuzz.sh: ${#targets[@]} targets, ${seconds} s each, no crash"
