#pragma once
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <optional>
// Internal to clb::sim: the pieces of the Scheduler (scheduler.hpp): the event order at one
// instant, the events.log stamp, and one frame through the estimator's slow path.
#include <string>

#include "clbench/estimation/estimator.hpp"
#include "clbench/sim/latency.hpp"
#include "clbench/sim/visual_pipeline.hpp"

namespace clb::sim::internal {

/// Event kinds in their order at one instant (in an episode the dynamics are stepped
/// before any); kControl is the controller tick, or the output tick of a dataset run.
/// A mapping job's commit comes before a frame starts at the same instant (a frame that
/// starts at the end of a mapping span sees its results), and the next job starts right
/// after it, before that frame (which then finds the mapping resource busy).
enum class Kind {
  kImu = 0,
  kCamera = 1,
  kMappingCommit = 2,
  kMappingStart = 3,
  kVisualStart = 4,
  kDelivery = 5,
  kControl = 6,
};

struct Event {
  TimeNs t_ns;
  Kind kind;
  std::int64_t seq;  // insertion order breaks remaining ties
  std::int64_t index;
  bool operator>(const Event& o) const {
    if (t_ns != o.t_ns) return t_ns > o.t_ns;
    if (kind != o.kind) return kind > o.kind;
    return seq > o.seq;
  }
};

/// Seconds with 6 decimals, as events.log writes them.
std::string eventStamp(TimeNs t_ns);

/// The estimator's visual path inside a scheduler: the pipeline's books (VisualPipeline),
/// the latency model, the captured frames waiting to start, the results waiting for
/// their delivery time, and the mapping resource (the jobs processFrame handed over,
/// waiting, running and to commit). It schedules its own kVisualStart, kDelivery,
/// kMappingStart and kMappingCommit events through `push`; the scheduler calls the
/// handlers from its event loop.
class VisualPath {
 public:
  using Push = std::function<void(TimeNs t_ns, Kind kind, std::int64_t index)>;
  VisualPath(const LatencyParams& params, const RandomStreams& streams, Push push);

  /// A camera event: frame `frame.index` captured at `now`.
  void capture(estimation::StereoFrame frame, TimeNs now);
  /// A kVisualStart event: starts the next waiting frame, if the resource is free, and runs
  /// `estimator.processFrame` on it, timed (thread CPU time to the ready mark and in total)
  /// and turned into spans by the latency model; its delivery is scheduled at f_k.
  void start(estimation::Estimator& estimator, TimeNs now);
  /// A kDelivery event: the result of `frame`, handed over once.
  estimation::VisualResult takeDelivery(std::int64_t frame);
  /// A kMappingStart event: the oldest waiting mapping job runs (timed: thread CPU time)
  /// on the estimator's state as it is now; its commit is scheduled after its mapping span.
  void startMapping(TimeNs now);
  /// A kMappingCommit event: the running job's results become the estimator's; the next
  /// waiting job, if any, is scheduled to start now.
  void commitMapping(TimeNs now);

  const std::vector<FrameTiming>& timings() const { return pipeline_.timings(); }
  /// ns, thread CPU time that start() spent in the frames' sensors (right images made on
  /// demand), which the estimator's measured time leaves out.
  TimeNs sensorCpuNs() const { return sensor_cpu_ns_; }

 private:
  void scheduleStart(TimeNs now);
  void scheduleMappingStart(TimeNs now);

  struct MappingWork {
    std::int64_t frame = 0;
    TimeNs capture_ns = 0;
    TimeNs handed_ns = 0;  ///< the end of the call that handed it over
    std::unique_ptr<estimation::MappingJob> job;
  };

  LatencyModel latency_;
  VisualPipeline pipeline_;
  Push push_;
  std::map<std::int64_t, estimation::StereoFrame> waiting_;
  TimeNs sensor_cpu_ns_ = 0;
  std::map<std::int64_t, estimation::VisualResult> in_flight_;
  bool start_scheduled_ = false;
  std::deque<MappingWork> mapping_waiting_;
  std::optional<MappingWork> mapping_running_;
  bool mapping_start_scheduled_ = false;
};

}  // namespace clb::sim::internal
