#include "clbench/estimation/msckf/msckf_estimator.hpp"

#include <algorithm>

#include "clbench/core/error.hpp"
#include "clbench/core/log.hpp"
#include "clbench/estimation/estimator_registry.hpp"
#include "clbench/estimation/klt/stereo_tracker.hpp"

namespace clb::estimation::msckf {
namespace {

StereoRig rigOf(const EstimatorContext& context) {
  const SE3 T_imu_b = context.T_b_imu.inverse();
  return StereoRig{T_imu_b * context.T_b_cl, T_imu_b * context.T_b_cr};
}

}  // namespace

MsckfEstimator::MsckfEstimator(const EstimatorContext& context, const MsckfParams& params,
                               FrontEnd front_end, bool uses_images)
    : front_end_(std::move(front_end)),
      uses_images_(uses_images),
      gravity_(context.gravity),
      T_b_imu_(context.T_b_imu),
      R_i_cl_(rigOf(context).T_i_cl.linear()),
      filter_(params, imuNoiseOf(context), rigOf(context), context.requireCamera().fx()),
      lost_after_ns_(fromSeconds(params.lost_after_s)) {}

void MsckfEstimator::initialize(const InitialState& s) {
  ImuState x;
  x.t_ns = s.t_ns;
  const SE3 T_w_i = s.T_w_b * T_b_imu_;
  x.R_w_i = T_w_i.linear();
  x.p_w = T_w_i.translation();
  x.v_w = s.v_w;
  x.b_g = s.gyro_bias;
  filter_.initialize(x);
  delivered_ = x;
  fast_ = x;
  slow_reading_ = last_reading_ =
      sensors::ImuSample{s.t_ns, Vec3::Zero(), Vec3(0.0, 0.0, gravity_)};
  imu_.clear();
  last_frame_R_w_i_.reset();
  last_accepted_ns_ = s.t_ns;
  status_ = EstimatorStatus::kTracking;
}

MsckfEstimator::~MsckfEstimator() {
  if (times_.frames == 0) return;
  const double n = static_cast<double>(times_.frames) * 1e6;
  log::info("msckf: mean CPU ms per frame: front end ",
            static_cast<double>(times_.front_end_ns) / n, ", filter ",
            static_cast<double>(times_.filter_ns) / n, "; ", times_.frames, " frames");
}

void MsckfEstimator::addImu(const sensors::ImuSample& m) {
  if (status_ == EstimatorStatus::kInitializing || m.t_ns <= last_reading_.t_ns) return;
  imu_.push_back(m);
  propagateMean(fast_, m.t_ns, m.gyro, m.accel, gravity_);
  last_reading_ = m;
}

VisualResult MsckfEstimator::processFrame(const StereoFrame& f, ReadyMark& mark) {
  VisualResult result{.frame = f.index, .capture_ns = f.t_ns, .status = status_};
  const bool running = status_ == EstimatorStatus::kTracking || status_ == EstimatorStatus::kLost;
  if (!running || f.t_ns < filter_.state().t_ns) return result;
  // the IMU up to the capture: whole samples, then the last reading over the remainder
  for (const sensors::ImuSample& m : imu_) {
    if (m.t_ns <= filter_.state().t_ns) continue;
    if (m.t_ns > f.t_ns) break;
    filter_.propagate(m.t_ns, m.gyro, m.accel);
    slow_reading_ = m;
  }
  filter_.propagate(f.t_ns, slow_reading_.gyro, slow_reading_.accel);

  const Mat3 R_w_i = filter_.state().R_w_i;
  const Mat3 R_iprev_icur =
      last_frame_R_w_i_ ? Mat3(last_frame_R_w_i_->transpose() * R_w_i) : Mat3::Identity();
  last_frame_R_w_i_ = R_w_i;
  const TimeNs cpu0 = threadCpuTimeNs();
  const std::vector<FeatureMeasurement> features =
      front_end_(f, R_i_cl_.transpose() * R_iprev_icur * R_i_cl_);
  const TimeNs cpu1 = threadCpuTimeNs();
  last_update_ = filter_.addFrame(features);
  mark.ready();
  times_.front_end_ns += cpu1 - cpu0;
  times_.filter_ns += threadCpuTimeNs() - cpu1;
  ++times_.frames;
  if (!filter_.healthy()) {
    status_ = result.status = EstimatorStatus::kDiverged;
    return result;
  }
  // lost while no visual update has been accepted for lost_after_s: the output is IMU dead
  // reckoning
  if (last_update_.tracks_used > 0) last_accepted_ns_ = f.t_ns;
  result.status = f.t_ns - last_accepted_ns_ > lost_after_ns_ ? EstimatorStatus::kLost
                                                              : EstimatorStatus::kTracking;
  log::debug("msckf: frame ", f.index, " t ", toSeconds(f.t_ns), " s: ", last_update_.features,
             " features (", last_update_.stereo, " stereo), ", last_update_.tracks_used,
             " tracks used, ", last_update_.rejected_triangulation, " not triangulated, ",
             last_update_.rejected_gating, " gated, status ", statusName(result.status));
  const ImuState& x = filter_.state();
  result.has_pose = true;
  result.T_w_b = x.T_w_i() * T_b_imu_.inverse();
  result.extra = x;
  return result;
}

void MsckfEstimator::deliver(const VisualResult& r) {
  if (r.status == EstimatorStatus::kDiverged) status_ = EstimatorStatus::kDiverged;
  const ImuState* x = std::any_cast<ImuState>(&r.extra);
  if (x == nullptr || !r.has_pose || !x->allFinite() || x->t_ns < delivered_.t_ns) return;
  if (status_ != EstimatorStatus::kDiverged) status_ = r.status;
  delivered_ = *x;
  fast_ = delivered_;
  for (const sensors::ImuSample& m : imu_) propagateMean(fast_, m.t_ns, m.gyro, m.accel, gravity_);
  trimImu();
}

void MsckfEstimator::trimImu() {
  const TimeNs keep_after = std::min(delivered_.t_ns, filter_.state().t_ns);
  while (!imu_.empty() && imu_.front().t_ns <= keep_after) imu_.pop_front();
}

std::optional<Estimate> MsckfEstimator::estimate(TimeNs t_ns) const {
  if (status_ != EstimatorStatus::kTracking && status_ != EstimatorStatus::kLost)
    return std::nullopt;
  ImuState x = fast_;
  propagateMean(x, t_ns, last_reading_.gyro, last_reading_.accel, gravity_);
  if (!x.allFinite()) return std::nullopt;
  // base_link's velocity: the IMU's plus the lever arm's
  const Vec3 omega_w = x.R_w_i * (last_reading_.gyro - x.b_g);
  const SE3 T_w_b = x.T_w_i() * T_b_imu_.inverse();
  const Vec3 v_b = x.v_w + omega_w.cross(T_w_b.translation() - x.p_w);
  return Estimate{t_ns, T_w_b, v_b};
}

std::unique_ptr<Estimator> makeMsckfEstimator(const EstimatorContext& context,
                                              const MsckfParams& params) {
  auto tracker = std::make_shared<klt::StereoKltTracker>(
      params.klt, context.requireCamera(), context.streams.stream("estimator.msckf.klt"));
  FrontEnd front_end = [tracker](const StereoFrame& f, const Mat3& R_cprev_ccur) {
    std::vector<FeatureMeasurement> out;
    if (!f.images) return out;
    const klt::TrackedFrame tracked =
        tracker->track(f.images->left(), f.images->right(), &R_cprev_ccur);
    out.reserve(tracked.features.size());
    for (const klt::FeatureObservation& o : tracked.features) {
      out.push_back({static_cast<std::int64_t>(o.id), tracker->normalized(o.left_px),
                     o.has_right ? tracker->normalized(o.right_px) : Vec2::Zero(), o.has_right});
    }
    return out;
  };
  return std::make_unique<MsckfEstimator>(context, params, std::move(front_end), true);
}

namespace {
const EstimatorRegistration kMsckf(
    "msckf",
    "the MSCKF design (Mourikis & Roumeliotis; stereo after Sun et al.), tightly "
    "coupled (docs/estimators/msckf.md)",
    makeMsckfEstimator);
}  // namespace

}  // namespace clb::estimation::msckf
