# Drift x latency, the designs (issue 32): each of the five VI-SLAM designs at a constant
# modelled latency of 0, 17, 33, 50, 67 and 100 ms per frame (`latency.constant_ms`; the
# latest-frame policy drops the frames that arrive while the estimator is busy, so above
# 33 ms, the camera period, frames are dropped), closed loop at 1.0 m/s on s1, m1 and l1,
# both IMUs, one repeat (seed 1): a modelled latency makes every task deterministic, and
# the spread over repeats is drift_latency_synthetic.yaml's question, not this one's.
# 2 IMUs x 3 trajectories x 5 designs x 6 latencies = 180 tasks. `clbench sweep report DIR
# --plots P` draws tracking RMSE against latency per design, one plot per IMU.
# Cost: about 7.4 h of simulated time; 8.9 h on one core by `clbench sweep estimate
# drift_latency_designs --from docs/results/status.db` (wall time per simulated second of
# each design in the status sweep, an earlier code version, at a load average of 3.5-4 on 2
# cores): sliding_window 3.1 h, msckf, gf and orb 1.7-1.8 h each, direct 0.6 h.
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
