#include "clbench/control/reference.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

namespace clb::control {
namespace {

// three samples at 100 Hz crossing the +-pi heading seam
ReferenceTrajectory threeSamples(TimeNs t0) {
  return ReferenceTrajectory({{t0, Pose2{0, 0, kPi - 0.1}, 1.0, 0.2},
                              {t0 + 10 * kNsPerMs, Pose2{0.01, 0.02, -kPi + 0.1}, 2.0, 0.4},
                              {t0 + 20 * kNsPerMs, Pose2{0.03, 0.02, -kPi + 0.2}, 3.0, 0.0}},
                             100.0, {});
}

TEST(ReferenceTrajectory, InterpolatesBetweenSamples) {
  const ReferenceTrajectory ref = threeSamples(0);
  const ReferenceState mid = ref.desired(5 * kNsPerMs);
  EXPECT_EQ(mid.t_ns, 5 * kNsPerMs);
  EXPECT_NEAR(mid.T_w_b.x, 0.005, 1e-12);
  EXPECT_NEAR(mid.T_w_b.y, 0.01, 1e-12);
  EXPECT_NEAR(std::abs(mid.T_w_b.theta), kPi, 1e-12);  // the short way across the seam
  EXPECT_NEAR(mid.v, 1.5, 1e-12);
  EXPECT_NEAR(mid.w, 0.3, 1e-12);
  const ReferenceState on_sample = ref.desired(10 * kNsPerMs);
  EXPECT_EQ(on_sample.v, 2.0);
  EXPECT_NEAR(ref.pathLength(), std::hypot(0.01, 0.02) + 0.02, 1e-12);
}

TEST(ReferenceTrajectory, IsAtRestOutsideItsSpan) {
  const ReferenceTrajectory ref = threeSamples(kNsPerSecond);
  const ReferenceState before = ref.desired(0);
  EXPECT_EQ(before.T_w_b.x, 0.0);
  EXPECT_EQ(before.v, 0.0);
  EXPECT_EQ(before.w, 0.0);
  EXPECT_EQ(ref.desired(kNsPerSecond).v, 1.0);  // the first sample itself keeps its velocity
  const ReferenceState after = ref.desired(5 * kNsPerSecond);
  EXPECT_EQ(after.T_w_b.x, 0.03);
  EXPECT_EQ(after.v, 0.0);
  EXPECT_EQ(after.t_ns, 5 * kNsPerSecond);
}

TEST(ReferenceTrajectory, FormatsTum) {
  const std::string tum = formatTum(threeSamples(1'500'000'001));
  std::istringstream in(tum);
  std::string line;
  int lines = 0;
  std::getline(in, line);
  ++lines;
  EXPECT_EQ(
      line.rfind("1.500000001 0.000000000 0.000000000 0.000000000 0.000000000 0.000000000 ", 0), 0u)
      << line;
  std::istringstream fields(line);
  double t, x, y, z, qx, qy, qz, qw;
  ASSERT_TRUE(fields >> t >> x >> y >> z >> qx >> qy >> qz >> qw);
  EXPECT_NEAR(2.0 * std::atan2(qz, qw), kPi - 0.1, 1e-8);
  EXPECT_NEAR(qx * qx + qy * qy + qz * qz + qw * qw, 1.0, 1e-8);
  while (std::getline(in, line)) ++lines;
  EXPECT_EQ(lines, 3);
  EXPECT_EQ(formatTum(threeSamples(-250'000'000)).rfind("-0.250000000 ", 0), 0u);
}

}  // namespace
}  // namespace clb::control
