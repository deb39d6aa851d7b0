#!/usr/bin/env bash
# The `slurm` test: a real one-node Slurm cluster on this machine (scripts/slurm-local.sh)
# runs the smoke sweep as a job array written by `clbench sweep slurm`; the merged
# database must then hold every task as ok, run on this host. The daemons it started are
# stopped however it ends.
#   slurm_cluster_test.sh CLI SOURCE_DIR WORK_DIR
set -euo pipefail
cli=$1
source_dir=$2
work=$3
cluster="$work/cluster"

"$source_dir/scripts/slurm-local.sh" stop "$cluster"  # a cluster left by an interrupted run
rm -rf "$work"
mkdir -p "$work"
trap '"$source_dir/scripts/slurm-local.sh" stop "$cluster"' EXIT
"$source_dir/scripts/slurm-local.sh" start "$cluster"
export SLURM_CONF="$cluster/slurm.conf"

written=$("$cli" sweep slurm smoke --out "$work/sweep" --sbatch=--cpus-per-task=1)
printf '%s\n' "$written"
# sbatch --wait exits non-zero when any array element fails
timeout 600 sbatch --wait "$work/sweep/sweep.sbatch"

# the merge-and-report command that `sweep slurm` printed, as a user would paste it
afterwards=$(printf '%s\n' "$written" | sed -n 's/^afterwards: //p')
[ -n "$afterwards" ] || { echo "FAIL: sweep slurm printed no 'afterwards' command" >&2; exit 1; }
eval "$afterwards"

status=$("$cli" sweep status smoke --out "$work/sweep" --require-complete)
printf '%s\n' "$status"
tasks=$("$cli" sweep list smoke | grep -cE '^ *[0-9]+  [0-9a-f]{16}  ')
on_host=$(printf '%s\n' "$status" | grep -c " ok  *$(hostname) ")
if [ "$on_host" -ne "$tasks" ]; then
  echo "FAIL: $on_host of $tasks tasks are recorded as ok on $(hostname)" >&2
  exit 1
fi
logs=$(find "$work/sweep/slurm" -name '*.out' | wc -l)
if [ "$logs" -ne "$tasks" ]; then
  echo "FAIL: $logs array-element logs for $tasks tasks" >&2
  exit 1
fi
echo "slurm test: $tasks tasks ran as a job array on a one-node cluster"
