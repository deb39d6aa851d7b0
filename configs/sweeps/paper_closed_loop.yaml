# The paper's closed-loop study (Tables "Closed-loop Outcomes", high- and low-end IMU):
# 2 IMUs x 6 trajectories x 3 speeds x estimators x 5 repeats. Only the estimators that
# exist now are listed (the paper's VI-SLAM columns are missing: see docs/modules/sweep.md).
# 2 x 6 x 3 x 3 x 5 = 540 tasks.
name: paper_closed_loop
experiment: default
axes:
  - key: imu
    values: [adis16448, mpu6000]
  - key: trajectory
    values: [s1, s2, m1, m2, l1, l2]
  - key: speed
    values: [0.5, 1.0, 1.5]
  - key: estimator
    values: [truth, delayed_truth, synthetic]
repeats: 5
