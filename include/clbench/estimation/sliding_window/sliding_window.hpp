#pragma once
/// \file The `sliding_window` estimator: our implementation of the tightly coupled,
/// optimization-based stereo-inertial design of VINS-Mono / VINS-Fusion (Qin et al.), not
/// that program. Front end: the shared stereo KLT tracker (clb::estimation::klt); back
/// end: clb::estimation::sliding_window::SlidingWindow. Start: static, at the given pose
/// (roll and pitch from the accelerometer mean, gyro bias from the gyro mean). Output: the
/// latest delivered optimized state propagated with the IMU samples received since.
/// No loop closure. See docs/estimators/sliding_window.md.
#include <memory>

#include "clbench/config/visitor.hpp"
#include "clbench/estimation/klt/stereo_tracker.hpp"
#include "clbench/estimation/sliding_window/window.hpp"

namespace clb::estimation {
struct EstimatorContext;
class Estimator;
}  // namespace clb::estimation

namespace clb::estimation::sliding_window {

struct SlidingWindowParams {
  double init_duration_s = 1.0;
  double max_speed_mps = 5.0;
  WindowParams window;
  klt::KltParams klt;

  void visit(config::Visitor& v);
};

std::unique_ptr<Estimator> makeSlidingWindowEstimator(const EstimatorContext& context,
                                                      const SlidingWindowParams& params);

}  // namespace clb::estimation::sliding_window
