# The smoke sweep: 2 trajectories x 2 estimators, short episodes (2 s start phase), one
# repeat; run by the test suite (tests/sweep/sweep_integration_test.cpp).
name: smoke
experiment: default          # configs/experiments/default.yaml: 1 m/s, ADIS16448, 30 ms latency
set:
  - estimator.start_duration_s=2
axes:
  - key: trajectory
    values: [s1, s2]
  - key: estimator
    values: [delayed_truth, synthetic]
