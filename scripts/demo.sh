#!/usr/bin/env bash
# Sets up everything and runs the demo: installs missing Debian packages, builds, and runs
# `rsslam demo` on the built-in synthetic sequence (report in ./report/).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
exec ./build/apps/rsslam/rsslam demo "$@"
