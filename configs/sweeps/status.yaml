# The status sweep: the figures of docs/results.md (written by `clbench report
# docs/results/status.db --format page`). The five designs and the three baselines in
# closed loop on s1, m1 and l1 at 1.0 m/s with the ADIS16448, one seed, and the modelled
# latency constant_30ms of the default experiment: every task is deterministic (the same
# bytes for the same binary on any machine), so the sweep may run on a busy machine.
# Measured-latency figures are the paper study's (paper_closed_loop.yaml,
# paper_open_loop.yaml on idle cores; issue 32), not this page's.
# 24 tasks, one core each (`--jobs 1`). Open loop is left out: it would about double the
# cost (the five designs' episodes are 95 % of it); open-loop figures come with the paper
# study too. Cost: in the header of docs/results.md (measured when it ran).
name: status
experiment: default          # 1.0 m/s, ADIS16448, constant_30ms, closed loop, seed 1
axes:
  - key: trajectory
    values: [s1, m1, l1]
  - key: estimator
    values: [truth, delayed_truth, synthetic, msckf, sliding_window, direct, orb, gf]
