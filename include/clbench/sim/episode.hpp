#pragma once
/// \file One episode on one simulated clock: the lockstep scheduler.
///
/// Events, in integer ns. At one instant they run in this fixed order: the dynamics are
/// stepped (1 kHz) up to the instant, then IMU sample, camera capture, start of the
/// visual path, deliveries of visual results, controller tick. Sensor times are
/// `t0 + k * period` (RateSchedule). Cameras render at the exact true pose of their
/// capture time. The visual path is one resource (VisualPipeline); its result is handed
/// to the estimator at f_k and not before.
///
/// Phases: a start phase of `estimator.start_duration_s` (at rest, or a circle at
/// v = w = pi/5 for estimators that ask for it, at most one full turn, then at rest),
/// then the desired trajectory from its start until the reference ends.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "clbench/core/trajectory.hpp"
#include "clbench/estimation/estimator.hpp"
#include "clbench/sensors/imu.hpp"
#include "clbench/sim/experiment.hpp"
#include "clbench/sim/visual_pipeline.hpp"

namespace clb::sim {

struct EpisodeOptions {
  bool progress = true;  ///< show the progress line (on a terminal only)
  /// Render the stereo images even when the estimator does not use them (for on_frame).
  bool render_images = false;
  /// Threads that render each image (the renderer's tiles in parallel): the wall time of
  /// one episode on a machine with idle cores. The images, and so the episode, are the
  /// same bytes for any count; the measured latency never includes rendering. A sweep
  /// keeps 1 and runs a task per core instead.
  int render_threads = 1;
  /// Fill EpisodeRecord::profile (`clbench bench episode`): two thread-CPU clock reads per
  /// call of the event loop, which an episode that is not profiled does not pay.
  bool profile = false;
  /// ns, stop the episode at this instant if the reference lasts longer (scores then
  /// count the missing part as track loss).
  TimeNs stop_ns = kTimeNever;
  /// Observers of the sensor data, called in event order: every IMU sample as the
  /// estimator receives it (with noise), and every captured frame (images set when
  /// rendered) with the true base_link pose at capture. They must not change the episode.
  std::function<void(const sensors::ImuSample&)> on_imu;
  std::function<void(const estimation::StereoFrame&, const std::optional<SE3>&)> on_frame;
};

/// Where an episode's CPU time went: thread CPU time (s) of each part of the event loop,
/// summed over the run, when EpisodeOptions::profile is set (`clbench bench episode`);
/// zero otherwise. Not scored and not written to the run directory: it differs from run
/// to run.
struct StageProfile {
  double dynamics_s = 0.0;  ///< the source brought to each instant (the ODE plant)
  double imu_s = 0.0;       ///< IMU samples made (the noise model) or read
  double frames_s =
      0.0;  ///< camera frames made: rendering or images read (right images on demand too)
  double estimator_frame_s = 0.0;  ///< the visual path: processFrame and its latency model
  double estimator_fast_s = 0.0;   ///< the fast path: addImu, deliver, estimate
  double tick_s = 0.0;             ///< the ticks: controller, world check, records
  double loop_s = 0.0;             ///< the whole event loop, these and the rest
  /// the rest of the loop: event queue and bookkeeping
  double otherS() const {
    return loop_s - dynamics_s - imu_s - frames_s - estimator_frame_s - estimator_fast_s - tick_s;
  }
};

/// The estimator's losses, counted at the control / output ticks: a loss runs from a tick at
/// which the estimator is not tracking (or has no finite estimate) to the next tick at
/// which it is, or to the last tick.
struct LossRecord {
  std::int64_t count = 0;       ///< losses
  TimeNs lost_ns = 0;           ///< time of all losses
  TimeNs longest_ns = 0;        ///< the longest loss
  TimeNs dead_reckoned_ns = 0;  ///< time the controller steered on the estimate while lost
  bool operator==(const LossRecord&) const = default;
};

/// Everything one episode recorded; scored by `summarize` (run_directory.hpp).
struct EpisodeRecord {
  Trajectory desired;  ///< reference poses (z = 0) at the reference's rate
  Trajectory actual;   ///< true base_link pose at each controller tick
  /// the estimate at each controller tick at which it was used: while tracking, and while
  /// dead-reckoning (LossPolicy::kDeadReckon)
  Trajectory estimate;
  std::vector<FrameTiming> frames;  ///< every camera frame: capture, start, delivery, drops
  std::vector<std::string> events;  ///< events.log lines ("t_s kind text")
  TimeNs trajectory_start_ns = 0;   ///< end of the start phase
  TimeNs end_ns = 0;                ///< last simulated instant
  TimeNs planned_end_ns = 0;        ///< the reference's end
  TimeNs valid_estimate_ns = 0;     ///< time covered by valid estimates in the trajectory phase
  LossRecord loss;                  ///< the estimator's losses
  std::string failure;              ///< empty, or why the episode stopped early
  std::string start_motion;         ///< "static" or "circle"
  std::int64_t ode_messages = 0;
  std::uint64_t embree_errors = 0;
  bool rendered = false;  ///< images were rendered
  double wall_s = 0.0;
  StageProfile profile;  ///< CPU time by stage, when profiled (not scored)
};

/// Runs one episode. Throws ConfigError / InvalidArgument for an experiment that cannot
/// run (unknown estimator, bad rates); an estimator failing is recorded, not thrown.
EpisodeRecord runEpisode(const Experiment& experiment, const EpisodeOptions& options = {});

/// The simulated time an episode of `experiment` runs when nothing ends it early: the
/// start phase and the desired trajectory to its end (EpisodeRecord::planned_end_ns),
/// without running it.
TimeNs plannedEndNs(const Experiment& experiment);

}  // namespace clb::sim
