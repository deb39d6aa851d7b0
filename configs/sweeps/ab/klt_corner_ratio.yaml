# A/B of the KLT front end's corner-ratio test (klt.min_corner_ratio; docs/estimators/klt.md)
# on both designs that share the front end: 0 (no test, the tracker before it) against
# 0.3 (the default). Closed loop, constant 30 ms (deterministic), ADIS16448, s1/m1/l1 at
# 1.0 and 1.5 m/s (s1 at 1.5 is msckf's drift at standstill, docs/estimators/msckf.md).
# 24 tasks, about 1.8 h of simulated time; about 20 min with --jobs 2.
name: klt_corner_ratio
experiment: default
axes:
  - key: estimator
    values: [msckf, sliding_window]
  - key: estimator.klt.min_corner_ratio
    values: [0, 0.3]
  - key: trajectory
    values: [s1, m1, l1]
  - key: speed
    values: [1.0, 1.5]
