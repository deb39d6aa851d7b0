#!/usr/bin/env bash
# The main job: installs missing dependencies, builds (Release), then runs the default
# experiment. Extra arguments go to `clbench config show` for now (e.g. --set speed=0.5).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$here/scripts/build.sh" --target clbench_cli
build_dir=${BUILD_DIR:-$here/build}
echo "== the default experiment, fully resolved (clbench config show default) =="
"$build_dir/bin/clbench" config show default "$@"
