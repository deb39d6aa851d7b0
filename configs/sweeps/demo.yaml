# The README's main job (scripts/demo.sh): a slice of the paper's closed-loop study, gf and
# orb on s1 at 1.0 m/s with the ADIS16448, under this computer's measured latency and under
# the paper's latency profile (configs/latencies/paper.yaml). 4 tasks, about 5 simulated
# minutes: a few minutes of wall time at `--jobs 1` (measured latency: one task per free
# core). `clbench sweep report DIR --compare paper --rows-run-only` prints the paper's
# cells beside clbench's.
name: demo
experiment: default
set:
  - imu=adis16448
  - trajectory=s1
  - speed=1.0
axes:
  - key: estimator
    values: [gf, orb]
  - key: latency
    values: [measured, paper]
