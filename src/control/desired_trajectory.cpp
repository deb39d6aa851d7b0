#include "clbench/control/desired_trajectory.hpp"

#include "clbench/config/config.hpp"
#include "clbench/control/near_identity.hpp"
#include "clbench/core/error.hpp"

namespace clb::control {
namespace fs = std::filesystem;

Pose2 startPoseWorld(const TrajectorySpec& spec) {
  return Pose2{spec.start_pose_world.x(), spec.start_pose_world.y(),
               wrapAngle(degToRad(spec.start_pose_world.z()))};
}

std::vector<Waypoint> worldWaypoints(const TrajectorySpec& spec) {
  const Pose2 T_w_s = startPoseWorld(spec);
  std::vector<Waypoint> out;
  out.reserve(spec.waypoints.size());
  for (const Vec3& w : spec.waypoints) {
    // keep the heading unwrapped: only its direction enters the spline
    out.push_back({T_w_s.transform(Vec2(w.x(), w.y())), T_w_s.theta + degToRad(w.z())});
  }
  return out;
}

DesiredTrajectory makeDesiredTrajectory(const TrajectorySpec& spec, double speed,
                                        const ControllerParams& params, TimeNs t0_ns) {
  HermitePath path(worldWaypoints(spec), params.path.samples_per_metre);
  ReferenceTrajectory reference =
      generateReference(path, speed, startPoseWorld(spec), params.reference, t0_ns);
  return DesiredTrajectory{std::move(path), speed, std::move(reference)};
}

TopViewPlot topView(const DesiredTrajectory& desired, std::string title) {
  PlotSeries waypoints{
      .label = "waypoints", .rgb = {200, 30, 30}, .style = PlotSeries::Style::kMarkers};
  for (const Waypoint& w : desired.path.waypoints()) {
    waypoints.points.push_back(w.p);
    waypoints.headings.push_back(w.yaw);
  }
  PlotSeries spline{.label = "spline",
                    .points = desired.path.sample(0.05),
                    .rgb = {120, 120, 120},
                    .thickness_px = 4};
  PlotSeries reference{.label = "reference", .rgb = {20, 90, 220}, .thickness_px = 2};
  for (const ReferenceState& s : desired.reference.samples()) {
    reference.points.emplace_back(s.T_w_b.x, s.T_w_b.y);
  }
  return TopViewPlot{.title = std::move(title), .series = {spline, reference, waypoints}};
}

namespace {
template <class T>
T loadNamed(const std::string& name_or_path, const std::string& kind_dir,
            const fs::path& config_root) {
  const fs::path root = config_root.empty() ? config::defaultConfigRoot() : config_root;
  const fs::path file = config::resolveConfigFile(name_or_path, kind_dir, root, fs::current_path());
  T params;
  config::loadFile(file, params, {.config_root = root, .overrides = {}});
  return params;
}
}  // namespace

TrajectorySpec loadTrajectorySpec(const std::string& name_or_path, const fs::path& config_root) {
  return loadNamed<TrajectorySpec>(name_or_path, "trajectories", config_root);
}

ControllerParams loadControllerParams(const std::string& name_or_path,
                                      const fs::path& config_root) {
  return loadNamed<ControllerParams>(name_or_path, "controllers", config_root);
}

}  // namespace clb::control
