# The 1.0 m/s part of gf_closed_loop.yaml (12 of its 36 tasks): both IMUs x six
# trajectories, measured latency. What docs/results.md reports for `gf` in closed loop.
name: gf_closed_loop_1mps
experiment: default
set:
  - latency=measured
  - estimator=gf
  - speed=1.0
axes:
  - key: imu
    values: [adis16448, mpu6000]
  - key: trajectory
    values: [s1, s2, m1, m2, l1, l2]
