#!/usr/bin/env bash
# The main job: installs missing dependencies, builds (Release), then runs a slice of the
# paper's closed-loop study (configs/sweeps/demo.yaml: gf and orb on s1 at 1.0 m/s, under
# this computer's measured latency and the paper's latency profile) and prints the paper's
# cells beside clbench's. The sweep goes to runs/demo (OUT to change): its run
# directories (trajectories, latency.csv, summary.json), results.sqlite and plots/. Run
# again, it resumes (finished tasks are kept). Extra arguments go to `clbench sweep run`.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$here/scripts/build.sh" --target clbench_cli
build_dir=${BUILD_DIR:-$here/build}
out=${OUT:-$here/runs/demo}
cli="$build_dir/bin/clbench"
echo "== clbench sweep run configs/sweeps/demo.yaml --out $out --jobs 1 $* =="
"$cli" sweep run "$here/configs/sweeps/demo.yaml" --out "$out" --jobs 1 "$@"
echo "== clbench sweep report $out --compare paper --rows-run-only --plots $out/plots =="
"$cli" sweep report "$out" --compare paper --rows-run-only --plots "$out/plots"
echo "run directories: $out/tasks; plots: $out/plots"
