# The baselines over the paper's closed-loop matrix: 2 IMUs x 6 trajectories x 3 speeds x
# truth / delayed_truth (Perfect_30, constant 30 ms from the default experiment) /
# synthetic x 5 repeats = 540 tasks; they do not render, so the whole sweep is fast.
name: baselines_closed_loop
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
