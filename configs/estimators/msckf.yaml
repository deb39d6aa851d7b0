# The msckf estimator: our implementation of the MSCKF design (Mourikis & Roumeliotis 2007;
# stereo after Sun et al. 2018), see docs/estimators/msckf.md.
id: msckf
max_clones: 12             # sliding window (camera clones)
min_track_length: 3        # clones a track needs to be used
max_tracks_per_update: 40  # longest tracks used per frame
pixel_sigma_px: 1.0           # px
chi2_gating: true          # 95 % test of each feature's projected residual
triangulation_iterations: 10
min_depth_m: 0.2             # m
max_depth_m: 40.0            # m
max_reprojection_px: 4.0   # px, RMS of a triangulated track
lost_after_s: 1.0          # s without an accepted update: status lost (the controller stops)
initial_sigma_p: 1.0e-3    # m
initial_sigma_v: 1.0e-2    # m/s
initial_sigma_tilt: 1.0e-3 # rad
initial_sigma_yaw: 1.0e-3  # rad
initial_sigma_bg: 1.0e-3   # rad/s
initial_sigma_ba: 2.0e-2   # m/s^2
klt:                       # the shared stereo KLT front end (docs/estimators/klt.md)
  max_features: 150        # the feature budget
  window_px: 15            # px, Lucas-Kanade window (the tracker's default 21 costs ~3 ms more)
  pyramid_levels: 2
  epsilon_px: 0.03            # px, Lucas-Kanade convergence step (0.01 costs ~10 % more CPU for no accuracy gain here)
  max_iterations: 15
