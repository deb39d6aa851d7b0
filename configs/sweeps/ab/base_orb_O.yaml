name: orb_O
experiment: default
set: ["estimator=orb", "estimator.min_inliers=20", "estimator.keyframe_track_ratio=0.7", "estimator.disparity_sigma_px=0", "estimator.temporary_points=always", "estimator.stereo.contrast_clip=0", "estimator.stereo.fast_threshold=4"]
axes:
  - key: imu
    values: [adis16448, mpu6000]
  - key: trajectory
    values: [s1, m1, l1]
