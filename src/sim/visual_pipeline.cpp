#include "clbench/sim/visual_pipeline.hpp"

#include <sstream>

#include "clbench/core/error.hpp"

namespace clb::sim {

VisualPipeline::VisualPipeline(FramePolicy policy, int queue_size)
    : policy_(policy),
      queue_size_(policy == FramePolicy::kLatest ? 1 : static_cast<std::size_t>(queue_size)) {
  CLB_CHECK(queue_size >= 1, "queue_size ", queue_size);
}

void VisualPipeline::capture(std::int64_t frame, TimeNs capture_ns) {
  CLB_CHECK(timings_.empty() || capture_ns >= timings_.back().capture_ns, "frames out of order");
  timings_.push_back(FrameTiming{.frame = frame, .capture_ns = capture_ns});
  waiting_.push_back(timings_.size() - 1);
  // over capacity: the oldest waiting frame is dropped (for `latest` that keeps the newest)
  while (waiting_.size() > queue_size_) {
    timings_[waiting_.front()].dropped = true;
    waiting_.pop_front();
  }
}

std::optional<std::int64_t> VisualPipeline::startNext(TimeNs now_ns) {
  if (running_ || waiting_.empty() || now_ns < free_at_) return std::nullopt;
  const std::size_t i = waiting_.front();
  waiting_.pop_front();
  timings_[i].start_ns = now_ns;
  running_ = i;
  free_at_ = kTimeNever;
  return timings_[i].frame;
}

const FrameTiming& VisualPipeline::finish(const ComputeSpans& spans, TimeNs transport_ns) {
  CLB_CHECK(running_.has_value(), "finish without a running frame");
  CLB_CHECK(spans.ready_ns >= 0 && spans.busy_ns >= spans.ready_ns, "bad compute spans");
  FrameTiming& t = timings_[*running_];
  t.compute = spans;
  t.deliver_ns = t.start_ns + spans.ready_ns + transport_ns;
  t.free_ns = t.start_ns + spans.busy_ns;
  free_at_ = t.free_ns;
  running_.reset();
  return t;
}

void VisualPipeline::mappingStarted(std::int64_t frame, TimeNs start_ns, TimeNs span_ns) {
  CLB_CHECK(frame >= 0 && static_cast<std::size_t>(frame) < timings_.size(), "frame ", frame);
  CLB_CHECK(span_ns >= 0, "bad mapping span");
  FrameTiming& t = timings_[static_cast<std::size_t>(frame)];
  CLB_CHECK(t.frame == frame && t.mapping_start_ns < 0, "a second mapping job of frame ", frame);
  t.mapping_start_ns = start_ns;
  t.mapping_end_ns = start_ns + span_ns;
}

std::string latencyCsv(const std::vector<FrameTiming>& timings) {
  std::ostringstream os;
  os << "frame,capture_ns,start_ns,deliver_ns,free_ns,dropped,queue_wait_ns,latency_ns,"
        "compute_ready_ns,compute_busy_ns,mapping_start_ns,mapping_end_ns,compute_mapping_ns\n";
  for (const FrameTiming& t : timings) {
    os << t.frame << ',' << t.capture_ns << ',' << t.start_ns << ',' << t.deliver_ns << ','
       << t.free_ns << ',' << (t.dropped ? 1 : 0) << ',' << t.queueWaitNs() << ',' << t.latencyNs()
       << ',' << t.compute.ready_ns << ',' << t.compute.busy_ns << ',' << t.mapping_start_ns << ','
       << t.mapping_end_ns << ',' << t.mappingNs() << '\n';
  }
  return os.str();
}

}  // namespace clb::sim
