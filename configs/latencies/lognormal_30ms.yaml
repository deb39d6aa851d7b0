# A seeded log-normal compute time: mean 30 ms, standard deviation 10 ms.
model: distribution
mean_ms: 30.0
stddev_ms: 10.0
frame_policy: latest
