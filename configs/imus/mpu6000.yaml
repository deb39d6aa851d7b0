# InvenSense MPU6000, low-end: ten times the Kalibr estimates; bias terms 100x ADIS16448.
# Kalibr imu.yaml keys; continuous-time densities.
name: mpu6000
rostopic: /imu0
update_rate: 100.0                      # Hz
accelerometer_noise_density: 3.924e-2   # m/s^2/sqrt(Hz)
accelerometer_random_walk: 8.0e-3       # m/s^3/sqrt(Hz)
gyroscope_noise_density: 2.76e-3        # rad/s/sqrt(Hz)
gyroscope_random_walk: 3.0e-4           # rad/s^2/sqrt(Hz)
