# The sliding_window estimator: our implementation of the VINS-Mono / VINS-Fusion design
# (tightly coupled stereo-inertial sliding-window optimization); docs/estimators/sliding_window.md.
id: sliding_window
start_motion: auto            # the estimator's choice: static
init_duration_s: 1.0        # s of the static start averaged (gravity, gyro bias)
max_speed_mps: 5.0          # m/s, a faster optimized state counts as diverged
window:
  window_size: 10           # keyframes besides the newest frame
  max_iterations: 6         # Ceres iterations per frame
  linear_solver: dense_schur
  pixel_sigma_px: 1.0          # px
  huber_sigmas: 1.5
  min_parallax_px: 10.0     # px, keyframe criterion
  min_tracked: 30
  max_keyframe_interval_s: 1.0
  min_depth_m: 0.2
  max_depth_m: 60.0
  outlier_px: 4.0
  bias_repropagate_ba: 0.05 # m/s^2
  bias_repropagate_bg: 0.005  # rad/s
  initial_sigma_p: 0.001    # m
  initial_sigma_q: 0.001    # rad
  initial_sigma_v: 0.001    # m/s
  initial_sigma_ba: 0.05    # m/s^2
  initial_sigma_bg: 0.0005  # rad/s
klt:
  max_features: 150
  min_eigenvalue: 1.0e-4    # the corner floor the measured results used
