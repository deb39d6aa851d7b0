// The sliding-window optimizer on synthetic data: a known motion, ideal IMU readings and
// stereo observations of random landmarks with pixel noise.
#include <gtest/gtest.h>

#include <string>

#include "clbench/core/random.hpp"
#include "clbench/estimation/sliding_window/window.hpp"
#include "clbench/sensors/imu.hpp"
#include "common/nav_state.hpp"

namespace clb::estimation::sliding_window {
namespace {

constexpr double kGravity = 9.81;
constexpr double kFocal = 360.0;
constexpr TimeNs kImuStep = 5'000'000;      // 200 Hz
constexpr TimeNs kFrameStep = 100'000'000;  // 10 Hz

/// A ground robot's motion: forward at ~0.6 m/s with a weave, the IMU at 0.3 m height.
dynamics::FrameState motion(TimeNs t_ns) {
  const double t = toSeconds(t_ns);
  dynamics::FrameState s;
  s.t_ns = t_ns;
  const double yaw = 0.4 * std::sin(0.8 * t);
  s.T_w_f = makeSE3(rotationFromYaw(yaw), Vec3(0.6 * t, 0.5 * std::sin(0.5 * t), 0.3));
  s.v_w = Vec3(0.6, 0.25 * std::cos(0.5 * t), 0.0);
  return s;
}

SE3 leftMount() {
  Mat3 R;  // optical z along the IMU's x, optical x to its -y, optical y to its -z
  R << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  return makeSE3(R, Vec3(0.1, 0.05, 0.2));
}
SE3 rightMount() { return leftMount() * makeSE3(Mat3::Identity(), Vec3(0.11, 0, 0)); }

struct Scene {
  std::vector<Vec3> landmarks;
  explicit Scene(Rng& rng) {
    for (int i = 0; i < 600; ++i) {
      landmarks.emplace_back(rng.uniform(-2.0, 20.0), rng.uniform(-8.0, 8.0),
                             rng.uniform(-1.0, 3.0));
    }
  }
  std::vector<WindowObservation> observe(const SE3& T_w_i, Rng& rng) const {
    std::vector<WindowObservation> out;
    const SE3 T_cl_w = (T_w_i * leftMount()).inverse();
    const SE3 T_cr_w = (T_w_i * rightMount()).inverse();
    const double sigma = 0.5 / kFocal;
    for (std::size_t i = 0; i < landmarks.size(); ++i) {
      const Vec3 pl = T_cl_w * landmarks[i], pr = T_cr_w * landmarks[i];
      if (pl.z() < 0.5 || pr.z() < 0.5) continue;
      const Vec2 l = pl.head<2>() / pl.z(), r = pr.head<2>() / pr.z();
      if (std::abs(l.x()) > 1.0 || std::abs(l.y()) > 0.65 || std::abs(r.x()) > 1.0) continue;
      WindowObservation o;
      o.id = i;
      o.left = l + sigma * Vec2(rng.gaussian(), rng.gaussian());
      o.right = r + sigma * Vec2(rng.gaussian(), rng.gaussian());
      o.right.y() = o.left.y();
      o.has_right = i % 3 != 0;  // some features are mono only
      out.push_back(o);
    }
    return out;
  }
};

NavState truthAt(TimeNs t) { return testing::navStateOf(motion(t)); }

struct Tracked {
  NavState est;
  int keyframes = 0, drops = 0;
};

/// `end_ns` of the synthetic motion through the window with `linear_solver`.
Tracked track(const Vec3& gyro_bias, const std::string& linear_solver, TimeNs end_ns) {
  Rng rng(3);
  const Scene scene(rng);
  WindowParams params;
  params.window_size = 6;
  params.initial_sigma_bg = 0.01;
  params.linear_solver = linear_solver;
  SlidingWindow window(params, ImuNoise{}, kGravity, kFocal, leftMount(), rightMount());
  window.start(truthAt(0));
  Tracked out;
  TimeNs t_imu = 0;
  for (TimeNs t = 0; t <= end_ns; t += kFrameStep) {
    for (; t_imu + kImuStep <= t; t_imu += kImuStep) {
      const auto m = sensors::idealImuSample(motion(t_imu), motion(t_imu + kImuStep), kGravity);
      window.addImu(m.t_ns, m.gyro + gyro_bias, m.accel);
    }
    window.beginFrame(t);
    out.est = window.optimize(scene.observe(makeSE3(truthAt(t).q_w_i, truthAt(t).p_w), rng));
    if (window.stats().frames == params.window_size + 1)
      (window.stats().keyframe ? out.keyframes : out.drops)++;
    window.slide();
    if (t > 0) {
      EXPECT_GT(window.stats().landmarks, 50) << "t " << toSeconds(t);
    }
  }
  return out;
}

TEST(SlidingWindowOptimizer, TracksASyntheticMotion) {
  const Vec3 gyro_bias(0.003, -0.002, 0.004);
  const Tracked r = track(gyro_bias, "dense_schur", 3'000'000'000);
  const NavState& est = r.est;
  const NavState truth = truthAt(3'000'000'000);
  EXPECT_LT((est.p_w - truth.p_w).norm(), 0.03);
  EXPECT_LT(radToDeg(angleBetween(est.q_w_i, truth.q_w_i)), 0.3);
  EXPECT_LT((est.v_w - truth.v_w).norm(), 0.03);
  EXPECT_LT((est.b_g - gyro_bias).norm(), 1e-3);
  EXPECT_GT(r.keyframes, 0);
  EXPECT_GT(r.drops, 0);
}

// linear_solver sparse_schur (Ceres' sparse Schur complement; shipped: dense_schur) solves
// the same problem: over 1 s, the same keyframe decisions and the same state to 0.1 mm
TEST(SlidingWindowOptimizer, TheSparseSchurSolverGivesTheDenseOnesEstimate) {
  const Vec3 gyro_bias(0.003, -0.002, 0.004);
  const Tracked dense = track(gyro_bias, "dense_schur", 1'000'000'000);
  const Tracked sparse = track(gyro_bias, "sparse_schur", 1'000'000'000);
  EXPECT_EQ(sparse.keyframes, dense.keyframes);
  EXPECT_EQ(sparse.drops, dense.drops);
  EXPECT_LT((sparse.est.p_w - dense.est.p_w).norm(), 1e-4);
  EXPECT_LT(angleBetween(sparse.est.q_w_i, dense.est.q_w_i), 1e-5);
  EXPECT_LT((sparse.est.v_w - dense.est.v_w).norm(), 1e-4);
}

}  // namespace
}  // namespace clb::estimation::sliding_window
