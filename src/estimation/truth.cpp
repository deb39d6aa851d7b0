#include "clbench/estimation/truth.hpp"

#include <string>

#include "clbench/core/error.hpp"

namespace clb::estimation {

void TruthFeed::captureTruth(std::int64_t frame, TimeNs, const SE3& T_w_b) {
  at_capture_[frame] = T_w_b;
}

const TruthSource& TruthFeed::truth() const {
  CLB_CHECK(truth_ != nullptr, "an estimator that reads the truth ran without a truth source");
  return *truth_;
}

SE3 TruthFeed::takeCaptureTruth(std::int64_t frame) {
  const auto it = at_capture_.find(frame);
  CLB_CHECK(it != at_capture_.end(),
            "no true pose for frame " + std::to_string(frame) + ": it was not captured");
  const SE3 T_w_b = it->second;
  at_capture_.erase(at_capture_.begin(), std::next(it));
  return T_w_b;
}

TruthAware* truthChannel(Estimator& estimator) { return dynamic_cast<TruthAware*>(&estimator); }

bool readsTruth(const Estimator& estimator) {
  return dynamic_cast<const TruthAware*>(&estimator) != nullptr;
}

}  // namespace clb::estimation
