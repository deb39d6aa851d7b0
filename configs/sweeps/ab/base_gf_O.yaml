name: gf_O
experiment: default
set: ["estimator=gf", "estimator.orb.min_inliers=20", "estimator.orb.keyframe_track_ratio=0.7", "estimator.orb.disparity_sigma_px=0", "estimator.orb.temporary_points=always", "estimator.orb.stereo.contrast_clip=0", "estimator.orb.stereo.fast_threshold=4"]
axes:
  - key: imu
    values: [adis16448, mpu6000]
  - key: trajectory
    values: [s1, m1, l1]
