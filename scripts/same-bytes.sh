#!/usr/bin/env bash
# Do two clbench builds give the same bytes on the shipped experiments? For a change that
# must not alter behaviour (a refactor, a deleted option that was off).
#
#   scripts/same-bytes.sh BEFORE_CLBENCH AFTER_CLBENCH [WORK_DIR]
#
# Runs, with each binary: every shipped estimator on the default experiment (s1 at 1 m/s,
# modelled latency constant_30ms) closed and open loop; the latency study experiment (one
# seed); and every estimator that needs no ground truth on the real EuRoC head
# (../shared/data/euroc-v1_01-head, when present). Then compares every file of each pair of
# run directories byte for byte, except summary.json (compared without `timing` and
# `version`, which record the machine's wall time and the build) and config.yaml (whose
# differences are listed as a note: a deleted or renamed option changes the resolved
# config, not what the run does). Prints one line
# per run and exits 1 when any differs. JOBS (default 2) runs at a time. QUICK=1 drives
# the default-experiment runs along a 4 m straight line after a 2 s start instead of s1
# (a few seconds per run instead of a minute), for a first look.
set -euo pipefail
[ $# -ge 2 ] || { sed -n '2,14p' "$0"; exit 2; }
before=$(realpath "$1"); after=$(realpath "$2")
work=${3:-$(mktemp -d /tmp/clbench-same-bytes.XXXXXX)}
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
euroc="$here/../shared/data/euroc-v1_01-head"
jobs=${JOBS:-2}
mkdir -p "$work"

short=""
[ "${QUICK:-0}" = 1 ] && short="--set estimator.start_duration_s=2 --set trajectory.waypoints=[[0,0,0],[4,0,0]]"
runs=()  # "name|args"
for id in synthetic truth delayed_truth msckf sliding_window orb gf direct; do
  for mode in closed open; do
    runs+=("default_${id}_${mode}|run default --set estimator=$id --set mode=$mode --set latency=constant_30ms $short")
  done
done
runs+=("latency_study|run latency_study --set study.seeds=1 $short")
if [ -d "$euroc" ]; then
  for id in msckf sliding_window orb gf direct; do
    runs+=("euroc_${id}|dataset run $euroc --estimator $id --latency constant_30ms")
  done
fi

run_one() {  # which binary, name, args
  local side=$1 name=$2 args=$3 bin
  bin=$([ "$side" = before ] && echo "$before" || echo "$after")
  # shellcheck disable=SC2086
  "$bin" --log-level error $args --out "$work/$side/$name" > "$work/$side.$name.log" 2>&1 ||
    echo "exit $?" >> "$work/$side.$name.log"
}

mkdir -p "$work/before" "$work/after"
for side in before after; do
  for r in "${runs[@]}"; do
    while [ "$(jobs -rp | wc -l)" -ge "$jobs" ]; do sleep 0.2; done
    run_one "$side" "${r%%|*}" "${r#*|}" &
  done
done
wait

python3 - "$work" "${runs[@]}" <<'PY'
import json, os, sys, filecmp
work, runs = sys.argv[1], [r.split('|')[0] for r in sys.argv[2:]]
bad = 0
notes = []
def strip(p):
    s = json.load(open(p))
    def drop(x):
        if isinstance(x, dict):
            for k in ('timing', 'version'): x.pop(k, None)
            for v in x.values(): drop(v)
    drop(s)
    return s
for name in runs:
    a, b = os.path.join(work, 'before', name), os.path.join(work, 'after', name)
    problems = []
    for side, d in (('before', a), ('after', b)):
        if not os.path.isdir(d):
            problems.append(side + ' wrote no run directory: ' + open(os.path.join(work, side + '.' + name + '.log')).read().strip()[-300:])
    if not problems:
        files = sorted({os.path.relpath(os.path.join(r, f), a) for r, _, fs in os.walk(a) for f in fs} |
                       {os.path.relpath(os.path.join(r, f), b) for r, _, fs in os.walk(b) for f in fs})
        for f in files:
            fa, fb = os.path.join(a, f), os.path.join(b, f)
            if not (os.path.exists(fa) and os.path.exists(fb)):
                problems.append(f + ' only ' + ('before' if os.path.exists(fa) else 'after'))
            elif os.path.basename(f) == 'summary.json':
                if strip(fa) != strip(fb): problems.append(f + ' differs')
            elif os.path.basename(f) == 'config.yaml':
                la, lb = open(fa).read().splitlines(), open(fb).read().splitlines()
                if la != lb:
                    gone = [x for x in la if x not in lb]
                    new = [y for y in lb if y not in la]
                    notes.append(f'{name}/{f}: {len(gone)} lines only before, {len(new)} only after')
            elif not filecmp.cmp(fa, fb, shallow=False):
                problems.append(f + ' differs')
    bad += bool(problems)
    print(('DIFF ' if problems else 'same ') + name + ('' if not problems else ': ' + '; '.join(problems)))
for n in notes: print('note ' + n)
print(f'{len(runs) - bad} of {len(runs)} runs give the same bytes (work folder {work})')
sys.exit(1 if bad else 0)
PY
