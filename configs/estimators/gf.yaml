# The gf estimator: orb plus good-feature matching under a budget and lazy stereo, our own
# implementation after Zhao & Vela's design (docs/estimators/orb.md).
id: gf
gf:
  min_inliers: 20
  keyframe_track_ratio: 0.5  # of at most the budget's 100 matches (orb_slam.cpp needKeyframe)
  reloc_max_jump_m: 50  # open loop: dead reckoning while lost runs far from the truth
  good_features:
    budget: 100
    selection: stochastic_greedy
  lazy_stereo: true
