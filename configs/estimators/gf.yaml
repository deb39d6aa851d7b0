# The gf estimator: orb plus good-feature matching under a budget and lazy stereo, our own
# implementation after Zhao & Vela's design (docs/estimators/orb.md). `orb` holds orb's
# parameters as gf runs them; the rest is gf's own.
id: gf
orb:
  tracking_prior: motion_model  # the published design: vision-only tracking from its own poses, fused with the IMU afterwards; imu predicts from the fusion filter (docs/estimators/orb.md)
  min_inliers: 12  # closed loop at 1.0 m/s: 12 of 12 episodes ok, against 10 of 12 with 20 (l1 lost at its dark wall); docs/estimators/orb.md
  keyframe_track_ratio: 0.5  # of at most the budget's 100 matches (orb_slam.cpp needKeyframe)
  disparity_sigma_px: 0.3  # the stereo residual as a disparity with its own sigma: closed loop, ADIS16448, 17 episodes without l1 at 0.5 m/s 0.143 m against 0.216; open loop 0.105 against 0.119 (constant 30 ms; docs/estimators/orb.md "Disparity")
  reloc_max_jump_m: 1.0  # right after a loss; then 0.5 m more per second lost (dead reckoning drifts; a far jump soon after a loss is a wrong place)
  reloc_jump_growth_mps: 0.5
  temporary_points: fallback  # the last frame's unmapped points only where the map cannot fill the budget: open loop 0.119 m against 0.167 with always (constant 30 ms latency), 0.142 against 0.174 measured; closed loop within the run-to-run spread (docs/estimators/orb.md)
  stereo:
    contrast_clip: 2.0  # CLAHE before detection: l1's dark wall gave 100-130 keypoints and 20-40 inliers, now 480-630 and 41-76 (docs/estimators/orb.md "The dark wall's contrast")
    fast_threshold: 8  # with the equalized contrast: 4 detected 3000 mostly noise corners at 11 ms CPU per frame, 8 costs 1 ms more than without equalization
good_features:
  budget: 100
  selection: stochastic_greedy
lazy_stereo: true
