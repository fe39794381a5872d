#!/usr/bin/env bash
# Sets up everything and runs every test: installs missing Debian packages, builds with warnings
# as errors, runs the whole CTest suite.
#   scripts/test.sh              the full suite (what CI runs first)
#   scripts/test.sh --sanitize   also the AddressSanitizer + UBSan build of the unit tests and of
#                                a few corrupted-input cases through the CLI
#   scripts/test.sh --fuzz       also a fuzz smoke run (scripts/fuzz.sh, RSSLAM_FUZZ_SECONDS per
#                                target, default 60)
#   scripts/test.sh --tsan       also the ThreadSanitizer build of the threaded runner's tests and
#                                a short threaded end-to-end run (scripts/tsan.sh)
set -euo pipefail
cd "$(dirname "$0")/.."
sanitize=0
fuzz=0
tsan=0
for a in "$@"; do
  case "$a" in
    --sanitize) sanitize=1 ;;
    --fuzz) fuzz=1 ;;
    --tsan) tsan=1 ;;
    *) echo "test.sh: unknown option $a" >&2; exit 2 ;;
  esac
done

if [[ $sanitize == 1 || $fuzz == 1 || $tsan == 1 ]]; then export RSSLAM_WITH_CLANG=1; fi
bash scripts/install-deps.sh
bash scripts/build.sh -DRSSLAM_WERROR=ON
(cd build && ctest --output-on-failure --timeout 900 -j "$(nproc)")

if [[ $sanitize == 1 ]]; then
  # Only what runs under the sanitizers is built: the unit tests, the CLI and the
  # corrupted-input test. -O1 with line tables (-g1) keeps reports readable and builds faster
  # than -O2 -g. With clang (installed above for the fuzz build too): the instrumented build
  # took 15.6 CPU-minutes against 22.7 with g++, the largest step of this script; it also
  # compiles every source with a second compiler.
  BUILD_DIR=build-asan BUILD_TYPE=RelWithDebInfo \
    BUILD_TARGETS="rsslam_unit_tests rsslam corrupted_input_test" bash scripts/build.sh \
    -DCMAKE_CXX_COMPILER=clang++ \
    -DRSSLAM_SANITIZE=ON -DRSSLAM_BUILD_BENCH=OFF "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG"
  # The three slowest accuracy tests (30–40 s each under the sanitizers) run in the Release
  # suite above only; the code they exercise runs here through the other tests of the same
  # fixtures.
  (cd build-asan && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
     ctest --output-on-failure --timeout 1800 -j "$(nproc)" -L unit \
       -E 'SE3TrackerTest\.ConvergenceBasinSample|DepthMapping\.RandomInitialisationConverges|LoopConstraintTest\.UnrelatedViewsAreRejected')
  # One short end-to-end pass under the sanitizers: a few corrupted-input cases run the
  # sanitized CLI on broken files (a sanitizer report there fails the case). Leak checking is
  # left to the unit tests.
  (cd build-asan && ASAN_OPTIONS=detect_leaks=0 UBSAN_OPTIONS=print_stacktrace=1 \
     ctest --output-on-failure --timeout 1800 -j "$(nproc)" -L e2e \
       -R 'CorruptedInput\.(TruncatedPng|ImageOfAnotherSize|CalibrationOfAnotherImageSize|FlatFramesMidSequence|NanAndInfInCalibration)')
fi

if [[ $tsan == 1 ]]; then
  bash scripts/tsan.sh
fi

if [[ $fuzz == 1 ]]; then
  bash scripts/fuzz.sh "${RSSLAM_FUZZ_SECONDS:-60}"
fi
