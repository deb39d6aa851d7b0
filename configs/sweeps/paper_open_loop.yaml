# The paper's open-loop study (Table "open-loop ... simulation"): the medium motion
# profile (1.0 m/s), 6 trajectories x estimators x 5 repeats, controller fed the truth,
# scored by the aligned estimation error. 6 x 3 x 5 = 90 tasks.
name: paper_open_loop
experiment: default
set:
  - mode=open
  - speed=1.0
axes:
  - key: trajectory
    values: [s1, s2, m1, m2, l1, l2]
  - key: estimator
    values: [truth, delayed_truth, synthetic]
repeats: 5
