# Reference trajectory m1 (release name 'square (two laps)'), spline length about 103 m.
# Waypoints: x m, y m, yaw deg, in the robot's start frame.
name: m1
description: square (two laps), about 103 m
start_pose_world: [9.0, -5.0, 180.0]   # x m, y m, yaw deg
waypoints:
  - [0, 0, 0]
  - [12, 0, -45]
  - [13.5, -1.5, -90]
  - [13.5, -11.5, -135]
  - [12, -13, 180]
  - [1.5, -13, 135]
  - [0, -11.5, 90]
  - [0, -1.5, 60]
  - [1.5, 0, 15]
  - [12, 0, -45]
  - [13.5, -1.5, -90]
  - [13.5, -11.5, -135]
  - [12, -13, 180]
  - [1.5, -13, 135]
  - [0, -11.5, 90]
  - [0, 0, 90]
