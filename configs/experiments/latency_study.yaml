# The latency claim: delayed ground truth (Perfect_N) released after 0, 30, 60 and
# 100 ms on s1 at 1.0 m/s with the low-end MPU6000, 3 seeds each, with the fusion
# filter's delay compensation on and off. `clbench run latency_study --out DIR`
# prints both tables.
name: latency_study
seed: 1
mode: closed
speed: 1.0
robot: turtlebot2
imu: mpu6000
trajectory: s1
controller: near_identity
world: office
camera: stereo_vi
estimator: delayed_truth
latency: constant_0ms        # replaced by each delay of the study
study:
  delays_ms: [0, 30, 60, 100]
  seeds: 3
  compare_without_compensation: true
