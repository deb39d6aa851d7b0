# The reference office: 50 walls (boxes 0.15 m thick, 2.5 m tall, bottom 0.45 m above
# the floor, so the robot drives under interior walls), a tiled floor, props outside the
# outer walls and one sun. Wall centres, yaws, lengths and surfaces are those of the
# reference world (docs: /work/shared/reference/benchmark-setup.md). Textures are
# generated from each wall's name (see docs/modules/world.md).
name: office
description: reference office, 20.5 m x 20.25 m, 50 walls
wall_thickness: 0.15    # m
wall_height: 2.5        # m
wall_bottom: 0.45       # m above the floor
floor_size: 100.0       # m, square floor centred at the origin (Gazebo's ground plane)
floor_texture_size: 20.0  # m, the floor texture repeats with this period
wall_texels_per_m: 128.0
floor_texels_per_m: 64.0
floor_tile_size: 0.6    # m
texture_contrast: 0.32  # albedo contrast of the generated textures about each surface's mean
walls:
  - {name: Wall_11, center: [-9.153, 6.003], yaw_deg: 0, length: 2.215, surface: Bricks}
  - {name: Wall_12, center: [-8.103, 6.928], yaw_deg: 90, length: 2.000, surface: Pillar}
  - {name: Wall_16, center: [-5.428, 8.028], yaw_deg: -90, length: 4.250, surface: WallOne}
  - {name: Wall_17, center: [-6.103, 5.978], yaw_deg: 180, length: 1.500, surface: Hall}
  - {name: Wall_18, center: [-6.778, 6.903], yaw_deg: 90, length: 2.000, surface: Bricks}
  - {name: Wall_2, center: [-0.035, 10.106], yaw_deg: 0, length: 20.500, surface: LabWall}
  - {name: Wall_21, center: [8.803, 4.779], yaw_deg: 180, length: 2.750, surface: Office}
  - {name: Wall_22, center: [7.503, 6.204], yaw_deg: 90, length: 3.000, surface: Bricks}
  - {name: Wall_25, center: [4.142, 7.376], yaw_deg: 90, length: 5.500, surface: lab}
  - {name: Wall_27, center: [4.912, 4.701], yaw_deg: 0, length: 1.690, surface: Pillar}
  - {name: Wall_28, center: [5.661, 5.501], yaw_deg: 90, length: 1.750, surface: Bricks}
  - {name: Wall_32, center: [-6.544, 4.219], yaw_deg: 0, length: 7.500, surface: Table}
  - {name: Wall_33, center: [-2.869, 6.269], yaw_deg: 90, length: 4.250, surface: Lab2}
  - {name: Wall_34, center: [-2.569, 8.319], yaw_deg: 0, length: 0.750, surface: Door}
  - {name: Wall_36, center: [-0.288, 8.322], yaw_deg: 0, length: 0.750, surface: Door}
  - {name: Wall_37, center: [0.012, 5.522], yaw_deg: -90, length: 5.750, surface: Office}
  - {name: Wall_38, center: [4.062, 2.722], yaw_deg: 0, length: 8.250, surface: Hall}
  - {name: Wall_4, center: [-10.210, 0.056], yaw_deg: -90, length: 20.250, surface: Bricks}
  - {name: Wall_40, center: [-1.444, 4.219], yaw_deg: 0, length: 3.000, surface: Bricks}
  - {name: Wall_43, center: [-6.679, -7.842], yaw_deg: 90, length: 4.250, surface: Bricks}
  - {name: Wall_45, center: [-6.254, -5.792], yaw_deg: 0, length: 1.000, surface: Door}
  - {name: Wall_47, center: [-3.660, -5.789], yaw_deg: 0, length: 1.000, surface: Pillar}
  - {name: Wall_48, center: [-3.235, -7.839], yaw_deg: -90, length: 4.250, surface: Bricks}
  - {name: Wall_5, center: [-0.035, -9.994], yaw_deg: 0, length: 20.500, surface: Bricks}
  - {name: Wall_50, center: [0.320, -7.883], yaw_deg: 90, length: 4.250, surface: Bricks}
  - {name: Wall_51, center: [-0.230, -5.833], yaw_deg: 180, length: 1.250, surface: Pillar}
  - {name: Wall_53, center: [-2.935, -5.789], yaw_deg: 0, length: 0.750, surface: Door}
  - {name: Wall_55, center: [0.620, -5.833], yaw_deg: 0, length: 0.750, surface: Door}
  - {name: Wall_58, center: [3.087, -5.789], yaw_deg: 0, length: 1.000, surface: Pillar}
  - {name: Wall_59, center: [3.512, -7.839], yaw_deg: -90, length: 4.250, surface: Bricks}
  - {name: Wall_6, center: [10.140, 0.056], yaw_deg: 90, length: 20.250, surface: Bricks}
  - {name: Wall_61, center: [4.062, -5.789], yaw_deg: 0, length: 1.250, surface: Bricks}
  - {name: Wall_63, center: [6.478, -5.769], yaw_deg: 0, length: 1.000, surface: Bricks}
  - {name: Wall_64, center: [6.903, -7.819], yaw_deg: -90, length: 4.250, surface: Bricks}
  - {name: Wall_66, center: [9.539, -5.850], yaw_deg: 0, length: 1.250, surface: Bricks}
  - {name: Wall_68, center: [-9.734, -5.830], yaw_deg: 0, length: 1.000, surface: Door}
  - {name: Wall_70, center: [-7.084, -5.792], yaw_deg: 0, length: 1.000, surface: Pillar}
  - {name: Wall_72, center: [-5.169, -2.994], yaw_deg: 0, length: 10.250, surface: Elevator}
  - {name: Wall_73, center: [-0.119, -1.194], yaw_deg: 90, length: 3.750, surface: Table}
  - {name: Wall_75, center: [6.566, 1.291], yaw_deg: 180, length: 7.250, surface: Lab2}
  - {name: Wall_76, center: [3.016, 0.866], yaw_deg: -90, length: 1.000, surface: Door}
  - {name: Wall_78, center: [3.015, -2.374], yaw_deg: -90, length: 1.250, surface: Pillar}
  - {name: Wall_79, center: [6.596, -2.924], yaw_deg: 0, length: 7.270, surface: Lab2}
  - {name: Wall_81, center: [5.630, 8.780], yaw_deg: -90, length: 2.750, surface: Bricks}
  - {name: Wall_83, center: [7.501, 9.865], yaw_deg: -90, length: 0.500, surface: Bricks}
  - {name: Wall_85, center: [-3.602, -1.213], yaw_deg: -90, length: 3.750, surface: Bricks}
  - {name: Wall_87, center: [-2.802, 0.587], yaw_deg: 0, length: 1.750, surface: Bricks}
  - {name: Wall_89, center: [-7.142, -1.214], yaw_deg: 90, length: 3.750, surface: Bricks}
  - {name: Wall_90, center: [-6.592, 0.586], yaw_deg: 0, length: 1.250, surface: Bricks}
  - {name: Wall_92, center: [-9.649, 0.567], yaw_deg: 0, length: 1.250, surface: Bricks}
props:   # outside the outer walls, |x|, |y| about 13-16 m
  - {kind: stop_sign, position: [14.5, 3.0], yaw_deg: 180}
  - {kind: stop_sign, position: [-14.5, -4.0], yaw_deg: 0}
  - {kind: stop_sign, position: [2.0, 14.5], yaw_deg: -90}
  - {kind: stop_sign, position: [-3.0, -14.5], yaw_deg: 90}
  - {kind: cone, position: [13.5, -12]}
  - {kind: cone, position: [15, -7]}
  - {kind: cone, position: [14, -1]}
  - {kind: cone, position: [15.5, 6]}
  - {kind: cone, position: [13.2, 11]}
  - {kind: cone, position: [-13.5, 10]}
  - {kind: cone, position: [-15, 5]}
  - {kind: cone, position: [-14, -1.5]}
  - {kind: cone, position: [-15.5, -8]}
  - {kind: cone, position: [-13, -12.5]}
  - {kind: cone, position: [-11, 13.5]}
  - {kind: cone, position: [-6, 15.5]}
  - {kind: cone, position: [5, 14]}
  - {kind: cone, position: [9, 15]}
  - {kind: cone, position: [13, 14.5]}
  - {kind: cone, position: [-12, -14]}
  - {kind: cone, position: [-7, -15.5]}
  - {kind: cone, position: [1, -13.5]}
  - {kind: cone, position: [6, -15]}
  - {kind: cone, position: [12, -13.8]}
lighting:
  ambient: 0.4
  sun_direction: [-0.5, 0.1, -0.9]   # direction the light travels
  sun_intensity: 0.8
  background: 0.45                   # sky
