name: orb_G
experiment: default
set: ["estimator=orb", "estimator.min_inliers=12", "estimator.keyframe_track_ratio=0.5", "estimator.disparity_sigma_px=0.3", "estimator.temporary_points=fallback", "estimator.stereo.contrast_clip=2.0", "estimator.stereo.fast_threshold=8"]
axes:
  - key: imu
    values: [adis16448, mpu6000]
  - key: trajectory
    values: [s1, m1, l1]
