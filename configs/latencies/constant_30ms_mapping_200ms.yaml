# A constant 30 ms per frame of tracking, and 200 ms of local mapping and loop closing per
# keyframe on the mapping resource of the designs that hand it one (orb, gf: DESIGN.md, "Two
# resources where the design has two threads"); for the others it is constant_30ms.
model: constant
constant_ms: 30
mapping_ms: 200
frame_policy: latest
