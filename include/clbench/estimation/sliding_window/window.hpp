#pragma once
/// \file The optimization back end of the `sliding_window` estimator (our implementation
/// after the VINS-Mono / VINS-Fusion design of Qin et al., not those programs): a window
/// of keyframes plus the newest frame, each with the IMU state (pose, velocity, biases),
/// optimized with Ceres over stereo reprojection residuals of inverse-depth features
/// (anchored in their first observing frame), IMU preintegration residuals and a
/// marginalization prior; then either the oldest keyframe is marginalized (the
/// second-newest frame had enough parallax: it stays as a keyframe) or the second-newest
/// frame is dropped (its IMU preintegration merged into the newest's).
///
/// Frames: the state is of the IMU frame `i` in the world (z up, gravity (0, 0, -g));
/// observations are normalized coordinates (x/z, y/z) in the rectified left / right
/// optical frames, whose mounts on the IMU are T_i_cl and T_i_cr.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "clbench/config/visitor.hpp"
#include "clbench/core/geometry.hpp"
#include "clbench/core/time.hpp"
#include "clbench/estimation/sliding_window/preintegration.hpp"

namespace clb::estimation::sliding_window {

/// Parameters of the window optimizer.
struct WindowParams {
  int window_size = 10;
  int max_iterations = 6;
  std::string linear_solver = "dense_schur";
  double pixel_sigma_px = 1.0;
  double huber_sigmas = 1.5;
  double min_parallax_px = 10.0;
  int min_tracked = 30;
  double max_keyframe_interval_s = 1.0;
  double min_depth_m = 0.2;
  double max_depth_m = 60.0;
  double outlier_px = 4.0;
  double bias_repropagate_ba = 0.05;
  double bias_repropagate_bg = 0.005;
  double initial_sigma_p = 1e-3;
  double initial_sigma_q = 1e-3;
  double initial_sigma_v = 1e-3;
  double initial_sigma_ba = 0.05;
  double initial_sigma_bg = 5e-4;

  void visit(config::Visitor& v);
};

/// One feature seen in a frame (normalized coordinates of the rectified cameras).
struct WindowObservation {
  std::uint64_t id = 0;  ///< stable along a track
  Vec2 left = Vec2::Zero();
  Vec2 right = Vec2::Zero();  ///< valid when has_right
  bool has_right = false;
};

/// Counters of the last frame.
struct WindowStats {
  int frames = 0;         ///< frames in the window
  int landmarks = 0;      ///< tracks in the optimization
  int iterations = 0;     ///< Ceres iterations
  bool keyframe = false;  ///< the second-newest frame was kept (oldest marginalized)
  int outliers = 0;       ///< tracks dropped after the solve
};

class SlidingWindow {
 public:
  /// `gravity` m/s^2; `focal_px` the cameras' focal length (pixel noise to normalized
  /// coordinates); `T_i_cl`, `T_i_cr`: left / right optical frames in the IMU frame.
  SlidingWindow(const WindowParams& params, const ImuNoise& noise, double gravity, double focal_px,
                const SE3& T_i_cl, const SE3& T_i_cr);
  ~SlidingWindow();
  SlidingWindow(const SlidingWindow&) = delete;
  SlidingWindow& operator=(const SlidingWindow&) = delete;

  /// Starts the window: the first frame will be at `s.t_ns` with state `s` (the prior's
  /// mean). IMU readings stamped after s.t_ns are used from then on.
  void start(const NavState& s);
  bool started() const;

  /// One IMU reading covering (previous reading, m_t]; stamps must increase.
  void addImu(TimeNs t_ns, const Vec3& gyro, const Vec3& accel);

  /// First half of a frame at `t_ns` (> the last frame): preintegrates the IMU since the
  /// last frame (the last reading is held past the newest sample, if needed) and returns
  /// the predicted rotation R_iprev_icur of the IMU since the last frame.
  Mat3 beginFrame(TimeNs t_ns);
  /// Second half: adds the frame's observations, optimizes, returns the newest state.
  NavState optimize(const std::vector<WindowObservation>& observations);
  /// After optimize: marginalizes (oldest keyframe or the second-newest frame).
  void slide();

  const WindowStats& stats() const;
  /// The window's states, oldest first.
  std::vector<NavState> states() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace clb::estimation::sliding_window
