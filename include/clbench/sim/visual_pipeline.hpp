#pragma once
/// \file The estimator's visual path as one compute resource with a frame policy.
///
/// Frame k captured at t_k starts at s_k = max(t_k, free time of the resource), unless the
/// policy drops it while it waits; its result is delivered at f_k = s_k + ready +
/// transport and the resource is free again at s_k + busy. Nothing from frame k may be
/// used before f_k. The pipeline only keeps the books; the scheduler calls it in its
/// fixed event order. The books also hold the span of the mapping job a frame handed
/// over, if any (the mapping resource, estimation::MappingJob).
#include <cstdint>
#include <deque>
#include <optional>
#include <vector>

#include "clbench/sim/latency.hpp"

namespace clb::sim {

/// The record of one frame, written to latency.csv.
struct FrameTiming {
  std::int64_t frame = 0;  ///< camera frame index k
  TimeNs capture_ns = 0;   ///< t_k
  TimeNs start_ns = -1;    ///< s_k; -1 when dropped
  TimeNs deliver_ns = -1;  ///< f_k; -1 when dropped
  TimeNs free_ns = -1;     ///< when the resource became free again
  bool dropped = false;
  ComputeSpans compute;  ///< the spans the latency model gave
  /// when the mapping job the frame handed over started (-1: it handed none, or the job
  /// never started), and when it was committed (start + its mapping span)
  TimeNs mapping_start_ns = -1;
  TimeNs mapping_end_ns = -1;
  /// the mapping span, 0 without a started job
  TimeNs mappingNs() const { return mapping_start_ns < 0 ? 0 : mapping_end_ns - mapping_start_ns; }
  /// s_k - t_k, 0 for a frame that was dropped or never processed.
  TimeNs queueWaitNs() const { return deliver_ns < 0 ? 0 : start_ns - capture_ns; }
  /// f_k - t_k, 0 for a frame that was dropped or never processed.
  TimeNs latencyNs() const { return deliver_ns < 0 ? 0 : deliver_ns - capture_ns; }
};

class VisualPipeline {
 public:
  VisualPipeline(FramePolicy policy, int queue_size);

  /// A frame was captured at `capture_ns` (non-decreasing).
  void capture(std::int64_t frame, TimeNs capture_ns);
  /// The frame to start at `now_ns`, if the resource is free and a frame waits; it is
  /// taken off the queue and the resource becomes busy until `finish` is called.
  std::optional<std::int64_t> startNext(TimeNs now_ns);
  /// Records the spans of the frame being processed; returns its timing (deliver_ns set).
  const FrameTiming& finish(const ComputeSpans& spans, TimeNs transport_ns);
  /// The mapping job handed over by `frame` starts at `start_ns` and is committed after
  /// `span_ns`.
  void mappingStarted(std::int64_t frame, TimeNs start_ns, TimeNs span_ns);
  /// The time the resource is free (kTimeNever while a started frame is unfinished).
  TimeNs freeAtNs() const { return free_at_; }
  bool hasWaiting() const { return !waiting_.empty(); }
  /// Every frame seen so far, in capture order, with drops.
  const std::vector<FrameTiming>& timings() const { return timings_; }

 private:
  FramePolicy policy_;
  std::size_t queue_size_;
  std::deque<std::size_t> waiting_;  // indices into timings_
  std::optional<std::size_t> running_;
  TimeNs free_at_ = 0;
  std::vector<FrameTiming> timings_;
};

/// Writes timings as latency.csv (atomically): one row per frame, times in ns, with the
/// compute and mapping spans so that a `replay` latency model reproduces the run exactly.
std::string latencyCsv(const std::vector<FrameTiming>& timings);

}  // namespace clb::sim
