# TurtleBot2 (Kobuki base), differential drive, as in the reference setup
# (../shared/reference/benchmark-setup.md). base_link: x forward, y left, z up, origin on
# the base axis, base_link_height above the floor.
name: turtlebot2
chassis_mass: 2.4                           # kg
chassis_inertia: [0.019995, 0.019995, 0.03675]  # kg m^2, about the CoM
chassis_com: [0.0, 0.0, 0.05949]            # m, in base_link (centre of the base cylinder)
chassis_radius: 0.178                       # m
chassis_height: 0.109                       # m
base_link_height: 0.0102                    # m above the floor (Kobuki base_footprint offset)
wheel_radius: 0.035                         # m (diameter 0.070)
wheel_separation: 0.230                     # m
wheel_width: 0.0206                         # m
wheel_mass: 0.05                            # kg each
wheel_max_torque: 1.0                       # N m, velocity servo torque limit
wheel_mu: 1.0                               # wheel-floor friction
command_timeout: 0.6                        # s without a command -> wheels stop
caster_radius: 0.017                        # m
front_caster_x: 0.115                       # m
back_caster_x: -0.135                       # m
caster_mu: 0.0                              # frictionless casters
contact_kp: 1.0e6                           # N/m
contact_kd: 100.0                           # N s/m
gravity: 9.8                                # m/s^2
physics_step_ns: 1000000                    # 1 kHz
imu_mount:                                  # Kobuki gyro_link, axes along base_link
  position: [0.056, 0.062, 0.0202]
  orientation_wxyz: [1.0, 0.0, 0.0, 0.0]
left_camera_mount:                          # optical frame: z forward, x right, y down
  position: [0.15, -0.0125, 0.30]
  orientation_wxyz: [0.5, -0.5, 0.5, -0.5]
stereo_baseline: 0.11                       # m, right camera at +0.11 along the camera x
