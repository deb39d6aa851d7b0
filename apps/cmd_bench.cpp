// clbench bench: performance figures as one JSON line each.
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>
#include <numeric>

#include <nlohmann/json.hpp>

#include "clbench/control/desired_trajectory.hpp"
#include "clbench/dynamics/robot_dynamics.hpp"
#include "clbench/estimation/klt/stereo_tracker.hpp"
#include "clbench/estimation/orb/stereo_features.hpp"
#include "clbench/render/renderer.hpp"
#include "clbench/sim/episode.hpp"
#include "clbench/sim/run_directory.hpp"
#include "clbench/sim/experiment.hpp"
#include "clbench/world/floor_map.hpp"
#include "clbench/world/world.hpp"
#include "commands.hpp"

namespace clb::cli {

namespace {
double threadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
double processCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
double wallSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

struct DynamicsBenchArgs {
  double duration_s = 60.0;
  std::string experiment = "default";
};

/// Drives the experiment's robot for the given simulated time with a varying command at
/// 100 Hz and reads the base state every step, as an episode does.
void benchDynamics(const DynamicsBenchArgs& args) {
  const sim::Experiment e = sim::loadExperiment(args.experiment);
  dynamics::RobotDynamics robot(e.robot, Pose2{0.0, 0.0, 0.0}, 0, e.seed);
  const TimeNs end_ns = fromSeconds(args.duration_s);
  const TimeNs command_period_ns = 10 * kNsPerMs;
  double checksum = 0.0;  // keeps the state reads observable
  const auto start = std::chrono::steady_clock::now();
  while (robot.time() < end_ns) {
    if (robot.time() % command_period_ns == 0) {
      const double t = toSeconds(robot.time());
      robot.command(0.5 + 0.4 * std::sin(0.5 * t), 0.6 * std::sin(0.3 * t));
    }
    robot.step();
    checksum += robot.baseState().v_w.x();
  }
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double sim_s = static_cast<double>(robot.time()) / static_cast<double>(kNsPerSecond);
  const nlohmann::json out = {
      {"bench", "dynamics"},
      {"robot", e.robot.name},
      {"sim_s", sim_s},
      {"wall_s", wall_s},
      {"real_time_factor", sim_s / wall_s},
      {"steps", robot.time() / robot.stepNs()},
      {"us_per_step", 1e6 * wall_s / static_cast<double>(robot.time() / robot.stepNs())},
      {"ode_messages", robot.odeMessageCount()},
      {"checksum", checksum},
  };
  std::cout << out.dump() << "\n";
}

void addEpisodeBench(CLI::App& bench) {
  struct Args {
    std::string experiment = "default";
    std::string estimator;
    std::vector<std::string> overrides;
    bool images = false;
    int render_threads = 1;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = bench.add_subcommand(
      "episode",
      "One episode, timed: real-time factor and thread CPU time per simulated second of each "
      "stage of the event loop (dynamics, IMU, frames, the estimator's visual and fast paths, "
      "ticks, the rest) and of the set-up");
  cmd->add_option("--experiment", a->experiment, "experiment")->capture_default_str();
  cmd->add_option("--estimator", a->estimator, "the estimator (as --set estimator=ID)");
  cmd->add_option("--set", a->overrides, "override a field: a.b=value (repeatable)");
  cmd->add_flag("--images", a->images,
                "render both cameras even when the estimator does not use them");
  cmd->add_option("--render-threads", a->render_threads, "threads rendering each image")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  cmd->callback([a] {
    std::vector<std::string> overrides;
    if (!a->estimator.empty()) overrides.push_back("estimator=" + a->estimator);
    overrides.insert(overrides.end(), a->overrides.begin(), a->overrides.end());
    const sim::Experiment e = sim::loadExperiment(a->experiment, overrides);
    const double cpu0 = threadCpuSeconds();
    const sim::EpisodeRecord r = sim::runEpisode(e, {.progress = false,
                                                     .render_images = a->images,
                                                     .render_threads = a->render_threads,
                                                     .profile = true});
    const double cpu = threadCpuSeconds() - cpu0;
    const sim::Summary s = sim::summarize(e, r);
    const sim::Timing& timing = s.timing.value();  // summarize() sets it
    const sim::StageProfile& p = r.profile;
    const double per_s = 1.0 / timing.sim_s;
    nlohmann::json j;
    j["bench"] = "episode";
    j["estimator"] = e.estimator.id;
    j["latency"] = s.latency_model;
    j["rendered"] = r.rendered;
    j["sim_s"] = timing.sim_s;
    j["wall_s"] = r.wall_s;
    j["cpu_s"] = cpu;
    j["real_time_factor"] = timing.real_time_factor;
    j["real_time_factor_cpu"] = timing.sim_s / cpu;
    j["cpu_s_per_sim_s"] = {{"dynamics", p.dynamics_s * per_s},
                            {"imu", p.imu_s * per_s},
                            {"frames", p.frames_s * per_s},
                            {"estimator_frame", p.estimator_frame_s * per_s},
                            {"estimator_fast", p.estimator_fast_s * per_s},
                            {"ticks", p.tick_s * per_s},
                            {"loop_other", p.otherS() * per_s},
                            {"setup_and_scoring", (cpu - p.loop_s) * per_s}};
    j["status"] = s.status;
    std::cout << j.dump() << "\n";
  });
}

void addRenderBench(CLI::App& bench) {
  struct Args {
    std::string experiment = "default";
    std::string world;
    int repeats = 2;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = bench.add_subcommand(
      "render",
      "Stereo pairs on one thread along the experiment trajectory's waypoint polyline (1 m apart): "
      "ms per pair with full shading and noise, Mrays/s, bare traversal Mrays/s (thread CPU time)");
  cmd->add_option("--experiment", a->experiment, "experiment (world, camera, trajectory)")
      ->capture_default_str();
  cmd->add_option("--world", a->world, "world name or path; default: the experiment's");
  cmd->add_option("--repeats", a->repeats, "passes over the poses")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  cmd->callback([a] {
    std::vector<std::string> overrides;
    if (!a->world.empty()) overrides.push_back("world=" + a->world);
    const sim::Experiment e = sim::loadExperiment(a->experiment, overrides);
    const double t_world = wallSeconds();
    const world::World w = world::buildWorld(e.world);
    const double t_scene = wallSeconds();
    const render::Renderer renderer(w, e.camera);
    const double t_ready = wallSeconds();
    std::vector<SE3> poses;
    SE3 T_cl_cr = SE3::Identity();
    T_cl_cr.translation() = Vec3(e.camera.baseline, 0, 0);
    for (const Pose2& p : world::samplePolyline(world::waypointPolylineWorld(e.trajectory), 1.0)) {
      poses.push_back(sensors::basePoseOnFloor(p.x, p.y, p.theta) *
                      sensors::defaultLeftCameraMount());
    }
    Rng rng = RandomStreams(e.seed).stream("pixel_noise");
    for (int i = 0; i < 3; ++i)
      renderer.renderStereo(poses[static_cast<std::size_t>(i) % poses.size()], rng, false);

    const double c0 = threadCpuSeconds(), w0 = wallSeconds();
    std::uint64_t pairs = 0;
    for (int r = 0; r < a->repeats; ++r) {
      for (const SE3& T : poses) {
        const sensors::StereoImages img = renderer.renderStereo(T, rng, false);
        pairs += img.left.pixels.empty() ? 0 : 1;
      }
    }
    const double shade_cpu = threadCpuSeconds() - c0, shade_wall = wallSeconds() - w0;

    const double c1 = threadCpuSeconds();
    std::uint64_t hits = 0;
    for (int r = 0; r < a->repeats; ++r) {
      for (const SE3& T : poses) hits += renderer.traceOnly(T) + renderer.traceOnly(T * T_cl_cr);
    }
    const double trace_cpu = threadCpuSeconds() - c1;
    const double rays = static_cast<double>(pairs) * 2.0 * e.camera.width * e.camera.height;
    nlohmann::json j;
    j["bench"] = "render";
    j["world"] = e.world.name;
    j["width"] = e.camera.width;
    j["height"] = e.camera.height;
    j["stereo_pairs"] = pairs;
    j["ms_per_stereo_pair"] = 1e3 * shade_cpu / static_cast<double>(pairs);
    j["wall_ms_per_stereo_pair"] = 1e3 * shade_wall / static_cast<double>(pairs);
    j["mrays_per_s"] = rays / shade_cpu * 1e-6;
    j["traversal_mrays_per_s"] = rays / trace_cpu * 1e-6;
    j["hit_fraction"] = static_cast<double>(hits) / rays;
    j["triangles"] = w.mesh.triangles.size();
    j["texture_mb"] = static_cast<double>(w.textureBytes()) / 1e6;
    j["world_build_ms"] = 1e3 * (t_scene - t_world);
    j["scene_build_ms"] = 1e3 * (t_ready - t_scene);
    j["embree_errors"] = renderer.stats().embree_errors;
    std::cout << j.dump() << "\n";
  });
}

/// Calls `frame(k, images, R_cprev_ccur)` for `n` stereo pairs rendered at the camera rate
/// along the experiment's desired trajectory from its start (the render untimed by the
/// caller); `R_cprev_ccur` is the true inter-frame rotation, standing in for the gyro
/// (nullptr for the first frame).
template <class F>
void forEachRenderedFrame(const sim::Experiment& e, int n, F&& frame) {
  const world::World w = world::buildWorld(e.world);
  const render::Renderer renderer(w, e.camera);
  const control::DesiredTrajectory desired =
      control::makeDesiredTrajectory(e.trajectory, e.speed, e.controller);
  const RateSchedule frames(e.camera.rate_hz, desired.reference.startTime());
  Rng noise = RandomStreams(e.seed).stream("pixel_noise");
  SE3 T_w_prev = SE3::Identity();
  for (int k = 0; k < n; ++k) {
    const Pose2 b = desired.reference.desired(frames.at(k)).T_w_b;
    const SE3 T_w_cl =
        sensors::basePoseOnFloor(b.x, b.y, b.theta) * sensors::defaultLeftCameraMount();
    const sensors::StereoImages img = renderer.renderStereo(T_w_cl, noise, false);
    const Mat3 R_cprev_ccur = T_w_prev.linear().transpose() * T_w_cl.linear();
    frame(k, img, k == 0 ? nullptr : &R_cprev_ccur);
    T_w_prev = T_w_cl;
  }
}

void addCpuBench(CLI::App& bench) {
  struct Args {
    int frames = 300;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = bench.add_subcommand(
      "cpu",
      "A fixed workload of the estimators' own kernels, to compare computers: on the default "
      "experiment's first stereo pairs of s1 at 1 m/s (rendered, not timed), the ORB front end "
      "of orb and gf (the shared base's extraction and stereo match) and the stereo KLT front "
      "end of msckf and sliding_window (default parameters): process CPU ms per frame of each "
      "and the workload's total. A target computer's latency.cpu_scale is its total over this "
      "computer's, both measured by this command on an otherwise idle machine");
  cmd->add_option("--frames", a->frames, "stereo pairs of the workload")
      ->check(CLI::Range(2, 100000))
      ->capture_default_str();
  cmd->callback([a] {
    const sim::Experiment e = sim::loadExperiment("default", {"trajectory=s1", "speed=1.0"});
    const estimation::orb::OrbStereoExtractor orb(estimation::orb::OrbStereoParams{}, e.camera);
    estimation::klt::StereoKltTracker klt(estimation::klt::KltParams{}, e.camera,
                                          RandomStreams(e.seed).stream("klt"));
    double orb_s = 0.0, klt_s = 0.0, orb_features = 0.0, klt_features = 0.0;
    forEachRenderedFrame(
        e, a->frames, [&](int, const sensors::StereoImages& img, const Mat3* R_cprev_ccur) {
          const double c0 = processCpuSeconds();
          orb_features += static_cast<double>(orb.extract(img.left, img.right).keypoints.size());
          const double c1 = processCpuSeconds();
          klt_features +=
              static_cast<double>(klt.track(img.left, img.right, R_cprev_ccur).features.size());
          orb_s += c1 - c0;
          klt_s += processCpuSeconds() - c1;
        });
    const double n = a->frames;
    nlohmann::json j;
    j["bench"] = "cpu";
    j["frames"] = a->frames;
    j["orb_front_end_ms_per_frame"] = 1e3 * orb_s / n;
    j["klt_front_end_ms_per_frame"] = 1e3 * klt_s / n;
    j["workload_ms"] = 1e3 * (orb_s + klt_s);
    j["orb_keypoints_mean"] = orb_features / n;
    j["klt_features_mean"] = klt_features / n;
    std::cout << j.dump() << "\n";
  });
}

void addKltBench(CLI::App& bench) {
  struct Args {
    std::string experiment = "default";
    std::vector<std::string> overrides;
    int frames = 600;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = bench.add_subcommand("klt",
                                       "The stereo KLT front end (default parameters) on stereo "
                                       "pairs rendered at the camera rate along the "
                                       "experiment's desired trajectory, the true inter-frame "
                                       "rotation standing in for the gyro: CPU ms per "
                                       "frame of track() (process CPU time: OpenCV may use its "
                                       "thread pool), features, tracks, stereo matches");
  cmd->add_option("--experiment", a->experiment, "experiment (world, camera, trajectory, speed)")
      ->capture_default_str();
  cmd->add_option("--set", a->overrides, "override a field: a.b=value (repeatable)");
  cmd->add_option("--frames", a->frames, "frames from the start of the trajectory")
      ->check(CLI::Range(2, 100000))
      ->capture_default_str();
  cmd->callback([a] {
    const sim::Experiment e = sim::loadExperiment(a->experiment, a->overrides);
    estimation::klt::StereoKltTracker tracker(estimation::klt::KltParams{}, e.camera,
                                              RandomStreams(e.seed).stream("klt"));
    std::vector<double> ms;
    double features = 0, tracked = 0, stereo = 0, length = 0, rejected = 0, wall = 0;
    forEachRenderedFrame(
        e, a->frames, [&](int, const sensors::StereoImages& img, const Mat3* R_cprev_ccur) {
          const double c0 = processCpuSeconds(), w0 = wallSeconds();
          const estimation::klt::TrackedFrame f = tracker.track(img.left, img.right, R_cprev_ccur);
          ms.push_back(1e3 * (processCpuSeconds() - c0));
          wall += wallSeconds() - w0;
          features += static_cast<double>(f.features.size());
          tracked += f.stats.tracked;
          stereo += f.stats.stereo_matched;
          rejected += f.stats.rejected_ransac;
          for (const auto& o : f.features) length += o.track_length;
        });
    const double n = static_cast<double>(ms.size());
    std::vector<double> sorted = ms;
    std::sort(sorted.begin(), sorted.end());
    const auto quantile = [&](double q) { return sorted[static_cast<std::size_t>(q * (n - 1))]; };
    nlohmann::json j;
    j["bench"] = "klt";
    j["trajectory"] = e.trajectory.name;
    j["speed"] = e.speed;
    j["frames"] = ms.size();
    j["cpu_ms_mean"] = std::accumulate(ms.begin(), ms.end(), 0.0) / n;
    j["cpu_ms_p50"] = quantile(0.5);
    j["cpu_ms_p95"] = quantile(0.95);
    j["cpu_ms_max"] = sorted.back();
    j["wall_ms_mean"] = 1e3 * wall / n;
    j["features_mean"] = features / n;
    j["tracked_mean"] = tracked / n;
    j["stereo_matched_mean"] = stereo / n;
    j["rejected_ransac_mean"] = rejected / n;
    j["track_length_mean"] = features > 0 ? length / features : 0.0;
    std::cout << j.dump() << "\n";
  });
}
}  // namespace

void addBenchCommands(CLI::App& app) {
  CLI::App* bench = app.add_subcommand("bench", "Performance benchmarks (one JSON line each)");
  bench->require_subcommand(1);
  auto dyn = std::make_shared<DynamicsBenchArgs>();
  CLI::App* dyn_cmd =
      bench->add_subcommand("dynamics", "Step the ODE robot with a varying command");
  dyn_cmd->add_option("--duration", dyn->duration_s, "simulated seconds")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  dyn_cmd->add_option("--experiment", dyn->experiment, "experiment whose robot to use")
      ->capture_default_str();
  dyn_cmd->callback([dyn] { benchDynamics(*dyn); });
  addRenderBench(*bench);
  addKltBench(*bench);
  addCpuBench(*bench);
  addEpisodeBench(*bench);
}

}  // namespace clb::cli
