# Reference trajectory s1 (release name 'loop'), spline length about 37 m.
# Waypoints: x m, y m, yaw deg, in the robot's start frame.
name: s1
description: loop, about 37 m
start_pose_world: [9.0, -5.0, 180.0]   # x m, y m, yaw deg
waypoints:
  - [0, 0, 0]
  - [5, 0, 0]
  - [6.5, -1, -90]
  - [7.5, -5.5, 0]
  - [13.5, -6.5, -70]
  - [7.5, -6, 90]
  - [6.5, -1, 90]
  - [1, 0, 180]
