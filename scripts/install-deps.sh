#!/usr/bin/env bash
# Installs rsslam's build and test dependencies from Debian 12 packages. Idempotent: packages
# already installed are skipped, and apt-get runs only when something is missing.
# Needs root (or sudo) only when something must be installed.
set -euo pipefail

PACKAGES=(
  build-essential cmake pkg-config git
  libeigen3-dev libopencv-dev libceres-dev
  libcli11-dev nlohmann-json3-dev libyaml-cpp-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  # Photographs for the simulator's natural textures (scikit-image's public-domain / CC0 sample
  # images; `rsslam simulate` falls back to procedural textures without them).
  python3-skimage
  # rsslam view: three.js, built into the report page; the report's browser tests run Chromium.
  libjs-three chromium
  # Scale-out (docs/scale-out.md): the launchers' tests run GNU parallel and a one-node Slurm
  # (scripts/slurm-local.sh: slurmctld + slurmd on localhost, munge for their authentication).
  parallel slurm-wlm munge
)
# Extra packages for the sanitizer and fuzzing builds (scripts/test.sh --sanitize / --fuzz).
if [[ "${RSSLAM_WITH_CLANG:-0}" == 1 ]]; then
  PACKAGES+=(clang libclang-rt-dev)
fi

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [[ ${#missing[@]} -eq 0 ]]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
SUDO=""
if [[ $(id -u) -ne 0 ]]; then
  if command -v sudo >/dev/null 2>&1; then SUDO=sudo; else
    echo "install-deps: need root to install: ${missing[*]}" >&2; exit 1
  fi
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
