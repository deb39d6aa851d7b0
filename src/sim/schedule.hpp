#pragma once
// Internal to clb::sim: the pieces both schedulers share, the closed-loop episode
// (episode.cpp) and the open-loop dataset run (dataset_episode.cpp): the event order at
// one instant, the events.log stamp, and one frame through the estimator's slow path.
#include <string>

#include "clbench/estimation/estimator.hpp"
#include "clbench/sim/latency.hpp"
#include "clbench/sim/visual_pipeline.hpp"

namespace clb::sim::internal {

/// Event kinds in their order at one instant (in an episode the dynamics are stepped
/// before any); kControl is the controller tick, or the output tick of a dataset run.
enum class Kind { kImu = 0, kCamera = 1, kVisualStart = 2, kDelivery = 3, kControl = 4 };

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

/// The result of a started frame and when it is to be delivered.
struct ProcessedFrame {
  estimation::VisualResult result;
  TimeNs deliver_ns = 0;
};

/// Calls `estimator.processFrame(frame)` (the frame the pipeline just started), measures
/// its thread CPU time up to the ready mark and in total, turns it into spans with
/// `latency` and finishes the frame in `pipeline`.
ProcessedFrame processOnVisualPath(estimation::Estimator& estimator,
                                   const estimation::StereoFrame& frame, LatencyModel& latency,
                                   VisualPipeline& pipeline);

}  // namespace clb::sim::internal
