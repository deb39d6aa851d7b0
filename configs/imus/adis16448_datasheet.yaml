# Analog Devices ADIS16448 with the datasheet's gyro density (the release simulates 4e-4,
# see adis16448.yaml). Kalibr imu.yaml keys; continuous-time densities.
name: adis16448_datasheet
rostopic: /imu0
update_rate: 200.0                      # Hz
accelerometer_noise_density: 2.2563e-3  # m/s^2/sqrt(Hz)
accelerometer_random_walk: 8.0e-5       # m/s^3/sqrt(Hz)
gyroscope_noise_density: 2.356e-4       # rad/s/sqrt(Hz)
gyroscope_random_walk: 3.0e-6           # rad/s^2/sqrt(Hz)
