// The estimator part's start motion (`estimator.start_motion`): before the trajectory the
// robot stands still (static, every built-in estimator's own choice under auto) or drives
// the reference's VINS-style circle (v = w = pi/5). Closed loop with delayed_truth (no
// images), 2 s of start phase.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>

#include "clbench/sim/episode.hpp"

namespace clb::sim {
namespace {

const std::filesystem::path kConfigs = std::filesystem::path(CLBENCH_SOURCE_DIR) / "configs";

struct StartPhase {
  std::string motion;
  double moved_m = 0.0;     ///< distance driven from the start pose by the trajectory's start
  double turned_rad = 0.0;  ///< heading change by then
  std::string failure;
};

StartPhase startPhase(const std::string& start_motion) {
  const Experiment e =
      loadExperiment("default",
                     {"estimator=delayed_truth", "latency=constant_30ms", "mode=closed",
                      "estimator.start_duration_s=2", "estimator.start_motion=" + start_motion},
                     kConfigs);
  const EpisodeRecord r = runEpisode(e, {.progress = false, .stop_ns = fromSeconds(4.0)});
  StartPhase out{r.start_motion, 0.0, 0.0, r.failure};
  if (r.actual.empty()) return out;
  // the true pose at the first controller tick (the trajectory's start) against the start
  // pose the robot was placed at
  const Vec3& start = e.trajectory.start_pose_world;  // x, y, yaw_deg
  const SE3& first = r.actual.front().T_w_b;
  out.moved_m =
      std::hypot(first.translation().x() - start.x(), first.translation().y() - start.y());
  const double yaw = std::atan2(first.linear()(1, 0), first.linear()(0, 0));
  out.turned_rad = std::abs(std::remainder(yaw - degToRad(start.z()), 2.0 * kPi));
  return out;
}

TEST(StartMotion, TheCircleDrivesAndTheStaticStartStandsStill) {
  const StartPhase circle = startPhase("circle");
  const StartPhase still = startPhase("auto");
  EXPECT_EQ(circle.motion, "circle");
  EXPECT_EQ(still.motion, "static");
  EXPECT_TRUE(circle.failure.empty()) << circle.failure;
  EXPECT_TRUE(still.failure.empty()) << still.failure;
  // 2 s at v = w = pi/5: an arc of 1.26 m turning 72 deg, about 1.2 m from its start
  EXPECT_GT(circle.moved_m, 0.8);
  EXPECT_GT(circle.turned_rad, 0.8);
  EXPECT_LT(still.moved_m, 0.01);
  EXPECT_LT(still.turned_rad, 0.01);
}

}  // namespace
}  // namespace clb::sim
