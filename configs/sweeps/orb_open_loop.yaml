# Our `orb` design in open loop (the controller is fed the truth): the six trajectories
# at 1.0 m/s with the ADIS16448 and measured latency, the accuracy and latency targets of
# its issue. Six tasks.
name: orb_open_loop
experiment: default
set:
  - latency=measured
  - estimator=orb
  - mode=open
  - speed=1.0
  - imu=adis16448
axes:
  - key: trajectory
    values: [s1, s2, m1, m2, l1, l2]
