#include "sim/schedule.hpp"

#include <cstdio>

namespace clb::sim::internal {
namespace {

class CpuReadyMark final : public estimation::ReadyMark {
 public:
  void ready() override {
    if (!marked_) ready_cpu_ns_ = threadCpuTimeNs();
    marked_ = true;
  }
  bool marked() const { return marked_; }
  TimeNs readyCpuNs() const { return ready_cpu_ns_; }

 private:
  bool marked_ = false;
  TimeNs ready_cpu_ns_ = 0;
};

}  // namespace

std::string eventStamp(TimeNs t_ns) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6f", toSeconds(t_ns));
  return buf;
}

ProcessedFrame processOnVisualPath(estimation::Estimator& estimator,
                                   const estimation::StereoFrame& frame, LatencyModel& latency,
                                   VisualPipeline& pipeline) {
  CpuReadyMark mark;
  const TimeNs cpu0 = threadCpuTimeNs();
  ProcessedFrame out{.result = estimator.processFrame(frame, mark), .deliver_ns = 0};
  const TimeNs cpu1 = threadCpuTimeNs();
  const ComputeSpans spans =
      latency.spans(frame.t_ns, (mark.marked() ? mark.readyCpuNs() : cpu1) - cpu0, cpu1 - cpu0);
  out.deliver_ns = pipeline.finish(spans, latency.transportNs()).deliver_ns;
  return out;
}

}  // namespace clb::sim::internal
