# The status sweep: the figures of docs/results.md (written by `clbench report
# docs/results/status.db --format page`). Closed loop: the five designs and the three
# baselines; open loop: the five designs. s1, m1 and l1 at 1.0 m/s with the ADIS16448, one
# seed, and the modelled latency constant_30ms of the default experiment: every task is
# deterministic (the same bytes for the same binary on any machine), so the sweep may run
# on a busy machine. Measured-latency figures are the paper study's (paper_closed_loop.yaml,
# paper_open_loop.yaml on idle cores; issue 32), not this page's.
# 39 tasks, one core (`--jobs 1`); the designs' episodes are nearly all of the cost, which
# the header of docs/results.md gives as measured when it ran.
name: status
experiment: default          # 1.0 m/s, ADIS16448, constant_30ms, closed loop, seed 1
axes:
  - key: mode
    values: [closed, open]
  - key: trajectory
    values: [s1, m1, l1]
  - key: estimator
    values: [truth, delayed_truth, synthetic, msckf, sliding_window, direct, orb, gf]
exclude:                     # the baselines give nothing to score in open loop
  - match: [mode=open, estimator=truth]
  - match: [mode=open, estimator=delayed_truth]
  - match: [mode=open, estimator=synthetic]
