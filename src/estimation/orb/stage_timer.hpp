#pragma once
// Internal to the orb sources: the timer that adds a scope's thread CPU time to a
// StageTimes field (timing logs only; never affects results).
#include "clbench/core/time.hpp"

namespace clb::estimation::orb {

/// Thread CPU time in ms.
inline double cpuMs() { return static_cast<double>(threadCpuTimeNs()) * 1e-6; }

/// Adds the thread CPU time of its lifetime to `sink` (ms).
class StageTimer {
 public:
  explicit StageTimer(double& sink) : sink_(sink), start_(cpuMs()) {}
  ~StageTimer() { sink_ += cpuMs() - start_; }
  StageTimer(const StageTimer&) = delete;
  StageTimer& operator=(const StageTimer&) = delete;

 private:
  double& sink_;
  double start_;
};

}  // namespace clb::estimation::orb
