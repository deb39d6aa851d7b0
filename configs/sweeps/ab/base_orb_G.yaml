name: orb_G
experiment: default
set: ["estimator=orb"]
axes:
  - key: imu
    values: [adis16448, mpu6000]
  - key: trajectory
    values: [s1, m1, l1]
