# The latency claim as a sweep: delayed ground truth (Perfect_N) released after 0, 30,
# 60 and 100 ms on s1 at 1.0 m/s with the low-end MPU6000, 3 repeats each (the sweep
# form of configs/experiments/latency_study.yaml). `clbench sweep report DIR --plots P`
# draws tracking RMSE against latency. 4 x 3 = 12 tasks.
name: latency_study
experiment: default
set:
  - imu=mpu6000
axes:
  - key: latency
    values: [constant_0ms, constant_30ms, constant_60ms, constant_100ms]
repeats: 3
