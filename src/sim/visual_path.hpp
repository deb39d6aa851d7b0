#pragma once
// Internal to clb::sim: one frame through the estimator's slow path, timed by the latency
// model and booked by the visual pipeline. Shared by the closed-loop scheduler
// (episode.cpp) and the open-loop dataset runner (dataset_episode.cpp).
#include "clbench/estimation/estimator.hpp"
#include "clbench/sim/latency.hpp"
#include "clbench/sim/visual_pipeline.hpp"

namespace clb::sim::internal {

/// The result of a started frame and when it is to be delivered.
struct ProcessedFrame {
  estimation::VisualResult result;
  TimeNs deliver_ns = 0;
};

/// Calls `estimator.processFrame(frame)` (the frame the pipeline just started), measures
/// its thread CPU time up to the ready mark and in total, turns it into spans with
/// `latency` and finishes the frame in `pipeline`.
ProcessedFrame processOnVisualPath(estimation::Estimator& estimator, const estimation::StereoFrame& frame,
                                   LatencyModel& latency, VisualPipeline& pipeline);

}  // namespace clb::sim::internal
