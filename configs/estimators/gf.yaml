# The gf estimator: orb plus good-feature matching under a budget and lazy stereo, our own
# implementation after Zhao & Vela's design (docs/estimators/orb.md).
id: gf
gf:
  min_inliers: 12  # closed loop at 1.0 m/s: 12 of 12 episodes ok, against 10 of 12 with 20 (l1 lost at its dark wall); docs/estimators/orb.md
  keyframe_track_ratio: 0.5  # of at most the budget's 100 matches (orb_slam.cpp needKeyframe)
  reloc_max_jump_m: 50  # open loop: dead reckoning while lost runs far from the truth
  good_features:
    budget: 100
    selection: stochastic_greedy
  lazy_stereo: true
