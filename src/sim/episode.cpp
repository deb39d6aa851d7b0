#include "clbench/sim/episode.hpp"

#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <queue>
#include <sstream>

#include "clbench/control/desired_trajectory.hpp"
#include "clbench/control/tracking.hpp"
#include "clbench/core/error.hpp"
#include "clbench/core/log.hpp"
#include "clbench/dynamics/robot_dynamics.hpp"
#include "clbench/estimation/estimator.hpp"
#include "clbench/render/renderer.hpp"
#include "clbench/sensors/imu.hpp"
#include "clbench/world/world.hpp"
#include "sim/schedule.hpp"

namespace clb::sim {
namespace {

using estimation::Estimator;

using internal::Event;
using internal::Kind;

class DynamicsTruth final : public estimation::TruthSource {
 public:
  explicit DynamicsTruth(const dynamics::RobotDynamics& robot) : robot_(robot) {}
  SE3 poseNow(TimeNs t_ns) const override { return robot_.frameStateAt(SE3::Identity(), t_ns).T_w_f; }
  Vec3 velocityNow(TimeNs t_ns) const override { return robot_.frameStateAt(SE3::Identity(), t_ns).v_w; }

 private:
  const dynamics::RobotDynamics& robot_;
};

}  // namespace

EpisodeRecord runEpisode(const Experiment& e, const EpisodeOptions& options) {
  const auto wall_start = std::chrono::steady_clock::now();
  EpisodeRecord rec;
  const RandomStreams streams(e.seed);
  auto log_event = [&](TimeNs t, const std::string& kind, const std::string& text) {
    rec.events.push_back(internal::eventStamp(t) + " " + kind + " " + text);
  };

  // ---- the estimator and its start phase
  const SE3 T_b_imu = e.robot.imu_mount.T_b_s();
  const SE3 T_b_cl = e.robot.left_camera_mount.T_b_s();
  estimation::EstimatorContext context{.params = &e.estimator,
                                       .imu = &e.imu,
                                       .camera = &e.camera,
                                       .T_b_imu = T_b_imu,
                                       .T_b_cl = T_b_cl,
                                       .T_b_cr = e.robot.T_b_right_camera(),
                                       .gravity = e.robot.gravity,
                                       .streams = streams};
  std::unique_ptr<Estimator> estimator;
  try {
    estimator = estimation::EstimatorRegistry::instance().create(e.estimator.id, context);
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
  DynamicsTruth truth(robot);
  // the desired path lies in the plane base_link drives in (its height at rest)
  const double base_z = truth.poseNow(0).translation().z();
  for (const control::ReferenceState& s : reference.samples()) rec.desired.push_back({s.t_ns, s.T_w_b.toSE3(base_z)});
  const TimeNs step_ns = robot.stepNs();
  const RateSchedule control_clock(e.controller.tracking.rate_hz, t_traj);
  if (control_clock.at(1) - control_clock.at(0) != fromSeconds(1.0 / e.controller.tracking.rate_hz) ||
      (control_clock.at(1) - control_clock.at(0)) % step_ns != 0 || t_traj % step_ns != 0) {
    throw ConfigError("experiment", 0, "controller.tracking.rate_hz",
                      "the control period and the start phase must be whole multiples of the physics step");
  }

  // ---- sensors
  const RateSchedule imu_clock(e.imu.update_rate, 0);
  const RateSchedule camera_clock(e.camera.rate_hz, 0);
  sensors::ImuNoiseModel imu_noise(e.imu, streams, "imu");
  dynamics::FrameState imu_prev = robot.frameStateAt(T_b_imu, 0);
  const bool render_images = estimator->usesImages() || options.render_images;
  std::unique_ptr<world::World> world_model;
  std::unique_ptr<render::Renderer> renderer;
  Rng pixel_rng = streams.stream("pixels");
  if (render_images) {
    world_model = std::make_unique<world::World>(world::buildWorld(e.world));
    renderer = std::make_unique<render::Renderer>(*world_model, e.camera);
  }
  rec.rendered = render_images;

  // ---- the visual path

  estimator->initialize({.t_ns = 0, .T_w_b = truth.poseNow(0), .v_w = Vec3::Zero(), .truth = &truth});
  log_event(0, "start", "estimator " + e.estimator.id + ", start motion " + rec.start_motion);

  std::priority_queue<Event, std::vector<Event>, std::greater<>> queue;
  std::int64_t seq = 0;
  auto push = [&](TimeNs t, Kind kind, std::int64_t index) { queue.push(Event{t, kind, seq++, index}); };
  push(imu_clock.at(1), Kind::kImu, 1);
  push(camera_clock.at(0), Kind::kCamera, 0);
  push(control_clock.at(0), Kind::kControl, 0);
  internal::VisualPath visual(e.latency, streams, push);

  const TimeNs end_ns = std::min(reference.endTime(), options.stop_ns);
  log::Progress progress("episode " + e.name, toSeconds(end_ns), options.progress && log::interactiveTerminal());
  control::VelocityCommand command;
  TimeNs last_valid_tick = -1;

  while (!queue.empty() && queue.top().t_ns <= end_ns && rec.failure.empty()) {
    const Event ev = queue.top();
    queue.pop();
    const TimeNs t = ev.t_ns;
    // the start phase drives open loop, command by command at the physics rate
    while (robot.time() < t) {
      if (robot.time() < t_traj) {
        const bool circling = motion == estimation::StartMotion::kCircle && robot.time() < circle_end;
        robot.command(circling ? kCircleRate : 0.0, circling ? kCircleRate : 0.0);
      }
      robot.step();
    }
    switch (ev.kind) {
      case Kind::kImu: {
        const dynamics::FrameState curr = robot.frameStateAt(T_b_imu, t);
        const sensors::ImuSample sample = imu_noise.apply(sensors::idealImuSample(imu_prev, curr, e.robot.gravity));
        if (options.on_imu) options.on_imu(sample);
        estimator->addImu(sample);
        imu_prev = curr;
        push(imu_clock.at(ev.index + 1), Kind::kImu, ev.index + 1);
        break;
      }
      case Kind::kCamera: {
        estimation::StereoFrame frame{.index = ev.index, .t_ns = t, .images = nullptr, .truth_T_w_b = truth.poseNow(t)};
        if (render_images) {
          frame.images = std::make_shared<render::StereoImages>(
              renderer->renderStereo(frame.truth_T_w_b * T_b_cl, pixel_rng, false));
        }
        if (options.on_frame) options.on_frame(frame);
        visual.capture(std::move(frame), t);
        push(camera_clock.at(ev.index + 1), Kind::kCamera, ev.index + 1);
        break;
      }
      case Kind::kVisualStart:
        visual.start(*estimator, t);
        break;
      case Kind::kDelivery:
        estimator->deliver(visual.takeDelivery(ev.index));
        break;
      case Kind::kControl: {
        const SE3 T_true = truth.poseNow(t);
        const std::optional<estimation::Estimate> est = estimator->estimate(t);
        const bool valid = est && estimator->status() == estimation::EstimatorStatus::kTracking &&
                           est->T_w_b.matrix().allFinite();
        rec.actual.push_back({t, T_true});
        if (valid) {
          rec.estimate.push_back({est->t_ns, est->T_w_b});
          if (last_valid_tick >= 0) rec.valid_estimate_ns += t - last_valid_tick;
          last_valid_tick = t;
          if ((est->T_w_b.translation() - T_true.translation()).norm() > e.failure.max_estimate_error_m) {
            rec.failure = "diverged: estimate more than " + std::to_string(e.failure.max_estimate_error_m) + " m from the truth";
          }
        } else {
          last_valid_tick = -1;
          if (est && !est->T_w_b.matrix().allFinite()) rec.failure = "diverged: non-finite estimate";
        }
        if (e.mode == LoopMode::kOpen) {
          command = control::trackingCommand(Pose2::fromSE3(T_true), t, reference, e.controller.tracking);
        } else if (valid) {
          command = control::trackingCommand(Pose2::fromSE3(est->T_w_b), est->t_ns, reference, e.controller.tracking);
        } else {
          command = {};  // no estimate: stop
        }
        robot.command(command.v, command.w);
        if (T_true.translation().head<2>().norm() > e.failure.world_radius_m) {
          rec.failure = "left the world: more than " + std::to_string(e.failure.world_radius_m) + " m from the origin";
        }
        progress.update(toSeconds(t));
        push(control_clock.at(ev.index + 1), Kind::kControl, ev.index + 1);
        break;
      }
    }
  }
  progress.finish();
  rec.end_ns = robot.time();
  if (!rec.failure.empty()) log_event(rec.end_ns, "failure", rec.failure);
  log_event(rec.end_ns, "end", "estimator status " + std::string(estimation::statusName(estimator->status())));
  rec.frames = visual.timings();
  rec.ode_messages = robot.odeMessageCount();
  rec.embree_errors = renderer ? renderer->stats().embree_errors : 0;
  rec.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return rec;
}

}  // namespace clb::sim
