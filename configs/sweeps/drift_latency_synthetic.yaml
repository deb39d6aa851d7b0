# Drift x latency, the surface (issue 32; the paper's Fig. 1 measured): the synthetic
# estimator (the true pose with a set drift and noise, through the latency model and the
# fusion filter; no images are rendered) over drift_percent 0.25, 0.5, 1, 2 and 4 % of the
# distance travelled x heading drift (yaw_drift_deg_per_m) 0, 0.1 (its default) and
# 0.4 deg/m x a constant modelled latency of 0, 17, 33, 50, 67 and 100 ms per frame (the
# latest-frame policy, as drift_latency_designs.yaml), closed loop at 1.0 m/s on s1, both
# IMUs, 5 repeats (the drift's direction and the noise are seeded).
# 2 IMUs x 5 drifts x 3 heading drifts x 6 latencies x 5 repeats = 900 tasks.
# Only s1: one `clbench run` of the synthetic estimator took 0.8 s of wall time on s1, 1.4 s
# on m1 and 2.1 s on l1, so s1 and m1 would be 1800 tasks and about three times the cost,
# l1 too about six times; drift is per distance, so the surface's question is answered on one path,
# and its latency axis (how the fusion filter bridges the delay) is the IMU's, so both stay.
# `clbench sweep report DIR --plots P` draws one heat map per IMU and heading drift.
# Cost: 18.7 h of simulated time in 463 s with --jobs 1 (a timed run at a load average of
# 1.0-1.7 on 2 cores: 0.51 s per task); `clbench sweep estimate drift_latency_synthetic
# --from docs/results/drift_latency_synthetic.db` gives 0.13 h.
name: drift_latency_synthetic
experiment: default
set:
  - estimator=synthetic
  - latency.model=constant
  - latency.frame_policy=latest
  - speed=1.0
  - trajectory=s1
axes:
  - key: imu
    values: [adis16448, mpu6000]
  - key: estimator.yaw_drift_deg_per_m
    values: [0, 0.1, 0.4]
  - key: estimator.drift_percent
    values: [0.25, 0.5, 1, 2, 4]
  - key: latency.constant_ms
    values: [0, 17, 33, 50, 67, 100]
repeats: 5
