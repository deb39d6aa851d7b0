# A constant 0 ms per frame (the reference's Perfect_0 baseline uses it).
model: constant
constant_ms: 0
frame_policy: latest
