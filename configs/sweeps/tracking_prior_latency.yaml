# The latency experiment of issue 31 for orb and direct (gf: tracking_prior_latency_gf.yaml):
# closed loop at 1.0 m/s on s1 and m1, both IMUs, measured latency stretched by
# latency.cpu_scale 1, 2, 4 and 6, in both tracking forms (tracking_prior: motion_model,
# the published vision-only designs; imu, tracked from the fusion filter). Tracking RMSE
# against the mean latency and the dropped frames: how much IMU-aided tracking buys as
# latency grows. 64 tasks; measured latency, so run on idle cores (`--jobs` at most the
# free cores). Report: `clbench sweep report DIR` (tables by estimator and latency).
name: tracking_prior_latency
experiment: default
set:
  - latency=measured
  - speed=1.0
axes:
  - key: imu
    values: [adis16448, mpu6000]
  - key: trajectory
    values: [s1, m1]
  - key: estimator
    values: [orb, direct]
  - key: estimator.tracking_prior
    values: [motion_model, imu]
  - key: latency.cpu_scale
    values: [1, 2, 4, 6]
