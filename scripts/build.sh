#!/usr/bin/env bash
# Configures and builds rsslam in ./build (Release). Extra arguments go to CMake's configure.
#   BUILD_DIR=build-asan scripts/build.sh -DRSSLAM_SANITIZE=ON
# BUILD_TARGETS (space-separated) builds only those targets instead of everything.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${BUILD_DIR:-build}
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=${BUILD_TYPE:-Release} "$@" >/dev/null
targets=()
for t in ${BUILD_TARGETS:-}; do targets+=(--target "$t"); done
cmake --build "$BUILD_DIR" --parallel "$(nproc)" "${targets[@]}"
