# Thread CPU time of each processFrame call on this machine, no transport delay.
model: measured
cpu_scale: 1.0
transport_ms: 0.0
frame_policy: latest
