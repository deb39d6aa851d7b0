# A constant 100 ms per frame (the reference's Perfect_100 baseline uses it).
model: constant
constant_ms: 100
frame_policy: latest
