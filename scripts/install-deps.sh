#!/usr/bin/env bash
# Installs the Debian 12 packages clbench needs. This is the one list of them.
# Idempotent; silent and quick when everything is present; runs `apt-get update`
# only when a package is missing. Needs root (or sudo) only when it has to install.
#   scripts/install-deps.sh           the build, test and run dependencies
#   scripts/install-deps.sh --slurm   those plus Slurm and munge (scripts/slurm-local.sh)
set -euo pipefail

PACKAGES=(
  build-essential cmake pkg-config git
  libeigen3-dev
  libopencv-dev
  libembree-dev
  libode-dev
  libceres-dev libsuitesparse-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  clang-format-14
  libyaml-cpp-dev
  libcli11-dev
  libsqlite3-dev
  libtinyobjloader-dev
  libstb-dev zlib1g-dev
  nlohmann-json3-dev
)
# a one-node Slurm cluster for the `slurm` test (scripts/slurm-local.sh)
SLURM_PACKAGES=(slurmctld slurmd slurm-client munge)

case "${1:-}" in
  "") ;;
  --slurm) PACKAGES+=("${SLURM_PACKAGES[@]}") ;;
  *) echo "usage: scripts/install-deps.sh [--slurm]" >&2; exit 2 ;;
esac

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
[ ${#missing[@]} -eq 0 ] && exit 0

echo "install-deps: installing ${missing[*]}" >&2
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "install-deps: need root or sudo to install ${missing[*]}" >&2; exit 1; }
  SUDO=sudo
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
