# A constant 60 ms per frame (the reference's Perfect_60 baseline uses it).
model: constant
constant_ms: 60
frame_policy: latest
