#include "clbench/sim/experiment.hpp"

#include <algorithm>

namespace clb::sim {
namespace fs = std::filesystem;

void Experiment::visit(config::Visitor& v) {
  v.field("name", name, {.doc = "experiment label"});
  v.field("seed", seed, {.doc = "master seed of every random stream"});
  v.choice("mode", mode, {{"closed", LoopMode::kClosed}, {"open", LoopMode::kOpen}},
           {.doc = "closed: controller fed the estimate; open: fed the truth"});
  v.field("speed", speed, {.unit = "m/s", .doc = "desired speed", .rule = config::inRange(0.05, 5.0)});
  v.part("robot", robot, "robots", {.doc = "robot body, drive and sensor mounts"});
  v.part("imu", imu, "imus", {.doc = "IMU noise model (Kalibr keys)"});
  v.part("trajectory", trajectory, "trajectories", {.doc = "desired path"});
  v.part("controller", controller, "controllers", {.doc = "reference generator and tracking law"});
  v.part("world", world, "worlds", {.doc = "walls, floor, props, lighting (or an OBJ mesh)"});
  v.part("camera", camera, "cameras", {.doc = "stereo camera: intrinsics, rig, rate, clip, noise"});
  v.part("estimator", estimator, "estimators", {.doc = "the estimator under test and its parameters"});
  v.part("latency", latency, "latencies", {.doc = "latency model of the visual path and frame policy"});
  v.field("failure", failure, {.doc = "when an episode counts as failed"});
  v.field("scoring", scoring, {.doc = "alignment and segments of the estimation error"});
  v.field("study", study, {.doc = "optional: repeat over latency delays and seeds"});
}

void FailureParams::visit(config::Visitor& v) {
  v.field("track_loss_threshold", track_loss_threshold, {.doc = "lost at or above this track-loss ratio", .rule = config::inRange(0.0, 1.0)});
  v.field("max_tracking_rmse_m", max_tracking_rmse_m, {.unit = "m", .doc = "navigation failure above this tracking RMSE", .rule = config::positive()});
  v.field("max_estimate_error_m", max_estimate_error_m, {.unit = "m", .doc = "diverged beyond this estimate error", .rule = config::positive()});
  v.field("world_radius_m", world_radius_m, {.unit = "m", .doc = "left the world beyond this distance from the origin", .rule = config::positive()});
}

void ScoringParams::visit(config::Visitor& v) {
  v.field("alignment", alignment, {.doc = "alignment of the estimate before its aligned error",
                                   .rule = config::oneOf({"none", "se3", "posyaw", "sim3"})});
  v.field("segments_m", segments_m, {.unit = "m", .doc = "segment lengths of the relative error", .rule = config::positive()});
}

void StudyParams::visit(config::Visitor& v) {
  v.field("delays_ms", delays_ms, {.unit = "ms", .doc = "constant latencies to run; empty: a single episode", .rule = config::atLeast(0)});
  v.field("seeds", seeds, {.doc = "repeats per delay (seeds seed, seed+1, ...)", .rule = config::inRange(1, 100)});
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

void checkConfigFile(const fs::path& file, const std::string& kind_dir, const fs::path& config_root) {
  const std::string kind = kind_dir.empty() ? fs::absolute(file).parent_path().filename().string() : kind_dir;
  const auto kinds = configKinds();
  if (std::find(kinds.begin(), kinds.end(), kind) == kinds.end()) {
    std::string known;
    for (const auto& k : kinds) known += (known.empty() ? "" : ", ") + k;
    throw ConfigError(file.string(), 0, "",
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
