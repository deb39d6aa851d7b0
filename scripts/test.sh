#!/usr/bin/env bash
# Installs missing dependencies, builds (Release) and runs the default test suite:
# ctest labels `unit`, `integration` and `slurm` (a one-node Slurm cluster that the
# test installs and starts). Exits non-zero on any failure.
# Extra arguments go to ctest (e.g. scripts/test.sh -R config).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
start=$(date +%s)
"$here/scripts/build.sh"
build_dir=${BUILD_DIR:-$here/build}
cd "$build_dir"
ctest --output-on-failure -j "${JOBS:-$(nproc)}" -L 'unit|integration|slurm' "$@"
echo "scripts/test.sh: build and tests took $(( $(date +%s) - start )) s"
