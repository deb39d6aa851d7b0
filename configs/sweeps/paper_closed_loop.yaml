# The paper's closed-loop study (Tables "Closed-loop Outcomes", high- and low-end IMU):
# 2 IMUs x 6 trajectories x 3 speeds x the five VI-SLAM designs x 5 repeats = 900 tasks,
# about 42 h of simulated time. Latency is measured (each processFrame's thread CPU time):
# run at most one task per free core (`--jobs`), or on a cluster (`clbench sweep slurm`).
# The baselines (truth, delayed_truth, synthetic) are in baselines_closed_loop.yaml.
name: paper_closed_loop
experiment: default
set:
  - latency=measured
  - on_loss=dead_reckon  # as MSF did: the controller steers on the IMU-propagated estimate while lost
axes:
  - key: imu
    values: [adis16448, mpu6000]
  - key: trajectory
    values: [s1, s2, m1, m2, l1, l2]
  - key: speed
    values: [0.5, 1.0, 1.5]
  - key: estimator
    values: [msckf, sliding_window, direct, gf, orb]
repeats: 5
