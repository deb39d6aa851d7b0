# Reference trajectory m2 (release name 'zigzag'), spline length about 115 m.
# Waypoints: x m, y m, yaw deg, in the robot's start frame.
name: m2
description: zigzag, about 115 m
start_pose_world: [9.0, -5.0, 180.0]   # x m, y m, yaw deg
waypoints:
  - [0, 0, 0]
  - [13.5, -2, -90]
  - [0, -4, -90]
  - [13.5, -6, -90]
  - [0, -8, -90]
  - [13.5, -10, -90]
  - [0, -12, -90]
  - [1.5, -13.5, 0]
  - [6.5, -13.5, 90]
  - [0, 0, 90]
