# The orb estimator: our own implementation of the ORB-SLAM2 stereo design, loosely
# coupled with the IMU through the fusion filter (docs/estimators/orb.md). The front end's
# defaults (blur 1 px, FAST threshold 4, row-search stereo with the depth-edge test) are
# set for the rendered office's low-contrast, noisy images; see the stereo tests.
id: orb
tracking_prior: motion_model  # the published design: vision-only tracking from its own poses, fused with the IMU afterwards; imu predicts from the fusion filter (docs/estimators/orb.md)
min_inliers: 20
reloc_max_jump_m: 1.0  # right after a loss; then 0.5 m more per second lost (dead reckoning drifts; a far jump soon after a loss is a wrong place)
reloc_jump_growth_mps: 0.5
