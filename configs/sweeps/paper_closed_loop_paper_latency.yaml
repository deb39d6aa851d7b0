# The paper's closed-loop matrix in the paper's latency regime: the designs as clbench
# implements them (their drift), each with its original program's published latency
# (configs/latencies/paper.yaml: a seeded log-normal per design). 2 IMUs x 6 trajectories
# x 3 speeds x the five designs x 3 repeats = 540 tasks, about 27 h of simulated time
# (`clbench sweep estimate` gives the wall time from a results database). Every task is
# deterministic, so the sweep may run on a busy machine, in parts (it resumes).
name: paper_closed_loop_paper_latency
experiment: default
set:
  - on_loss=dead_reckon  # as MSF did: the controller steers on the IMU-propagated estimate while lost
axes:
  - key: latency  # an axis, not a `set`: the profile resolves by each task's estimator
    values: [paper]
  - key: imu
    values: [adis16448, mpu6000]
  - key: trajectory
    values: [s1, s2, m1, m2, l1, l2]
  - key: speed
    values: [0.5, 1.0, 1.5]
  - key: estimator
    values: [msckf, sliding_window, direct, gf, orb]
repeats: 3
