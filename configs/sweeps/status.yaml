# The status sweep: the figures of docs/results.md (written by `clbench report
# docs/results/status.db --format page`). The five designs and the three baselines in
# closed loop on s1, m1 and l1 at 1.0 m/s with the ADIS16448, one seed, and the modelled
# latency constant_30ms of the default experiment: every task is deterministic (the same
# bytes for the same binary on any machine), so the sweep may run on a busy machine.
# Measured-latency figures are the paper study's (paper_closed_loop.yaml,
# paper_open_loop.yaml on idle cores; issue 32), not this page's.
# 24 tasks, one core (`--jobs 1`). The open-loop half (the five designs on the same
# trajectories) is left out: it doubles the cost, and on the shared machine the designs'
# episodes ran at about half a core. The measured cost is in the header of docs/results.md.
name: status
experiment: default          # 1.0 m/s, ADIS16448, constant_30ms, closed loop, seed 1
axes:
  - key: trajectory
    values: [s1, m1, l1]
  - key: estimator
    values: [truth, delayed_truth, synthetic, msckf, sliding_window, direct, orb, gf]
