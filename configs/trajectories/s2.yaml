# Reference trajectory s2 (release name 'long'), spline length about 40 m.
# Waypoints: x m, y m, yaw deg, in the robot's start frame.
name: s2
description: long, about 40 m
start_pose_world: [9.0, -5.0, 180.0]   # x m, y m, yaw deg
waypoints:
  - [0, 0, 0]
  - [5, 0, 0]
  - [6.5, -1, -90]
  - [5, -7, -180]
  - [0, -8, -90]
  - [7, -9.5, -60]
  - [9, -13, -30]
  - [17, -13.5, -60]
