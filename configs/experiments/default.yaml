# The default experiment: the short loop s1 at 1 m/s with the high-end IMU, closed loop.
name: default
seed: 1
mode: closed
on_loss: dead_reckon  # while the estimator is lost, steer on its IMU-propagated estimate (the paper's MSF)
speed: 1.0          # m/s
robot: turtlebot2   # configs/robots/turtlebot2.yaml
imu: adis16448      # configs/imus/adis16448.yaml
trajectory: s1      # configs/trajectories/s1.yaml
controller: near_identity  # configs/controllers/near_identity.yaml
world: office       # configs/worlds/office.yaml
camera: stereo_vi   # configs/cameras/stereo_vi.yaml
estimator: delayed_truth   # configs/estimators/delayed_truth.yaml (the Perfect_30 baseline)
latency: constant_30ms     # configs/latencies/constant_30ms.yaml
