#include "clbench/estimation/sliding_window/sliding_window.hpp"

#include <deque>

#include "clbench/core/error.hpp"
#include "clbench/estimation/estimator.hpp"
#include "clbench/estimation/estimator_registry.hpp"

namespace clb::estimation::sliding_window {

void SlidingWindowParams::visit(config::Visitor& v) {
  v.field("init_duration_s", init_duration_s,
          {.unit = "s",
           .doc = "static start averaged for gravity and gyro bias",
           .rule = config::inRange(0.05, 30.0)});
  v.field("max_speed_mps", max_speed_mps,
          {.unit = "m/s",
           .doc = "a faster optimized state counts as diverged",
           .rule = config::positive()});
  v.field("window", window, {.doc = "the sliding-window optimizer"});
  v.field("klt", klt, {.doc = "the stereo KLT front end"});
}

namespace {

bool finite(const NavState& s) {
  return s.p_w.allFinite() && s.v_w.allFinite() && s.q_w_i.coeffs().allFinite() &&
         s.b_a.allFinite() && s.b_g.allFinite();
}

class SlidingWindowEstimator final : public Estimator {
 public:
  SlidingWindowEstimator(const EstimatorContext& c, const SlidingWindowParams& params)
      : params_(params),
        gravity_(c.gravity),
        T_b_i_(c.T_b_imu),
        T_i_cl_(c.T_b_imu.inverse() * c.T_b_cl),
        window_(params_.window, imuNoiseOf(c), c.gravity, c.requireCamera().fx(), T_i_cl_,
                c.T_b_imu.inverse() * c.T_b_cr),
        tracker_(params_.klt, c.requireCamera(), c.streams.stream("estimator.sliding_window.klt")) {
  }

  bool usesImages() const override { return true; }
  StartMotion startMotion() const override { return StartMotion::kStatic; }

  void initialize(const InitialState& s) override {
    start_ = s;
    delivered_ = {};
    delivered_.t_ns = s.t_ns;
    delivered_.q_w_i = Quat((s.T_w_b * T_b_i_).linear());
    delivered_.p_w = (s.T_w_b * T_b_i_).translation();
    delivered_.v_w = s.v_w;
    fast_imu_.clear();
    status_ = EstimatorStatus::kInitializing;
  }

  void addImu(const sensors::ImuSample& m) override {
    if (m.t_ns <= start_.t_ns) return;
    window_.addImu(m.t_ns, m.gyro, m.accel);
    if (!window_.started()) init_imu_.push_back(m);
    fast_imu_.push_back(m);
    // without deliveries (initializing) fold the oldest samples into the output state
    while (fast_imu_.size() > kMaxFastSamples) {
      const sensors::ImuSample& old = fast_imu_.front();
      if (old.t_ns > delivered_.t_ns)
        propagate(delivered_, old.t_ns - delivered_.t_ns, old.gyro, old.accel, gravity_);
      fast_imu_.pop_front();
    }
  }

  VisualResult processFrame(const StereoFrame& f, ReadyMark& mark) override {
    VisualResult r{
        .frame = f.index, .capture_ns = f.t_ns, .status = EstimatorStatus::kInitializing};
    if (diverged_ || !f.images) {
      r.status = diverged_ ? EstimatorStatus::kDiverged : EstimatorStatus::kLost;
      return r;
    }
    if (!window_.started()) {
      // static start: track (rotation identity) until enough IMU is averaged
      const Mat3 I = Mat3::Identity();
      const bool first = !tracked_once_;
      tracked_once_ = true;
      if (toSeconds(f.t_ns - start_.t_ns) < params_.init_duration_s || init_imu_.empty()) {
        tracker_.track(f.images->left(), f.images->right(), first ? nullptr : &I);
        return r;
      }
      startWindow(f.t_ns);
    }
    const Mat3 dR_i = window_.beginFrame(f.t_ns);
    const Mat3 R_cprev_ccur = T_i_cl_.linear().transpose() * dR_i * T_i_cl_.linear();
    const klt::TrackedFrame tf = tracker_.track(f.images->left(), f.images->right(),
                                                tracked_once_ ? &R_cprev_ccur : nullptr);
    tracked_once_ = true;
    std::vector<WindowObservation> obs;
    obs.reserve(tf.features.size());
    for (const klt::FeatureObservation& o : tf.features) {
      obs.push_back({o.id, tracker_.normalized(o.left_px),
                     o.has_right ? tracker_.normalized(o.right_px) : Vec2::Zero(), o.has_right});
    }
    const NavState s = window_.optimize(obs);
    if (!finite(s) || s.v_w.norm() > params_.max_speed_mps) {
      diverged_ = true;
      r.status = EstimatorStatus::kDiverged;
      return r;
    }
    mark.ready();
    window_.slide();
    r.has_pose = true;
    r.T_w_b = makeSE3(s.q_w_i, s.p_w) * T_b_i_.inverse();
    r.status = EstimatorStatus::kTracking;
    r.extra = s;
    return r;
  }

  void deliver(const VisualResult& r) override {
    if (r.status == EstimatorStatus::kDiverged) status_ = EstimatorStatus::kDiverged;
    if (status_ == EstimatorStatus::kDiverged || !r.has_pose) return;
    const NavState* s = std::any_cast<NavState>(&r.extra);
    CLB_CHECK(s != nullptr, "sliding_window: a result without its state");
    if (s->t_ns < delivered_.t_ns) return;
    delivered_ = *s;
    while (!fast_imu_.empty() && fast_imu_.front().t_ns <= delivered_.t_ns) fast_imu_.pop_front();
    status_ = EstimatorStatus::kTracking;
  }

  std::optional<Estimate> estimate(TimeNs t_ns) const override {
    if (status_ == EstimatorStatus::kDiverged) return std::nullopt;
    NavState s = delivered_;
    const sensors::ImuSample* last = nullptr;
    for (const sensors::ImuSample& m : fast_imu_) {
      if (s.t_ns >= t_ns) break;
      const TimeNs end = std::min(m.t_ns, t_ns);
      if (end > s.t_ns) propagate(s, end - s.t_ns, m.gyro, m.accel, gravity_);
      last = &m;
    }
    if (s.t_ns < t_ns && last != nullptr)
      propagate(s, t_ns - s.t_ns, last->gyro, last->accel, gravity_);
    if (!finite(s)) return std::nullopt;
    const SE3 T_w_i = makeSE3(s.q_w_i, s.p_w);
    const Vec3 omega_i = last != nullptr ? Vec3(last->gyro - s.b_g) : Vec3::Zero();
    const Vec3 t_i_b = T_b_i_.inverse().translation();
    return Estimate{t_ns, T_w_i * T_b_i_.inverse(), s.v_w + s.q_w_i * omega_i.cross(t_i_b)};
  }

  EstimatorStatus status() const override { return status_; }

 private:
  static constexpr std::size_t kMaxFastSamples = 2000;

  /// Static start: roll and pitch from the accelerometer mean (yaw and position as given),
  /// the gyro bias from the gyro mean, zero velocity and accelerometer bias.
  void startWindow(TimeNs t_ns) {
    Vec3 a = Vec3::Zero(), w = Vec3::Zero();
    int n = 0;
    for (const sensors::ImuSample& m : init_imu_) {
      if (m.t_ns > t_ns) break;
      a += m.accel;
      w += m.gyro;
      ++n;
    }
    a /= std::max(n, 1);
    w /= std::max(n, 1);
    const SE3 T_w_i = start_.T_w_b * T_b_i_;
    const Quat given(T_w_i.linear());
    // the smallest rotation taking the measured up (the specific force at rest) to +z
    const Quat tilt = Quat::FromTwoVectors(given * a, Vec3::UnitZ());
    NavState s;
    s.t_ns = t_ns;
    s.q_w_i = (tilt * given).normalized();
    s.p_w = T_w_i.translation();
    s.v_w = Vec3::Zero();
    s.b_g = w;
    window_.start(s);
    init_imu_.clear();
  }

  SlidingWindowParams params_;
  double gravity_;
  SE3 T_b_i_, T_i_cl_;
  SlidingWindow window_;
  klt::StereoKltTracker tracker_;
  InitialState start_;
  std::vector<sensors::ImuSample> init_imu_;
  bool tracked_once_ = false;
  bool diverged_ = false;
  // the fast path: the delivered state and the samples since
  NavState delivered_;
  std::deque<sensors::ImuSample> fast_imu_;
  EstimatorStatus status_ = EstimatorStatus::kInitializing;
};

}  // namespace

std::unique_ptr<Estimator> makeSlidingWindowEstimator(const EstimatorContext& context,
                                                      const SlidingWindowParams& params) {
  return std::make_unique<SlidingWindowEstimator>(context, params);
}

namespace {
const EstimatorRegistration kSlidingWindow(
    "sliding_window",
    "the VINS-Mono / VINS-Fusion design, a tightly coupled sliding-window "
    "optimization (docs/estimators/sliding_window.md)",
    makeSlidingWindowEstimator);
}  // namespace

}  // namespace clb::estimation::sliding_window
