#include "clbench/sim/episode.hpp"

#include <chrono>
#include <cmath>
#include <memory>

#include "clbench/control/desired_trajectory.hpp"
#include "clbench/control/tracking.hpp"
#include "clbench/core/error.hpp"
#include "clbench/dynamics/robot_dynamics.hpp"
#include "clbench/estimation/estimator.hpp"
#include "clbench/render/renderer.hpp"
#include "clbench/sensors/imu.hpp"
#include "clbench/world/world.hpp"
#include "sim/scheduler.hpp"

namespace clb::sim {
namespace {

using estimation::Estimator;

class DynamicsTruth final : public estimation::TruthSource {
 public:
  explicit DynamicsTruth(const dynamics::RobotDynamics& robot) : robot_(robot) {}
  SE3 poseNow(TimeNs t_ns) const override {
    return robot_.frameStateAt(SE3::Identity(), t_ns).T_w_f;
  }
  Vec3 velocityNow(TimeNs t_ns) const override {
    return robot_.frameStateAt(SE3::Identity(), t_ns).v_w;
  }

 private:
  const dynamics::RobotDynamics& robot_;
};

/// The closed loop as the Scheduler's source: the ODE plant stepped up to each instant
/// (the start phase's open-loop commands at the physics rate), the IMU from the true motion
/// through the noise model, the renderer at the true camera pose, and at each tick the
/// controller (fed the estimate, closed loop, or the truth, open loop) and the world check.
class Plant final : public internal::EventSource {
 public:
  struct Setup {
    const Experiment* experiment = nullptr;
    dynamics::RobotDynamics* robot = nullptr;
    const control::ReferenceTrajectory* reference = nullptr;
    estimation::StartMotion motion = estimation::StartMotion::kStatic;
    TimeNs trajectory_start_ns = 0;                    ///< end of the start phase
    TimeNs circle_end_ns = 0;                          ///< end of the start circle
    double circle_rate = 0.0;                          ///< m/s and rad/s of the start circle
    std::shared_ptr<const render::Renderer> renderer;  ///< null: frames without images
    int render_threads = 1;                            ///< EpisodeOptions::render_threads
  };

  Plant(const Setup& setup, const RandomStreams& streams)
      : s_(setup),
        e_(*setup.experiment),
        robot_(*setup.robot),
        truth_(robot_),
        T_b_imu_(e_.robot.imu_mount.T_b_s()),
        T_b_cl_(e_.robot.left_camera_mount.T_b_s()),
        imu_clock_(e_.imu.update_rate, 0),
        camera_clock_(e_.camera.rate_hz, 0),
        control_clock_(e_.controller.tracking.rate_hz, setup.trajectory_start_ns),
        imu_noise_(e_.imu, streams, "imu"),
        imu_prev_(robot_.frameStateAt(T_b_imu_, 0)),
        pixel_rng_(streams.stream("pixels")) {}

  const estimation::TruthSource& truthSource() const { return truth_; }

  // the first IMU sample reads the interval after t = 0
  std::optional<TimeNs> imuTime(std::int64_t k) const override { return imu_clock_.at(k + 1); }
  std::optional<TimeNs> frameTime(std::int64_t k) const override { return camera_clock_.at(k); }
  std::optional<TimeNs> tickTime(std::int64_t k) const override { return control_clock_.at(k); }

  void advanceTo(TimeNs t) override {
    while (robot_.time() < t) {
      if (robot_.time() < s_.trajectory_start_ns) {
        const bool circling =
            s_.motion == estimation::StartMotion::kCircle && robot_.time() < s_.circle_end_ns;
        robot_.command(circling ? s_.circle_rate : 0.0, circling ? s_.circle_rate : 0.0);
      }
      robot_.step();
    }
  }

  sensors::ImuSample imu(std::int64_t, TimeNs t) override {
    const dynamics::FrameState curr = robot_.frameStateAt(T_b_imu_, t);
    const sensors::ImuSample sample =
        imu_noise_.apply(sensors::idealImuSample(imu_prev_, curr, e_.robot.gravity));
    imu_prev_ = curr;
    return sample;
  }

  estimation::StereoFrame frame(std::int64_t k, TimeNs t) override {
    estimation::StereoFrame frame{.index = k, .t_ns = t, .images = nullptr};
    if (s_.renderer) {
      frame.images = std::make_shared<sensors::StereoCapture>(render::renderStereoOnDemand(
          s_.renderer, truth_.poseNow(t) * T_b_cl_, pixel_rng_, s_.render_threads));
    }
    return frame;
  }

  const estimation::TruthSource* truth() const override { return &truth_; }

  std::string tick(TimeNs t, const estimation::Estimate* est,
                   const std::optional<SE3>& T_true) override {
    control::VelocityCommand command;
    if (e_.mode == LoopMode::kOpen) {
      command = control::trackingCommand(Pose2::fromSE3(*T_true), t, *s_.reference,
                                         e_.controller.tracking);
    } else if (est) {
      command = control::trackingCommand(Pose2::fromSE3(est->T_w_b), est->t_ns, *s_.reference,
                                         e_.controller.tracking);
    }  // else no estimate: stop
    robot_.command(command.v, command.w);
    if (T_true->translation().head<2>().norm() > e_.failure.world_radius_m) {
      return "left the world: more than " + std::to_string(e_.failure.world_radius_m) +
             " m from the origin";
    }
    return {};
  }

  TimeNs endNs(TimeNs) const override { return robot_.time(); }

 private:
  Setup s_;
  const Experiment& e_;
  dynamics::RobotDynamics& robot_;
  DynamicsTruth truth_;
  SE3 T_b_imu_, T_b_cl_;
  RateSchedule imu_clock_, camera_clock_, control_clock_;
  sensors::ImuNoiseModel imu_noise_;
  dynamics::FrameState imu_prev_;
  Rng pixel_rng_;
};

}  // namespace

EpisodeRecord runEpisode(const Experiment& e, const EpisodeOptions& options) {
  const auto wall_start = std::chrono::steady_clock::now();
  if (options.render_threads < 1)
    throw InvalidArgument("render_threads must be at least 1, got " +
                          std::to_string(options.render_threads));
  EpisodeRecord rec;
  const RandomStreams streams(e.seed);

  // ---- the estimator and its start phase
  const SE3 T_b_imu = e.robot.imu_mount.T_b_s();
  const SE3 T_b_cl = e.robot.left_camera_mount.T_b_s();
  estimation::EstimatorContext context{.imu = &e.imu,
                                       .camera = &e.camera,
                                       .T_b_imu = T_b_imu,
                                       .T_b_cl = T_b_cl,
                                       .T_b_cr = e.robot.T_b_right_camera(),
                                       .gravity = e.robot.gravity,
                                       .streams = streams};
  std::unique_ptr<Estimator> estimator;
  try {
    estimator = e.estimator.create(context);
  } catch (const InvalidArgument& err) {
    throw ConfigError("experiment", 0, "estimator.id", err.what());
  }
  estimation::StartMotion motion = estimator->startMotion();
  if (e.estimator.start_motion == "static") motion = estimation::StartMotion::kStatic;
  if (e.estimator.start_motion == "circle") motion = estimation::StartMotion::kCircle;
  rec.start_motion = motion == estimation::StartMotion::kCircle ? "circle" : "static";
  const TimeNs t_traj = fromSeconds(e.estimator.start_duration_s);
  constexpr double kCircleRate = kPi / 5.0;  // v = w = pi/5, one full turn in 10 s
  const TimeNs circle_end = std::min(t_traj, fromSeconds(2.0 * kPi / kCircleRate));
  rec.trajectory_start_ns = t_traj;

  // ---- the plant, the desired trajectory and the controller
  const control::DesiredTrajectory desired =
      control::makeDesiredTrajectory(e.trajectory, e.speed, e.controller, t_traj);
  const control::ReferenceTrajectory& reference = desired.reference;
  rec.planned_end_ns = reference.endTime();
  dynamics::RobotDynamics robot(e.robot, control::startPoseWorld(e.trajectory), 0, e.seed);
  // the desired path lies in the plane base_link drives in (its height at rest)
  const double base_z = robot.frameStateAt(SE3::Identity(), 0).T_w_f.translation().z();
  for (const control::ReferenceState& s : reference.samples())
    rec.desired.push_back({s.t_ns, s.T_w_b.toSE3(base_z)});
  const TimeNs step_ns = robot.stepNs();
  const RateSchedule control_clock(e.controller.tracking.rate_hz, t_traj);
  if (control_clock.at(1) - control_clock.at(0) !=
          fromSeconds(1.0 / e.controller.tracking.rate_hz) ||
      (control_clock.at(1) - control_clock.at(0)) % step_ns != 0 || t_traj % step_ns != 0) {
    throw ConfigError(
        "experiment", 0, "controller.tracking.rate_hz",
        "the control period and the start phase must be whole multiples of the physics step");
  }

  // ---- sensors
  const bool render_images = estimator->usesImages() || options.render_images;
  std::unique_ptr<world::World> world_model;
  std::shared_ptr<const render::Renderer> renderer;
  if (render_images) {
    world_model = std::make_unique<world::World>(world::buildWorld(e.world));
    renderer = std::make_shared<const render::Renderer>(*world_model, e.camera);
  }
  rec.rendered = render_images;
  Plant plant({.experiment = &e,
               .robot = &robot,
               .reference = &reference,
               .motion = motion,
               .trajectory_start_ns = t_traj,
               .circle_end_ns = circle_end,
               .circle_rate = kCircleRate,
               .renderer = renderer,
               .render_threads = options.render_threads},
              streams);

  // ---- the run
  internal::Scheduler scheduler(
      e.latency, streams,
      {.start_ns = 0,
       .end_ns = std::min(reference.endTime(), options.stop_ns),
       .max_estimate_error_m = e.failure.max_estimate_error_m,
       .truth_name = "truth",
       .start_text = "estimator " + e.estimator.id + ", start motion " + rec.start_motion,
       .progress_label = "episode " + e.name,
       .progress = options.progress,
       .profile = options.profile,
       // open loop steers on the truth: the estimate counts only while tracking
       .on_loss = e.mode == LoopMode::kClosed ? e.on_loss : LossPolicy::kStop,
       .max_dead_reckon_ns = fromSeconds(e.failure.max_dead_reckon_s),
       .on_imu = options.on_imu,
       .on_frame = options.on_frame});
  scheduler.run(*estimator,
                {.t_ns = 0, .T_w_b = plant.truthSource().poseNow(0), .v_w = Vec3::Zero()}, plant,
                rec);
  rec.ode_messages = robot.odeMessageCount();
  rec.embree_errors = renderer ? renderer->stats().embree_errors : 0;
  rec.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return rec;
}

TimeNs plannedEndNs(const Experiment& e) {
  return control::makeDesiredTrajectory(e.trajectory, e.speed, e.controller,
                                        fromSeconds(e.estimator.start_duration_s))
      .reference.endTime();
}

}  // namespace clb::sim
