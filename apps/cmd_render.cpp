// clbench render: one stereo capture of a world at a robot pose.
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>

#include "clbench/core/files.hpp"
#include "clbench/render/image_io.hpp"
#include "clbench/render/renderer.hpp"
#include "clbench/sim/experiment.hpp"
#include "clbench/world/world.hpp"
#include "commands.hpp"

namespace clb::cli {
namespace fs = std::filesystem;

namespace {
/// "X,Y,YAW_DEG" -> (x m, y m, yaw deg).
Vec3 parsePose(const std::string& text) {
  std::stringstream ss(text);
  Vec3 p;
  char c1 = 0, c2 = 0;
  if (!(ss >> p.x() >> c1 >> p.y() >> c2 >> p.z()) || c1 != ',' || c2 != ',' || !ss.eof()) {
    throw UsageError("--pose must be X,Y,YAW_DEG (metres, metres, degrees), got '" + text + "'");
  }
  if (!p.allFinite()) throw UsageError("--pose " + text + ": every value must be a finite number");
  return p;
}

/// Refuses a pose outside the world: farther from the origin than the experiment's
/// `failure.world_radius_m` (the bound every waypoint obeys too).
void checkPoseInWorld(const std::string& text, const Vec3& pose, double world_radius_m) {
  const double r = std::hypot(pose.x(), pose.y());  // no overflow for huge values
  if (!(r <= world_radius_m)) {
    std::ostringstream os;
    os << "--pose " << text << ": the position is " << r << " m from the world origin, beyond "
       << "the world radius (failure.world_radius_m = " << world_radius_m << " m)";
    throw UsageError(os.str());
  }
}
}  // namespace

void addRenderCommands(CLI::App& app) {
  struct Args {
    std::string experiment = "default";
    std::string world;
    std::string camera;
    std::string pose = "9,-5,180";
    std::string out;
    std::uint64_t seed = 1;
    int threads = 1;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "render",
      "Render left.png, right.png and depth.png (16-bit, mm, 0 = no return) at a robot pose");
  cmd->add_option("--world", a->world,
                  "world name (configs/worlds/NAME.yaml) or path; default: the experiment's");
  cmd->add_option("--camera", a->camera,
                  "camera name (configs/cameras/NAME.yaml) or path; default: the experiment's");
  cmd->add_option("--experiment", a->experiment, "experiment that supplies the defaults")
      ->capture_default_str();
  cmd->add_option("--pose", a->pose,
                  "robot base pose in the world: X,Y,YAW_DEG (m, m, deg), within the experiment's "
                  "failure.world_radius_m of the origin")
      ->capture_default_str();
  cmd->add_option("--out", a->out, "output folder")->required();
  cmd->add_option("--seed", a->seed, "seed of the pixel noise")->capture_default_str();
  cmd->add_option("--threads", a->threads, "render threads (the images do not depend on it)")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  cmd->callback([a] {
    const Vec3 pose = parsePose(a->pose);
    std::vector<std::string> overrides;
    if (!a->world.empty()) overrides.push_back("world=" + a->world);
    if (!a->camera.empty()) overrides.push_back("camera=" + a->camera);
    const sim::Experiment e = sim::loadExperiment(a->experiment, overrides);
    checkPoseInWorld(a->pose, pose, e.failure.world_radius_m);
    const world::World w = world::buildWorld(e.world);
    const render::Renderer renderer(w, e.camera);
    const SE3 T_w_cl = sensors::basePoseOnFloor(pose.x(), pose.y(), degToRad(pose.z())) *
                       sensors::defaultLeftCameraMount();
    Rng rng = RandomStreams(a->seed).stream("pixel_noise");
    const sensors::StereoImages images = renderer.renderStereo(T_w_cl, rng, true, a->threads);
    const fs::path out(a->out);
    writeFileAtomic(out / "left.png", render::encodePng(images.left));
    writeFileAtomic(out / "right.png", render::encodePng(images.right));
    writeFileAtomic(out / "depth.png", render::encodeDepthPng16(images.depth));
    std::cout << "wrote " << (out / "left.png").string() << ", right.png, depth.png\n";
  });
}

}  // namespace clb::cli
