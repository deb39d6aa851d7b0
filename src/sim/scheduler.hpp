#pragma once
// Internal to clb::sim: the one event loop. A closed-loop episode (episode.cpp: the plant,
// renderer and controller) and a dataset run (dataset_episode.cpp: recorded sensors and an
// output tick) are two EventSources of the same Scheduler; a third source (a replayed run,
// another recording format) is one more EventSource, not another loop.
#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "clbench/estimation/estimator.hpp"
#include "clbench/estimation/truth.hpp"
#include "clbench/sim/episode.hpp"
#include "clbench/sim/latency.hpp"

namespace clb::sim::internal {

/// What feeds the Scheduler: everything in which one kind of run differs from another, and
/// nothing more. Each stream (IMU samples, camera frames, ticks) is numbered from 0; the
/// Scheduler asks for element k's stamp when it has run element k - 1 (so a stamp may depend
/// on what happened before), and for the element itself at its stamp. Stamps of a stream
/// must not decrease.
class EventSource {
 public:
  virtual ~EventSource() = default;

  /// ns, the stamp of IMU sample / camera frame / tick `k`; nullopt when the stream ended.
  virtual std::optional<TimeNs> imuTime(std::int64_t k) const = 0;
  virtual std::optional<TimeNs> frameTime(std::int64_t k) const = 0;
  virtual std::optional<TimeNs> tickTime(std::int64_t k) const = 0;

  /// Brings the source up to instant `t_ns` before any event of that instant runs (the
  /// plant steps its dynamics there). Called with non-decreasing times.
  virtual void advanceTo(TimeNs t_ns) { (void)t_ns; }
  /// IMU sample `k`, stamped `t_ns` (= imuTime(k)), as the estimator receives it.
  virtual sensors::ImuSample imu(std::int64_t k, TimeNs t_ns) = 0;
  /// Camera frame `k` captured at `t_ns` (= frameTime(k)); `index` k, `t_ns` set.
  virtual estimation::StereoFrame frame(std::int64_t k, TimeNs t_ns) = 0;
  /// The true state of base_link, for the record's `actual`, the divergence check and the
  /// truth channel of an estimator that reads it (estimation/truth.hpp); null when the
  /// source has none (a recording without ground truth).
  virtual const estimation::TruthSource* truth() const = 0;
  /// The control / output tick at `t_ns`, after the Scheduler's validity and divergence
  /// checks: `estimate` is the valid estimate of this tick or null, `truth` is truth(t_ns).
  /// Returns a failure that stops the run (and replaces a divergence found at this tick),
  /// or an empty string.
  virtual std::string tick(TimeNs t_ns, const estimation::Estimate* estimate,
                           const std::optional<SE3>& truth) = 0;
  /// ns, the last simulated instant when the run stopped after an event at
  /// `last_event_ns` (a plant with a fixed step may have run past it).
  virtual TimeNs endNs(TimeNs last_event_ns) const { return last_event_ns; }
};

/// What the Scheduler needs besides the source.
struct SchedulerSettings {
  TimeNs start_ns = 0;                ///< the run's first instant (of "start"; the progress origin)
  TimeNs end_ns = kTimeNever;         ///< events after this instant do not run
  double max_estimate_error_m = 1.0;  ///< a valid estimate farther from the truth diverged
  std::string truth_name = "truth";   ///< the truth in the divergence message
  std::string start_text;             ///< the text of events.log's "start" line
  std::string progress_label;         ///< the progress line's label
  bool progress = false;              ///< show the progress line (on a terminal only)
  bool profile = false;               ///< fill the record's `profile` (EpisodeOptions::profile)
  /// the estimate a tick hands the source while the estimator is not tracking: none
  /// (kStop), or (kDeadReckon) the estimator's own, when it is finite and the estimator is
  /// not diverged, until the loss has lasted longer than `max_dead_reckon_ns`
  LossPolicy on_loss = LossPolicy::kStop;
  TimeNs max_dead_reckon_ns = kTimeNever;  ///< ns, with kDeadReckon: a longer loss fails the run
  /// observers, called with every IMU sample and frame before the estimator gets it (a
  /// frame with the true pose at capture, when the source has the truth)
  std::function<void(const sensors::ImuSample&)> on_imu;
  std::function<void(const estimation::StereoFrame&, const std::optional<SE3>&)> on_frame;
};

/// The lockstep event loop on one simulated clock, in integer ns. At one instant the
/// events run in the fixed order of `Kind` (schedule.hpp), after EventSource::advanceTo:
/// IMU sample (to the estimator's fast path), camera capture (into the visual path), start
/// of the visual path (processFrame, timed), deliveries of visual results at their f_k,
/// control / output tick. At each tick the estimate is valid when there is one, the
/// estimator is tracking and the pose is finite. The tick hands the source the valid
/// estimate, or while there is none (a loss) the dead-reckoned one of `on_loss`; a loss
/// longer than `max_dead_reckon_ns` with a dead-reckoned estimate is a navigation failure.
/// An estimate handed to the source farther than `max_estimate_error_m` from the source's
/// truth, or a non-finite one, is a divergence; each of these stops the run, as does a
/// failure the source's tick returns.
class Scheduler {
 public:
  Scheduler(const LatencyParams& latency, const RandomStreams& streams, SchedulerSettings settings);

  /// Gives an estimator that reads the truth its channel (the source must have the truth),
  /// initializes `estimator` with `initial`, logs "start", runs the events of `source` up
  /// to `end_ns` or a failure, logs "failure" (if any) and "end". Writes the record's
  /// `events`, `actual` (truth at each tick, when the source has it), `estimate` (each
  /// estimate handed to the source), `valid_estimate_ns` (time between consecutive valid
  /// ticks), `loss`, `failure`, `end_ns` and `frames`; leaves the rest of `record` as it is.
  void run(estimation::Estimator& estimator, const estimation::InitialState& initial,
           EventSource& source, EpisodeRecord& record);

 private:
  LatencyParams latency_;
  RandomStreams streams_;
  SchedulerSettings settings_;
};

}  // namespace clb::sim::internal
