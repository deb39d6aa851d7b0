# The reference setup's controller: near-identity reference generator (paper eqs. 1-4)
# following a carrot on the waypoint spline, and the tracking law of eq. 5.
name: near_identity
path:
  samples_per_metre: 100          # 1/m, arc-length table density
reference:
  c_p: 1.0                        # 1/s^2
  c_d: 5.0                        # 1/s
  c_lambda: 1.0                   # 1/s
  epsilon: 0.01                   # m
  lambda0: 0.1                    # m
  a_max: 0.55                     # m/s^2
  w_dot_max: 1.78                 # rad/s^2
  v_max: 1.5                      # m/s
  w_max: 0.5                      # rad/s
  carrot_acceleration: 0.0        # m/s^2; 0: the carrot starts and stops at full speed
  output_rate_hz: 100.0           # Hz
  substeps: 10                    # RK4 steps per output sample (1 ms)
  settle_position_tolerance: 0.005  # m
  settle_speed_tolerance: 0.01    # m/s, rad/s
  settle_time_limit: 60.0         # s after the carrot stops
tracking:
  k_x: 1.0                        # 1/s
  k_y: 1.0                        # rad/(s m)
  k_theta: 1.0                    # 1/s
  saturate: false
  v_max: 1.5                      # m/s, used when saturate
  w_max: 0.5                      # rad/s, used when saturate
  rate_hz: 100.0                  # Hz
