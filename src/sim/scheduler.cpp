#include "sim/scheduler.hpp"

#include <algorithm>
#include <cstdio>
#include <queue>
#include <type_traits>
#include <vector>

#include "clbench/core/error.hpp"
#include "clbench/core/log.hpp"
#include "sim/schedule.hpp"

namespace clb::sim::internal {
namespace {
/// "20.000" of 20 s.
std::string seconds(TimeNs t) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", toSeconds(t));
  return buf;
}
}  // namespace

Scheduler::Scheduler(const LatencyParams& latency, const RandomStreams& streams,
                     SchedulerSettings settings)
    : latency_(latency), streams_(streams), settings_(std::move(settings)) {}

void Scheduler::run(estimation::Estimator& estimator, const estimation::InitialState& initial,
                    EventSource& source, EpisodeRecord& rec) {
  auto log_event = [&](TimeNs t, const std::string& kind, const std::string& text) {
    rec.events.push_back(eventStamp(t) + " " + kind + " " + text);
  };
  const estimation::TruthSource* truth_source = source.truth();
  estimation::TruthAware* truth_channel = estimation::truthChannel(estimator);
  if (truth_channel != nullptr) {
    CLB_CHECK(truth_source != nullptr, "an estimator that reads the truth, without a truth");
    truth_channel->setTruth(*truth_source);
  }
  auto truth_now = [&](TimeNs t) -> std::optional<SE3> {
    if (truth_source == nullptr) return std::nullopt;
    return truth_source->poseNow(t);
  };
  estimator.initialize(initial);
  log_event(settings_.start_ns, "start", settings_.start_text);

  std::priority_queue<Event, std::vector<Event>, std::greater<>> queue;
  std::int64_t seq = 0;
  auto push = [&](TimeNs t, Kind kind, std::int64_t index) {
    queue.push(Event{t, kind, seq++, index});
  };
  // the next element of a stream, if it has one
  auto push_next = [&](const std::optional<TimeNs>& t, Kind kind, std::int64_t index) {
    if (t) push(*t, kind, index);
  };
  push_next(source.imuTime(0), Kind::kImu, 0);
  push_next(source.frameTime(0), Kind::kCamera, 0);
  push_next(source.tickTime(0), Kind::kControl, 0);
  VisualPath visual(latency_, streams_, push);

  const TimeNs origin = settings_.start_ns;
  log::Progress progress(settings_.progress_label, toSeconds(settings_.end_ns - origin),
                         settings_.progress && log::interactiveTerminal());
  TimeNs last_valid_tick = -1;
  // the current loss's first tick (-1: not lost), the last tick, and the previous tick
  // when it steered on a dead-reckoned estimate (else -1)
  TimeNs loss_start = -1;
  TimeNs last_tick = -1;
  TimeNs dead_reckoned_tick = -1;
  auto end_loss = [&](TimeNs t) {
    rec.loss.lost_ns += t - loss_start;
    rec.loss.longest_ns = std::max(rec.loss.longest_ns, t - loss_start);
    loss_start = -1;
  };
  TimeNs now = settings_.start_ns;
  StageProfile& profile = rec.profile;
  const bool profiling = settings_.profile;
  // runs `f`, adding its thread CPU time to `stage_s` when profiling (a clock read is a
  // system call: an episode that is not profiled makes none per event)
  auto timed = [profiling](double& stage_s, auto&& f) {
    if (!profiling) return f();
    const TimeNs t0 = threadCpuTimeNs();
    if constexpr (std::is_void_v<decltype(f())>) {
      f();
      stage_s += toSeconds(threadCpuTimeNs() - t0);
    } else {
      auto out = f();
      stage_s += toSeconds(threadCpuTimeNs() - t0);
      return out;
    }
  };
  const TimeNs loop0 = profiling ? threadCpuTimeNs() : 0;
  while (!queue.empty() && queue.top().t_ns <= settings_.end_ns && rec.failure.empty()) {
    const Event ev = queue.top();
    queue.pop();
    now = ev.t_ns;
    timed(profile.dynamics_s, [&] { source.advanceTo(now); });
    switch (ev.kind) {
      case Kind::kImu: {
        const sensors::ImuSample sample =
            timed(profile.imu_s, [&] { return source.imu(ev.index, now); });
        if (settings_.on_imu) settings_.on_imu(sample);
        timed(profile.estimator_fast_s, [&] { estimator.addImu(sample); });
        push_next(source.imuTime(ev.index + 1), Kind::kImu, ev.index + 1);
        break;
      }
      case Kind::kCamera: {
        estimation::StereoFrame frame =
            timed(profile.frames_s, [&] { return source.frame(ev.index, now); });
        if (settings_.on_frame || truth_channel != nullptr) {
          const std::optional<SE3> truth = truth_now(now);
          if (settings_.on_frame) settings_.on_frame(frame, truth);
          if (truth_channel != nullptr) truth_channel->captureTruth(frame.index, now, *truth);
        }
        visual.capture(std::move(frame), now);
        push_next(source.frameTime(ev.index + 1), Kind::kCamera, ev.index + 1);
        break;
      }
      case Kind::kVisualStart:
        timed(profile.estimator_frame_s, [&] { visual.start(estimator, now); });
        break;
      case Kind::kMappingStart:
        timed(profile.estimator_frame_s, [&] { visual.startMapping(now); });
        break;
      case Kind::kMappingCommit:
        timed(profile.estimator_frame_s, [&] { visual.commitMapping(now); });
        break;
      case Kind::kDelivery:
        timed(profile.estimator_fast_s, [&] { estimator.deliver(visual.takeDelivery(ev.index)); });
        break;
      case Kind::kControl: {
        const std::optional<estimation::Estimate> est =
            timed(profile.estimator_fast_s, [&] { return estimator.estimate(now); });
        const estimation::EstimatorStatus status = estimator.status();
        const bool finite = est && est->T_w_b.matrix().allFinite();
        const bool valid = finite && status == estimation::EstimatorStatus::kTracking;
        const std::optional<SE3> truth = truth_now(now);
        if (truth) rec.actual.push_back({now, *truth});
        // a loss: from the first tick without a valid estimate to the next tick with one
        if (dead_reckoned_tick >= 0) rec.loss.dead_reckoned_ns += now - dead_reckoned_tick;
        dead_reckoned_tick = -1;
        if (!valid && loss_start < 0) {
          loss_start = now;
          ++rec.loss.count;
        }
        if (valid && loss_start >= 0) end_loss(now);
        bool dead_reckoning = false;
        if (!valid && settings_.on_loss == LossPolicy::kDeadReckon && finite &&
            status != estimation::EstimatorStatus::kDiverged) {
          if (now - loss_start > settings_.max_dead_reckon_ns) {
            rec.failure = "navigation failure: dead reckoning for more than " +
                          seconds(settings_.max_dead_reckon_ns) + " s (lost since " +
                          seconds(loss_start) + " s)";
          } else {
            dead_reckoning = true;
            dead_reckoned_tick = now;
          }
        }
        const bool used = valid || dead_reckoning;
        if (valid) {
          if (last_valid_tick >= 0) rec.valid_estimate_ns += now - last_valid_tick;
          last_valid_tick = now;
        } else {
          last_valid_tick = -1;
          if (est && !finite) rec.failure = "diverged: non-finite estimate";
        }
        if (used) {
          rec.estimate.push_back({est->t_ns, est->T_w_b});
          if (truth && (est->T_w_b.translation() - truth->translation()).norm() >
                           settings_.max_estimate_error_m) {
            rec.failure = "diverged: estimate more than " +
                          std::to_string(settings_.max_estimate_error_m) + " m from the " +
                          settings_.truth_name;
          }
        }
        if (std::string failure = timed(
                profile.tick_s, [&] { return source.tick(now, used ? &*est : nullptr, truth); });
            !failure.empty())
          rec.failure = std::move(failure);
        last_tick = now;
        progress.update(toSeconds(now - origin));
        push_next(source.tickTime(ev.index + 1), Kind::kControl, ev.index + 1);
        break;
      }
    }
  }
  if (profiling) {
    profile.loop_s += toSeconds(threadCpuTimeNs() - loop0);
    // right images made on demand in processFrame are the frames' cost, not the estimator's
    profile.estimator_frame_s -= toSeconds(visual.sensorCpuNs());
    profile.frames_s += toSeconds(visual.sensorCpuNs());
  }
  if (loss_start >= 0) end_loss(last_tick);  // lost to the last tick
  progress.finish();
  rec.end_ns = source.endNs(now);
  if (!rec.failure.empty()) log_event(rec.end_ns, "failure", rec.failure);
  log_event(rec.end_ns, "end",
            "estimator status " + std::string(estimation::statusName(estimator.status())));
  rec.frames = visual.timings();
}

}  // namespace clb::sim::internal
