# The semi-direct stereo odometry (our implementation after the SVO 2.0 design), loosely
# coupled with the fusion filter. See docs/estimators/direct.md.
id: direct
tracking_prior: motion_model  # the published design: vision-only tracking from its own poses, fused with the IMU afterwards; imu predicts from the fusion filter (docs/estimators/direct.md)
pyramid_levels: 4
align_max_level: 3
align_min_level: 1
align_iterations: 12
align_huber_k: 1.345
align_max_points: 150
max_features: 150
grid_cell_px: 24
feature_iterations: 12
feature_max_shift_px: 6.0
candidates_per_cell: 3
pose_iterations: 8
pose_outlier_px: 2.0
structure_points: 20
prior_sigma_p: 0.01
prior_sigma_q_deg: 0.2
min_tracked: 15
keyframe_min_tracked: 60
keyframe_distance_ratio: 0.12
keyframe_angle_deg: 12.0
max_keyframes: 10
min_corner_score: 1.0
stereo_min_zncc: 0.8
stereo_min_disparity_px: 1.0
stereo_max_disparity_px: 110.0
max_point_failures: 6
max_seeds: 80
seed_converged_ratio: 0.02
seed_max_outliers: 3
seed_min_zncc: 0.8
seed_updates_per_frame: 20
relocalize_frames: 15
