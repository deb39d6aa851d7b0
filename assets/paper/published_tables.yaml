# The published figures of the paper's simulation tables, transcribed once from its LaTeX
# source (the study this project regenerates; `clbench sweep report DIR --compare paper`
# prints them beside clbench's own). Loaded by clb::sweep::loadPaperTables
# (include/clbench/sweep/paper_tables.hpp).
#
# Every value is the text the paper prints, without its bold marks: a number, or "-" for
# the paper's dash (closed loop: a navigation failure, mean tracking RMSE over 10 m; open
# loop: a track loss). A cell's source is its table's LaTeX `label`, its row as printed
# (`row`) and its column as printed (the speed header and the design name of `columns`):
# cells are listed speed group by speed group, the designs in the printed order in each.
#
# designs: the paper's column names and the clbench estimator of each design.
designs:
  - {paper: SVO, estimator: direct}
  - {paper: MSC, estimator: msckf}
  - {paper: GF, estimator: gf}
  - {paper: ORB, estimator: orb}
  - {paper: VINS, estimator: sliding_window}

tables:
  - label: tab:Nav_RMSE_High
    caption: Closed-loop Outcomes with High-end IMU ADIS16448 (Tracking RMSE in m; Latency in ms)
    mode: closed
    imu: adis16448
    speed_headers: [0.5m/s, 1.0m/s, 1.5m/s]
    speeds_mps: [0.5, 1.0, 1.5]
    columns: [SVO, MSC, GF, ORB, VINS]
    rows:
      - row: s1
        cells: [0.23, 0.65, 0.11, 0.24, "-",
                0.56, 0.26, 0.12, 0.28, 1.36,
                0.49, 0.22, 0.14, 0.23, 0.37]
      - row: s2
        cells: [0.18, 0.46, 0.09, 0.43, "-",
                1.13, 0.38, 0.08, "-", "-",
                1.21, 0.33, 0.09, 3.26, "-"]
      - row: m1
        cells: [0.92, 1.54, 0.12, 0.31, "-",
                "-", 1.01, 0.10, 0.23, "-",
                1.26, 0.81, 0.11, 2.10, "-"]
      - row: m2
        cells: [0.36, 2.23, 0.14, "-", "-",
                0.86, 1.53, 0.12, "-", "-",
                1.87, 0.68, 0.14, "-", "-"]
      - row: l1
        cells: [2.12, 2.73, "-", "-", "-",
                1.79, 6.67, 0.15, "-", "-",
                1.22, 2.13, 0.22, "-", "-"]
      - row: l2
        cells: [0.87, 2.62, 0.36, 0.24, "-",
                1.27, 3.25, 0.35, 0.31, "-",
                2.78, 2.66, 0.35, 0.37, "-"]
    average:
      row: Avg. RMS
      cells: [0.78, 1.70, 0.16, 0.30, "-",
              1.12, 2.18, 0.15, 0.27, 1.36,
              1.47, 1.14, 0.18, 1.49, 0.37]
    latency_ms:
      row: Avg. Latency
      cells: [8.9, 17.7, 32.8, 52.4, 55.0,
              8.9, 16.9, 32.4, 51.7, 73.9,
              8.9, 16.7, 32.0, 50.6, 64.1]

  - label: tab:Nav_RMSE_Low
    caption: Closed-loop Outcomes with Low-end IMU MPU6000 (Tracking RMSE in m; Latency in ms)
    mode: closed
    imu: mpu6000
    speed_headers: [0.5m/s, 1.0m/s, 1.5m/s]
    speeds_mps: [0.5, 1.0, 1.5]
    columns: [SVO, MSC, GF, ORB, VINS]
    rows:
      - row: s1
        cells: [0.68, 0.29, 0.13, 0.05, 0.52,
                1.21, 0.35, 0.16, 0.25, 0.89,
                2.30, "-", 0.41, 0.46, "-"]
      - row: s2
        cells: [0.62, 0.40, 5.00, 0.96, "-",
                0.96, 0.35, 0.10, "-", "-",
                2.68, "-", 0.21, "-", "-"]
      - row: m1
        cells: [1.53, 0.68, 0.26, 0.19, 8.24,
                3.21, "-", 0.28, 1.21, "-",
                3.95, "-", 0.36, "-", "-"]
      - row: m2
        cells: [2.13, 1.60, 0.43, "-", "-",
                2.33, "-", 0.53, "-", "-",
                4.21, "-", 0.39, "-", "-"]
      - row: l1
        cells: [0.18, 4.60, 3.24, 1.62, "-",
                2.19, "-", 0.37, "-", "-",
                2.46, 1.87, 3.41, "-", "-"]
      - row: l2
        cells: [0.21, 3.74, 0.36, "-", "-",
                2.46, 5.67, 0.35, "-", "-",
                1.86, 1.92, 0.32, "-", "-"]
    average:
      row: Avg. RMS
      cells: [0.89, 1.88, 1.57, 0.71, 4.38,
              2.06, 2.12, 0.30, 0.73, 0.89,
              2.91, 1.90, 0.85, 0.46, "-"]
    latency_ms:
      row: Avg. Latency
      cells: [10.1, 17.4, 28.9, 53.2, 62.3,
              10.0, 16.9, 31.5, 53.0, 65.4,
              10.0, 16.5, 31.8, 52.8, 58.8]

  # The open-loop simulation runs the medium motion profile (1.0 m/s); the paper names no
  # speed header and no IMU for it, so it is compared with the open-loop results of any IMU.
  - label: tab:BMSim_OpenLoop
    caption: Open-loop Simulation Outcomes (ATE in m; Latency in ms)
    mode: open
    speed_headers: [""]
    speeds_mps: [1.0]
    columns: [SVO, MSC, GF, ORB, VINS]
    rows:
      - row: s1
        cells: [0.15, 0.21, 0.12, 0.14, 0.14]
      - row: s2
        cells: [0.12, 0.14, 0.11, 0.38, 0.13]
      - row: m1
        cells: [0.33, 0.32, 0.19, 0.16, "-"]
      - row: m2
        cells: [0.45, 0.29, 0.19, 0.20, 0.33]
      - row: l1
        cells: [0.42, 0.57, 0.25, 0.09, 0.57]
      - row: l2
        cells: ["-", 0.51, 0.29, 0.38, 0.47]
    average:
      row: Avg. ATE
      cells: [0.29, 0.34, 0.19, 0.23, 0.32]
    latency_ms:
      row: Avg. Latency
      cells: [9.3, 14.2, 26.2, 47.5, 62.0]
