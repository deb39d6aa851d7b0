#include "sim/schedule.hpp"

#include <algorithm>
#include <cstdio>

#include <opencv2/core/utility.hpp>

namespace clb::sim::internal {
namespace {

/// The estimator's own thread CPU time: the thread's, less what the frame's sensor spent
/// making its right image on demand (that is the simulator's work, not the design's).
class EstimatorCpuClock {
 public:
  explicit EstimatorCpuClock(const estimation::StereoFrame& frame) : frame_(frame) {}
  TimeNs now() const {
    return threadCpuTimeNs() - (frame_.images ? frame_.images->madeCpuNs() : 0);
  }

 private:
  const estimation::StereoFrame& frame_;
};

class CpuReadyMark final : public estimation::ReadyMark {
 public:
  explicit CpuReadyMark(const EstimatorCpuClock& clock) : clock_(clock) {}
  void ready() override {
    if (!marked_) ready_cpu_ns_ = clock_.now();
    marked_ = true;
  }
  bool marked() const { return marked_; }
  TimeNs readyCpuNs() const { return ready_cpu_ns_; }

 private:
  const EstimatorCpuClock& clock_;
  bool marked_ = false;
  TimeNs ready_cpu_ns_ = 0;
};

}  // namespace

std::string eventStamp(TimeNs t_ns) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6f", toSeconds(t_ns));
  return buf;
}

VisualPath::VisualPath(const LatencyParams& params, const RandomStreams& streams, Push push)
    : latency_(params, streams),
      pipeline_(params.frame_policy, params.queue_size),
      push_(std::move(push)) {
  // The measured latency is the calling thread's CPU time, so the estimator's OpenCV
  // calls must not farm work out to a thread pool: run them on this thread.
  cv::setNumThreads(0);
}

void VisualPath::capture(estimation::StereoFrame frame, TimeNs now) {
  pipeline_.capture(frame.index, now);
  waiting_[frame.index] = std::move(frame);
  // frames the policy dropped no longer wait
  std::erase_if(waiting_, [&](const auto& entry) {
    return pipeline_.timings()[static_cast<std::size_t>(entry.first)].dropped;
  });
  scheduleStart(now);
}

void VisualPath::start(estimation::Estimator& estimator, TimeNs now) {
  start_scheduled_ = false;
  const auto k = pipeline_.startNext(now);
  if (!k) {
    scheduleStart(now);
    return;
  }
  const estimation::StereoFrame frame = std::move(waiting_.at(*k));
  waiting_.erase(*k);
  const EstimatorCpuClock clock(frame);
  CpuReadyMark mark(clock);
  const TimeNs made0 = frame.images ? frame.images->madeCpuNs() : 0;
  const TimeNs cpu0 = clock.now();
  estimation::VisualResult result = estimator.processFrame(frame, mark);
  const TimeNs cpu1 = clock.now();
  if (frame.images) sensor_cpu_ns_ += frame.images->madeCpuNs() - made0;
  const ComputeSpans spans =
      latency_.spans(frame.t_ns, (mark.marked() ? mark.readyCpuNs() : cpu1) - cpu0, cpu1 - cpu0);
  const TimeNs deliver_ns = pipeline_.finish(spans, latency_.transportNs()).deliver_ns;
  in_flight_[*k] = std::move(result);
  push_(deliver_ns, Kind::kDelivery, *k);
  scheduleStart(now);
}

estimation::VisualResult VisualPath::takeDelivery(std::int64_t frame) {
  estimation::VisualResult result = std::move(in_flight_.at(frame));
  in_flight_.erase(frame);
  return result;
}

void VisualPath::scheduleStart(TimeNs now) {
  if (start_scheduled_ || !pipeline_.hasWaiting()) return;
  push_(std::max(now, pipeline_.freeAtNs()), Kind::kVisualStart, 0);
  start_scheduled_ = true;
}

}  // namespace clb::sim::internal
