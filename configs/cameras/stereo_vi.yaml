# The reference stereo camera (VI-sensor-like), Kalibr camchain keys where they exist.
name: stereo_vi
width: 752                   # px
height: 480                  # px
intrinsics: [360.0653, 360.0653, 376.0, 240.0]   # fu, fv, pu, pv (px)
distortion_model: radtan
distortion_coeffs: [0.0, 0.0, 0.0, 0.0]          # k1, k2, p1, p2
baseline: 0.11               # m
rate_hz: 30.0                # Hz
clip_near: 0.05              # m
clip_far: 50.0               # m
noise_sigma: 0.02            # fraction of full scale
