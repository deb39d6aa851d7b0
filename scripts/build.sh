#!/usr/bin/env bash
# Installs missing dependencies, then configures and builds clbench (Release) in build/.
# Environment: BUILD_DIR (default build), JOBS (default: number of cores),
# CLBENCH_WARNINGS_AS_ERRORS (default ON under CI, else OFF).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$here/scripts/install-deps.sh"
build_dir=${BUILD_DIR:-$here/build}
jobs=${JOBS:-$(nproc)}
werror=${CLBENCH_WARNINGS_AS_ERRORS:-$([ -n "${CI:-}" ] && echo ON || echo OFF)}
cmake -S "$here" -B "$build_dir" -DCMAKE_BUILD_TYPE=Release \
      -DCLBENCH_WARNINGS_AS_ERRORS="$werror" >/dev/null
cmake --build "$build_dir" -j "$jobs" "$@"
