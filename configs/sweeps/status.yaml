# The status sweep: the figures of docs/results.md (written by `clbench report
# docs/results/status.db --format page`). The five designs and the three baselines in
# closed loop on s1, m1 and l1 at 1.0 m/s with the ADIS16448, one seed, and the modelled
# latency constant_30ms of the default experiment: every task is deterministic (the same
# bytes for the same binary on any machine), so the sweep may run on a busy machine.
# Measured-latency figures are the paper study's (paper_closed_loop.yaml,
# paper_open_loop.yaml on idle cores; issue 32), not this page's.
# Cost, measured on results-status-1 (2 shared cores, load average 3-4, `--jobs 1`): 24
# episodes, 0.99 h of simulated time, 1125 s of wall time (the five designs 99 % of it);
# the page's header gives the figures of the run it shows. The open-loop half (the five
# designs on the same trajectories) is left out: it would double that.
name: status
experiment: default          # 1.0 m/s, ADIS16448, constant_30ms, closed loop, seed 1
axes:
  - key: trajectory
    values: [s1, m1, l1]
  - key: estimator
    values: [truth, delayed_truth, synthetic, msckf, sliding_window, direct, orb, gf]
