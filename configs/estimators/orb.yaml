# The orb estimator: our own implementation of the ORB-SLAM2 stereo design, loosely
# coupled with the IMU through the fusion filter (docs/estimators/orb.md).
id: orb
orb:
  stereo:
    features: 1000
    fast_threshold: 7     # the office's walls are low-contrast: a low threshold finds corners on them
    max_hamming: 80       # the pixel noise (sigma 5 grey levels) spreads descriptor distances
    uniqueness_ratio: 0.9
  min_inliers: 20
  reloc_max_jump_m: 50  # open loop: dead reckoning while lost runs far from the truth
