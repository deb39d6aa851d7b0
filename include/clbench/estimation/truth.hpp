#pragma once
/// \file The truth's own channel, for the estimators that need it: the baselines `truth`,
/// `delayed_truth` and `synthetic`, or a user's oracle.
///
/// No input of the estimator interface (estimator.hpp) carries the truth, so a design
/// estimator cannot read it by accident. An estimator that needs it says so by type: it
/// also derives from `TruthAware`, and the scheduler feeds it. A recording without ground
/// truth refuses such an estimator before the run.
#include <cstdint>
#include <map>

#include "clbench/core/geometry.hpp"
#include "clbench/core/time.hpp"
#include "clbench/estimation/estimator.hpp"

namespace clb::estimation {

/// The true state of base_link at the current simulated instant.
class TruthSource {
 public:
  virtual ~TruthSource() = default;
  /// T_w_b and v_w of base_link at `t_ns`, which must be the current simulated time.
  virtual SE3 poseNow(TimeNs t_ns) const = 0;
  virtual Vec3 velocityNow(TimeNs t_ns) const = 0;
};

/// The channel of an estimator that reads the truth, fed by the scheduler.
class TruthAware {
 public:
  virtual ~TruthAware() = default;
  /// Before `Estimator::initialize`: the run's truth, valid until the run ends.
  virtual void setTruth(const TruthSource& truth) = 0;
  /// At the capture of frame `frame` (stamp `t_ns`), before the frame enters the visual
  /// path: the true base_link pose at capture (processFrame may run later).
  virtual void captureTruth(std::int64_t frame, TimeNs t_ns, const SE3& T_w_b) = 0;
};

/// The usual way to be TruthAware: keeps the truth source and each captured frame's true
/// pose until that frame is processed.
class TruthFeed : public TruthAware {
 public:
  void setTruth(const TruthSource& truth) override { truth_ = &truth; }
  void captureTruth(std::int64_t frame, TimeNs t_ns, const SE3& T_w_b) override;

 protected:
  /// The run's truth; throws when the scheduler has not set it.
  const TruthSource& truth() const;
  /// The true base_link pose at the capture of `frame`; forgets it and the poses of every
  /// earlier frame (frames the visual path dropped are never asked for). Throws when
  /// `frame` was not captured or was already taken.
  SE3 takeCaptureTruth(std::int64_t frame);

 private:
  const TruthSource* truth_ = nullptr;
  std::map<std::int64_t, SE3> at_capture_;
};

/// The truth channel of `estimator`, or null when it reads no truth.
TruthAware* truthChannel(Estimator& estimator);
/// True when `estimator` reads the truth (it cannot run on a recording without it).
bool readsTruth(const Estimator& estimator);

}  // namespace clb::estimation
