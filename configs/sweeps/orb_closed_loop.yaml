# One repeat of the paper's closed-loop matrix for our `orb` design (the table its
# issue asks for): 2 IMUs x 6 trajectories x 3 speeds = 36 tasks, measured latency.
# The five-repeat study of all designs is paper_closed_loop.yaml.
name: orb_closed_loop
experiment: default
set:
  - latency=measured
  - estimator=orb
axes:
  - key: imu
    values: [adis16448, mpu6000]
  - key: trajectory
    values: [s1, s2, m1, m2, l1, l2]
  - key: speed
    values: [0.5, 1.0, 1.5]
