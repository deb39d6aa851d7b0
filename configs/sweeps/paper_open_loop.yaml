# The paper's open-loop study (Table "open-loop ... simulation"): the medium motion
# profile (1.0 m/s), the controller fed the truth, scored by the aligned estimation
# error and the measured latency: 6 trajectories x the five VI-SLAM designs x 5 repeats
# = 150 tasks.
name: paper_open_loop
experiment: default
set:
  - mode=open
  - speed=1.0
  - latency=measured
axes:
  - key: trajectory
    values: [s1, s2, m1, m2, l1, l2]
  - key: estimator
    values: [msckf, sliding_window, direct, gf, orb]
repeats: 5
