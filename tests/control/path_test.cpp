#include "clbench/control/path.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <string>

#include "clbench/control/desired_trajectory.hpp"
#include "clbench/core/error.hpp"

namespace clb::control {
namespace {

const std::filesystem::path kConfigs = std::filesystem::path(CLBENCH_SOURCE_DIR) / "configs";

TEST(HermitePath, StraightLineIsExactAndArcLengthParameterized) {
  const HermitePath path({{Vec2(0, 0), 0.0}, {Vec2(10, 0), 0.0}}, 10.0);
  EXPECT_NEAR(path.length(), 10.0, 1e-9);
  EXPECT_NEAR(path.polylineLength(), 10.0, 1e-12);
  for (double s : {0.0, 2.5, 7.3, 10.0}) {
    EXPECT_NEAR((path.point(s) - Vec2(s, 0)).norm(), 0.0, 1e-9) << s;
    EXPECT_NEAR((path.unitTangent(s) - Vec2(1, 0)).norm(), 0.0, 1e-9) << s;
  }
  // clamped outside [0, length]
  EXPECT_NEAR((path.point(-1.0) - Vec2(0, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((path.point(12.0) - Vec2(10, 0)).norm(), 0.0, 1e-12);
}

TEST(HermitePath, PassesThroughWaypointsWithTheirHeadingsAndTangentLength) {
  const std::vector<Waypoint> w{
      {Vec2(0, 0), 0.0}, {Vec2(4, 1), 1.2}, {Vec2(5, 5), kPi}, {Vec2(1, 6), -2.0}};
  const HermitePath path(w, 100.0);
  const double total = path.polylineLength();
  double chord = 0.0;
  for (std::size_t i = 0; i < w.size(); ++i) {
    if (i > 0) chord += (w[i].p - w[i - 1].p).norm();
    const double u = chord / total;
    EXPECT_NEAR((path.pointAtU(u) - w[i].p).norm(), 0.0, 1e-9) << i;
    // dP/du = L (cos yaw, sin yaw) on both sides of an interior knot
    const Vec2 expected = total * Vec2(std::cos(w[i].yaw), std::sin(w[i].yaw));
    EXPECT_NEAR((path.derivativeAtU(u) - expected).norm(), 0.0, 1e-6 * total) << i;
    if (i > 0 && i + 1 < w.size()) {
      EXPECT_NEAR((path.derivativeAtU(u - 1e-12) - expected).norm(), 0.0, 1e-3 * total) << i;
    }
  }
}

TEST(HermitePath, EqualArcLengthStepsGiveEqualDistances) {
  const HermitePath path({{Vec2(0, 0), 0.0}, {Vec2(3, 3), kPi / 2}, {Vec2(0, 6), kPi}}, 100.0);
  const double ds = 0.05;
  for (double s = 0.0; s + ds <= path.length(); s += 0.37) {
    EXPECT_NEAR((path.point(s + ds) - path.point(s)).norm(), ds, 1e-4) << s;
    // the unit tangent is the direction of motion
    const Vec2 forward = (path.point(s + 1e-4) - path.point(s)) / 1e-4;
    EXPECT_NEAR((forward - path.unitTangent(s)).norm(), 0.0, 1e-3) << s;
  }
  const std::vector<Vec2> samples = path.sample(0.1);
  EXPECT_NEAR((samples.front() - path.point(0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((samples.back() - path.point(path.length())).norm(), 0.0, 1e-12);
  EXPECT_EQ(samples.size(), static_cast<std::size_t>(std::ceil(path.length() / 0.1)) + 1);
}

TEST(HermitePath, RejectsBadInput) {
  EXPECT_THROW(HermitePath({{Vec2(0, 0), 0.0}}, 10.0), InvalidArgument);
  EXPECT_THROW(HermitePath({{Vec2(0, 0), 0.0}, {Vec2(0, 0), 1.0}}, 10.0), InvalidArgument);
  EXPECT_THROW(HermitePath({{Vec2(0, 0), 0.0}, {Vec2(1, 0), 0.0}}, 0.0), InvalidArgument);
  const HermitePath path({{Vec2(0, 0), 0.0}, {Vec2(1, 0), 0.0}}, 10.0);
  EXPECT_THROW(path.sample(0.0), InvalidArgument);
}

TEST(HermitePath, ShippedTrajectoriesHaveTheReferenceLengths) {
  // spline lengths of the reference release (benchmark-setup.md), to within 15 %
  const std::map<std::string, double> reference{{"s1", 37},  {"s2", 40},  {"m1", 103},
                                                {"m2", 115}, {"l1", 190}, {"l2", 229}};
  const ControllerParams defaults;
  for (const auto& [name, length] : reference) {
    const TrajectorySpec spec = loadTrajectorySpec(name, kConfigs);
    const HermitePath path(worldWaypoints(spec), defaults.path.samples_per_metre);
    EXPECT_NEAR(path.length(), length, 0.15 * length) << name;
    // the table at 10 samples per metre (the reference's) agrees with ours
    EXPECT_NEAR(HermitePath(worldWaypoints(spec), 10.0).length(), path.length(), 1e-3 * length)
        << name;
  }
}

TEST(DesiredTrajectory, WaypointsAreMappedFromTheStartFrameToTheWorld) {
  TrajectorySpec spec;
  spec.start_pose_world = Vec3(9.0, -5.0, 180.0);
  spec.waypoints = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 2, 90)};
  const std::vector<Waypoint> w = worldWaypoints(spec);
  ASSERT_EQ(w.size(), 3u);
  EXPECT_NEAR((w[0].p - Vec2(9, -5)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((w[1].p - Vec2(8, -5)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((w[2].p - Vec2(8, -7)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(wrapAngle(w[2].yaw - degToRad(270.0)), 0.0, 1e-12);
  const Pose2 start = startPoseWorld(spec);
  EXPECT_NEAR(std::abs(start.theta), kPi, 1e-12);
}

TEST(DesiredTrajectory, LoadsSpecsByNameOrPathAndReportsMissingOnes) {
  const TrajectorySpec by_name = loadTrajectorySpec("s1", kConfigs);
  const TrajectorySpec by_path =
      loadTrajectorySpec((kConfigs / "trajectories" / "s1.yaml").string());
  EXPECT_EQ(by_name.name, "s1");
  EXPECT_EQ(by_name.waypoints.size(), by_path.waypoints.size());
  EXPECT_THROW(loadTrajectorySpec("no_such_trajectory", kConfigs), ConfigError);
  EXPECT_THROW(loadTrajectorySpec("/no/such/file.yaml", kConfigs), ConfigError);
}

}  // namespace
}  // namespace clb::control
