#!/usr/bin/env bash
# The main job: installs missing dependencies, builds (Release), then runs a closed-loop
# benchmark on the default experiment and prints its summary table. The run directory
# goes to runs/default (OUT to change). Extra arguments go to `clbench run`
# (e.g. --set estimator=synthetic --set speed=1.5).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$here/scripts/build.sh" --target clbench_cli
build_dir=${BUILD_DIR:-$here/build}
out=${OUT:-$here/runs/default}
echo "== clbench run default --out $out $* =="
"$build_dir/bin/clbench" run default --out "$out" "$@"
