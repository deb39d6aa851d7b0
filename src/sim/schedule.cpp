#include "sim/schedule.hpp"

#include <algorithm>
#include <cstdio>

#include <opencv2/core/utility.hpp>

#include "clbench/core/error.hpp"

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

/// The ready mark's CPU time, and the mapping resource's state at the call's start and the
/// job the call hands over.
class CpuReadyMark final : public estimation::ReadyMark {
 public:
  CpuReadyMark(const EstimatorCpuClock& clock, bool mapping_busy)
      : clock_(clock), mapping_busy_(mapping_busy) {}
  void ready() override {
    if (!marked_) ready_cpu_ns_ = clock_.now();
    marked_ = true;
  }
  bool mappingBusy() const override { return mapping_busy_; }
  void startMapping(std::unique_ptr<estimation::MappingJob> job) override {
    CLB_CHECK(job != nullptr, "a null mapping job");
    CLB_CHECK(job_ == nullptr, "a second mapping job in one processFrame call");
    job_ = std::move(job);
  }
  bool marked() const { return marked_; }
  TimeNs readyCpuNs() const { return ready_cpu_ns_; }
  std::unique_ptr<estimation::MappingJob> takeJob() { return std::move(job_); }

 private:
  const EstimatorCpuClock& clock_;
  bool mapping_busy_;
  bool marked_ = false;
  TimeNs ready_cpu_ns_ = 0;
  std::unique_ptr<estimation::MappingJob> job_;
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
  CpuReadyMark mark(clock, mapping_running_.has_value() || !mapping_waiting_.empty());
  const TimeNs made0 = frame.images ? frame.images->madeCpuNs() : 0;
  const TimeNs cpu0 = clock.now();
  estimation::VisualResult result = estimator.processFrame(frame, mark);
  const TimeNs cpu1 = clock.now();
  if (frame.images) sensor_cpu_ns_ += frame.images->madeCpuNs() - made0;
  const ComputeSpans spans =
      latency_.spans(frame.t_ns, (mark.marked() ? mark.readyCpuNs() : cpu1) - cpu0, cpu1 - cpu0);
  const FrameTiming timing = pipeline_.finish(spans, latency_.transportNs());
  in_flight_[*k] = std::move(result);
  push_(timing.deliver_ns, Kind::kDelivery, *k);
  scheduleStart(now);
  if (std::unique_ptr<estimation::MappingJob> job = mark.takeJob()) {
    mapping_waiting_.push_back(MappingWork{
        .frame = *k, .capture_ns = frame.t_ns, .handed_ns = timing.free_ns, .job = std::move(job)});
    scheduleMappingStart(now);
  }
}

void VisualPath::startMapping(TimeNs now) {
  mapping_start_scheduled_ = false;
  CLB_CHECK(
      !mapping_running_ && !mapping_waiting_.empty() && now >= mapping_waiting_.front().handed_ns,
      "a mapping start without a job to start");
  mapping_running_ = std::move(mapping_waiting_.front());
  mapping_waiting_.pop_front();
  const TimeNs cpu0 = threadCpuTimeNs();
  mapping_running_->job->run();
  const TimeNs span = latency_.mappingSpan(mapping_running_->capture_ns, threadCpuTimeNs() - cpu0);
  pipeline_.mappingStarted(mapping_running_->frame, now, span);
  push_(now + span, Kind::kMappingCommit, mapping_running_->frame);
}

void VisualPath::commitMapping(TimeNs now) {
  CLB_CHECK(mapping_running_.has_value(), "a mapping commit without a running job");
  mapping_running_->job->commit();
  mapping_running_.reset();
  scheduleMappingStart(now);
}

estimation::VisualResult VisualPath::takeDelivery(std::int64_t frame) {
  estimation::VisualResult result = std::move(in_flight_.at(frame));
  in_flight_.erase(frame);
  return result;
}

void VisualPath::scheduleMappingStart(TimeNs now) {
  if (mapping_start_scheduled_ || mapping_running_ || mapping_waiting_.empty()) return;
  push_(std::max(now, mapping_waiting_.front().handed_ns), Kind::kMappingStart,
        mapping_waiting_.front().frame);
  mapping_start_scheduled_ = true;
}

void VisualPath::scheduleStart(TimeNs now) {
  if (start_scheduled_ || !pipeline_.hasWaiting()) return;
  push_(std::max(now, pipeline_.freeAtNs()), Kind::kVisualStart, 0);
  start_scheduled_ = true;
}

}  // namespace clb::sim::internal
