# Drift x latency, the designs (issue 32): each of the five VI-SLAM designs at a constant
# modelled latency of 0, 17, 33, 50, 67 and 100 ms per frame (`latency.constant_ms`; the
# latest-frame policy drops the frames that arrive while the estimator is busy, so above
# 33 ms, the camera period, frames are dropped), closed loop at 1.0 m/s on s1, m1 and l1,
# both IMUs, one repeat (seed 1), as the issue asks: five would cost five times the ~9 h
# below. One repeat shows a trend only coarsely: a spot check of direct on s1 (the 12 tasks
# of both IMUs) gave tracking RMSE 0.09-0.23 m (ADIS16448) and 0.04-0.13 m (MPU6000) with
# no monotone order over the six latencies.
# 2 IMUs x 3 trajectories x 5 designs x 6 latencies = 180 tasks. `clbench sweep report DIR
# --plots P` draws tracking RMSE against latency per design, one plot per IMU.
# Cost: about 7.4 h of simulated time; 8.9 h on one core by `clbench sweep estimate
# drift_latency_designs --from docs/results/status.db` (wall time per simulated second of
# each design in the status sweep, an earlier code version, at a load average of 3.5-4 on 2
# cores): sliding_window 3.1 h, msckf, gf and orb 1.7-1.8 h each, direct 0.6 h. The spot
# check's direct tasks took 12.7-15.2 s each on s1 (75 s simulated) at a load average of
# about 1 with `--task-index`: about half the status sweep's rate.
name: drift_latency_designs
experiment: default
set:
  - latency.model=constant
  - latency.frame_policy=latest
  - speed=1.0
axes:
  - key: imu
    values: [adis16448, mpu6000]
  - key: trajectory
    values: [s1, m1, l1]
  - key: estimator
    values: [direct, msckf, gf, orb, sliding_window]
  - key: latency.constant_ms
    values: [0, 17, 33, 50, 67, 100]
