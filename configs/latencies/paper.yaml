# The published designs' latencies (the paper's regime): each design's compute time per
# frame drawn from a seeded log-normal whose mean is the paper's "Avg. Latency" for that
# design, averaged over its six closed-loop cells (tab:Nav_RMSE_High and tab:Nav_RMSE_Low,
# three speeds each; assets/paper/published_tables.yaml). The paper reports means only:
# the spread is this project's assumption, a standard deviation of a quarter of the mean
# for every design. The latest-frame policy drops the frames that arrive while a design is
# busy, as a real-time ROS node does. Resolved by the experiment's estimator when it loads
# (`latency=paper`); an estimator without an entry is an error. docs/user-guide.md,
# "Latency regimes".
model: distribution
frame_policy: latest
designs:
  - {estimator: direct, mean_ms: 9.47, stddev_ms: 2.37}           # SVO: 8.9-10.1 ms
  - {estimator: msckf, mean_ms: 17.02, stddev_ms: 4.25}           # MSC: 16.5-17.7 ms
  - {estimator: gf, mean_ms: 31.57, stddev_ms: 7.89}              # GF: 28.9-32.8 ms
  - {estimator: orb, mean_ms: 52.28, stddev_ms: 13.07}            # ORB: 50.6-53.2 ms
  - {estimator: sliding_window, mean_ms: 63.25, stddev_ms: 15.81}  # VINS: 55.0-73.9 ms
