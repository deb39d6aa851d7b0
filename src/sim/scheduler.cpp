#include "sim/scheduler.hpp"

#include <queue>
#include <type_traits>
#include <vector>

#include "clbench/core/error.hpp"
#include "clbench/core/log.hpp"
#include "sim/schedule.hpp"

namespace clb::sim::internal {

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
      case Kind::kDelivery:
        timed(profile.estimator_fast_s, [&] { estimator.deliver(visual.takeDelivery(ev.index)); });
        break;
      case Kind::kControl: {
        const std::optional<estimation::Estimate> est =
            timed(profile.estimator_fast_s, [&] { return estimator.estimate(now); });
        const bool valid = est && estimator.status() == estimation::EstimatorStatus::kTracking &&
                           est->T_w_b.matrix().allFinite();
        const std::optional<SE3> truth = truth_now(now);
        if (truth) rec.actual.push_back({now, *truth});
        if (valid) {
          rec.estimate.push_back({est->t_ns, est->T_w_b});
          if (last_valid_tick >= 0) rec.valid_estimate_ns += now - last_valid_tick;
          last_valid_tick = now;
          if (truth && (est->T_w_b.translation() - truth->translation()).norm() >
                           settings_.max_estimate_error_m) {
            rec.failure = "diverged: estimate more than " +
                          std::to_string(settings_.max_estimate_error_m) + " m from the " +
                          settings_.truth_name;
          }
        } else {
          last_valid_tick = -1;
          if (est && !est->T_w_b.matrix().allFinite())
            rec.failure = "diverged: non-finite estimate";
        }
        if (std::string failure = timed(
                profile.tick_s, [&] { return source.tick(now, valid ? &*est : nullptr, truth); });
            !failure.empty())
          rec.failure = std::move(failure);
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
  progress.finish();
  rec.end_ns = source.endNs(now);
  if (!rec.failure.empty()) log_event(rec.end_ns, "failure", rec.failure);
  log_event(rec.end_ns, "end",
            "estimator status " + std::string(estimation::statusName(estimator.status())));
  rec.frames = visual.timings();
}

}  // namespace clb::sim::internal
