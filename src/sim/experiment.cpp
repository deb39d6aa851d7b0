#include "clbench/sim/experiment.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "clbench/control/desired_trajectory.hpp"
#include "clbench/estimation/estimator.hpp"

namespace clb::sim {
namespace fs = std::filesystem;

namespace {
/// Upper bound of `failure.world_radius_m`: far beyond any world, and small enough that
/// positions keep millimetre precision in the physics and the ray caster.
constexpr double kMaxWorldRadius_m = 10000.0;
/// Upper bound of `failure.max_dead_reckon_s`: a day, far beyond any episode (and far
/// within the range of integer nanoseconds).
constexpr double kMaxDeadReckon_s = 86400.0;

/// The trajectory part and the rule its path needs: no two consecutive waypoints at one
/// position (the spline through them is undefined). Checked when the part loads, so
/// `config check` of a trajectory file finds it too.
struct CheckedTrajectory {
  control::TrajectorySpec& spec;
  void visit(config::Visitor& v) {
    spec.visit(v);
    if (v.mode() != config::VisitMode::kLoad) return;
    // in the start frame, where the rows are given; 1 um is far above the rounding of
    // placing them in a world of at most kMaxWorldRadius_m, so the path's own test
    // (HermitePath: 1e-9 m apart) cannot fail after this one passed
    const std::vector<Vec3>& w = spec.waypoints;
    for (std::size_t i = 1; i < w.size(); ++i) {
      if (!(std::hypot(w[i].x() - w[i - 1].x(), w[i].y() - w[i - 1].y()) >= 1e-6)) {
        v.require(false, "waypoints",
                  "rows " + std::to_string(i - 1) + " and " + std::to_string(i) +
                      " are at the same position; consecutive waypoints must be at least 1e-6 m "
                      "apart in x, y");
      }
    }
  }
};

std::string metres(double x) {
  std::ostringstream os;
  os << x;
  return os.str();
}
}  // namespace

void Experiment::visit(config::Visitor& v) {
  v.field("name", name, {.doc = "experiment label"});
  v.field("seed", seed, {.doc = "master seed of every random stream"});
  v.choice("mode", mode, {{"closed", LoopMode::kClosed}, {"open", LoopMode::kOpen}},
           {.doc = "closed: controller fed the estimate; open: fed the truth"});
  v.choice("on_loss", on_loss,
           {{"dead_reckon", LossPolicy::kDeadReckon}, {"stop", LossPolicy::kStop}},
           {.doc = "closed loop while the estimator is not tracking: dead_reckon steers on its "
                   "propagated estimate (up to failure.max_dead_reckon_s); stop stops the robot"});
  v.field("speed", speed,
          {.unit = "m/s", .doc = "desired speed", .rule = config::inRange(0.05, 5.0)});
  v.part("robot", robot, "robots", {.doc = "robot body, drive and sensor mounts"});
  v.part("imu", imu, "imus", {.doc = "IMU noise model (Kalibr keys)"});
  CheckedTrajectory checked_trajectory{trajectory};
  v.part("trajectory", checked_trajectory, "trajectories", {.doc = "desired path"});
  v.part("controller", controller, "controllers", {.doc = "reference generator and tracking law"});
  v.part("world", world, "worlds", {.doc = "walls, floor, props, lighting (or an OBJ mesh)"});
  v.part("camera", camera, "cameras", {.doc = "stereo camera: intrinsics, rig, rate, clip, noise"});
  v.part("estimator", estimator, "estimators",
         {.doc = "the estimator under test and its parameters"});
  v.part("latency", latency, "latencies",
         {.doc = "latency model of the visual path and frame policy"});
  v.field("failure", failure, {.doc = "when an episode counts as failed"});
  v.field("scoring", scoring, {.doc = "alignment and segments of the estimation error"});
  v.field("study", study, {.doc = "optional: repeat over latency delays and seeds"});
  if (v.mode() != config::VisitMode::kLoad) return;
  // a per-design latency profile becomes the chosen design's figures
  if (!latency.designs.empty() && !latency.resolveDesign(estimator.id)) {
    std::string ids;
    for (const DesignLatency& d : latency.designs) ids += (ids.empty() ? "" : ", ") + d.estimator;
    v.require(false, "latency.designs",
              "has no entry for estimator '" + estimator.id + "' (entries: " + ids + ")");
  }
  // one stereo rig: the robot's right camera mount and the camera's (renderer, estimators)
  if (robot.stereo_baseline != camera.baseline) {
    v.require(false, "camera.baseline",
              "is " + metres(camera.baseline) + " m but robot.stereo_baseline is " +
                  metres(robot.stereo_baseline) + " m; the two must be equal");
  }
  // the robot starts in the world and its path stays there: the start pose and every
  // waypoint, placed in the world by the start pose, within failure.world_radius_m
  const double start_r =
      std::hypot(trajectory.start_pose_world.x(), trajectory.start_pose_world.y());
  if (!(start_r <= failure.world_radius_m)) {
    v.require(false, "trajectory.start_pose_world",
              "lies " + metres(start_r) +
                  " m from the world origin, beyond failure.world_radius_m = " +
                  metres(failure.world_radius_m) + " m");
  }
  const std::vector<control::Waypoint> w = control::worldWaypoints(trajectory);
  for (std::size_t i = 0; i < w.size(); ++i) {
    const double r = std::hypot(w[i].p.x(), w[i].p.y());  // no overflow for huge rows
    if (!(r <= failure.world_radius_m)) {
      v.require(false, "trajectory.waypoints",
                "row " + std::to_string(i) + " lies at (" + metres(w[i].p.x()) + ", " +
                    metres(w[i].p.y()) + ") m in the world, " + metres(r) +
                    " m from the origin, beyond failure.world_radius_m = " +
                    metres(failure.world_radius_m) + " m");
    }
  }
}

void FailureParams::visit(config::Visitor& v) {
  v.field("track_loss_threshold", track_loss_threshold,
          {.doc = "lost at or above this track-loss ratio", .rule = config::inRange(0.0, 1.0)});
  v.field("max_tracking_rmse_m", max_tracking_rmse_m,
          {.unit = "m",
           .doc = "navigation failure above this tracking RMSE",
           .rule = config::positive()});
  v.field("max_estimate_error_m", max_estimate_error_m,
          {.unit = "m", .doc = "diverged beyond this estimate error", .rule = config::positive()});
  config::Rule radius = config::positive();
  radius.max = kMaxWorldRadius_m;
  v.field(
      "world_radius_m", world_radius_m,
      {.unit = "m",
       .doc =
           "left the world beyond this distance from the origin; every waypoint must lie within it",
       .rule = radius});
  config::Rule dead_reckon = config::positive();
  dead_reckon.max = kMaxDeadReckon_s;
  v.field("max_dead_reckon_s", max_dead_reckon_s,
          {.unit = "s",
           .doc = "on_loss dead_reckon: a longer loss ends the episode as a navigation failure",
           .rule = dead_reckon});
  v.field("goal_radius_m", goal_radius_m,
          {.unit = "m",
           .doc = "a robot ending farther from the desired path's end is flagged "
                  "(goal.reached false; not a failure)",
           .rule = config::positive()});
}

void ScoringParams::visit(config::Visitor& v) {
  v.field("alignment", alignment,
          {.doc = "alignment of the estimate before its aligned error",
           .rule = config::oneOf({"none", "se3", "posyaw", "sim3"})});
  v.field(
      "segments_m", segments_m,
      {.unit = "m", .doc = "segment lengths of the relative error", .rule = config::positive()});
}

void StudyParams::visit(config::Visitor& v) {
  v.field("delays_ms", delays_ms,
          {.unit = "ms",
           .doc = "constant latencies to run; empty: a single episode",
           .rule = config::inRange(0, 1e6)});
  v.field("seeds", seeds,
          {.doc = "repeats per delay (seeds seed, seed+1, ...)", .rule = config::inRange(1, 100)});
  v.field("compare_without_compensation", compare_without_compensation,
          {.doc = "also run each delay with the fusion filter's delay compensation off"});
}

Experiment loadExperiment(const std::string& source, const std::vector<std::string>& overrides,
                          const fs::path& config_root) {
  const fs::path root = config_root.empty() ? config::defaultConfigRoot() : config_root;
  const fs::path file = config::resolveConfigFile(source, "experiments", root, fs::current_path());
  Experiment e;
  config::loadFile(file, e, {.config_root = root, .overrides = overrides});
  return e;
}

std::vector<std::string> configKinds() {
  Experiment e;
  std::vector<std::string> kinds = config::partKinds(config::rootOf(e));
  kinds.insert(kinds.begin(), "experiments");
  return kinds;
}

void checkConfigFile(const fs::path& file, const std::string& kind_dir,
                     const fs::path& config_root) {
  const std::string kind =
      kind_dir.empty() ? fs::absolute(file).parent_path().filename().string() : kind_dir;
  const auto kinds = configKinds();
  if (std::find(kinds.begin(), kinds.end(), kind) == kinds.end()) {
    std::string known;
    for (const auto& k : kinds) known += (known.empty() ? "" : ", ") + k;
    throw ConfigError(
        file.string(), 0, "",
        "cannot tell the config kind from folder '" + kind + "'; pass --kind, one of: " + known);
  }
  const config::LoadOptions options{.config_root = config_root, .overrides = {}};
  Experiment e;
  if (kind == "experiments") {
    config::loadFile(file, e, options);
  } else {
    config::loadPartFile(file, kind, config::rootOf(e), options);
  }
}

}  // namespace clb::sim
