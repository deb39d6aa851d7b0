# Reference trajectory l1 (release name 'two_circle'), spline length about 190 m.
# Waypoints: x m, y m, yaw deg, in the robot's start frame.
name: l1
description: two_circle, about 190 m
start_pose_world: [9.0, -5.0, 180.0]   # x m, y m, yaw deg
waypoints:
  - [0, 0, 0]
  - [13.5, 0, 45]
  - [13.5, 2, 135]
  - [0, 2, -135]
  - [0, 0, -45]
  - [13.5, 0, 45]
  - [13.5, 2, 135]
  - [0, 2, -135]
  - [0, 0, -45]
  - [0, -5, 0]
  - [13.5, -5, -45]
  - [13.5, -12, -135]
  - [1, -12, 135]
  - [1, -5, 45]
  - [13.5, -5, -45]
  - [13.5, -12, -135]
  - [1, -12, 135]
  - [1, -5, 45]
  - [13.5, 0, 45]
  - [13.5, 2, 135]
  - [0, 2, -135]
  - [0, 0, -90]
