# ADIS16448 as modelled by rotors_simulator: Gauss-Markov biases and turn-on biases.
# Kalibr imu.yaml keys plus the optional terms (rotors_simulator's names).
name: adis16448_rotors
rostopic: /imu0
update_rate: 200.0                          # Hz
accelerometer_noise_density: 4.0e-3         # m/s^2/sqrt(Hz)
accelerometer_random_walk: 6.0e-3           # m/s^3/sqrt(Hz)
gyroscope_noise_density: 3.394e-4           # rad/s/sqrt(Hz)
gyroscope_random_walk: 3.8785e-5            # rad/s^2/sqrt(Hz)
gyroscope_bias_correlation_time: 1000.0     # s
accelerometer_bias_correlation_time: 300.0  # s
gyroscope_turn_on_bias_sigma: 8.73e-3       # rad/s
accelerometer_turn_on_bias_sigma: 0.196     # m/s^2
