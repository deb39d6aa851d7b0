# The status sweep's five designs with the robot stopped while the estimator is lost
# (on_loss: stop, how clbench ran before issue 31) instead of steering on the dead-reckoned
# estimate (on_loss: dead_reckon, the paper's MSF and the default): s1, m1 and l1 at
# 1.0 m/s with the ADIS16448 and constant_30ms, one seed, so every task is deterministic.
# Compare its report with the status sweep's (docs/results.md).
name: stop_on_loss
experiment: default
set:
  - on_loss=stop
axes:
  - key: trajectory
    values: [s1, m1, l1]
  - key: estimator
    values: [msckf, sliding_window, direct, orb, gf]
