# A constant 30 ms per frame (the reference's Perfect_30 baseline uses it).
model: constant
constant_ms: 30
frame_policy: latest
