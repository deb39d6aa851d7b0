#include "clbench/estimation/fusion_filter.hpp"

#include "clbench/core/error.hpp"

namespace clb::estimation {

void FusionParams::visit(config::Visitor& v) {
  using config::positive;
  v.field("pose_sigma_p", pose_sigma_p,
          {.unit = "m", .doc = "position noise of a pose measurement", .rule = positive()});
  v.field("pose_sigma_q", pose_sigma_q,
          {.unit = "rad", .doc = "orientation noise of a pose measurement", .rule = positive()});
  v.field("initial_sigma_p", initial_sigma_p,
          {.unit = "m", .doc = "start position", .rule = positive()});
  v.field("initial_sigma_v", initial_sigma_v,
          {.unit = "m/s", .doc = "start velocity", .rule = positive()});
  v.field("initial_sigma_q", initial_sigma_q,
          {.unit = "rad", .doc = "start orientation", .rule = positive()});
  v.field("initial_sigma_bg", initial_sigma_bg,
          {.unit = "rad/s", .doc = "start gyro bias", .rule = positive()});
  v.field("initial_sigma_ba", initial_sigma_ba,
          {.unit = "m/s^2", .doc = "start accelerometer bias (mean zero)", .rule = positive()});
  config::Rule upToAnHour = positive();  // within the clock's range, far beyond any delay
  upToAnHour.max = 3600.0;
  v.field("history_s", history_s,
          {.unit = "s", .doc = "IMU history kept for delayed measurements", .rule = upToAnHour});
  v.field("delay_compensation", delay_compensation,
          {.doc = "apply a late pose at its capture stamp and replay the IMU to now (true), or as "
                  "if current (false: the cost of a stale pose)"});
}

FusionFilter::FusionFilter(const FusionParams& params) : params_(params) {}

void FusionFilter::initialize(TimeNs t_ns, const SE3& T_w_b, const Vec3& v_w, const Vec3& b_g) {
  FusionState s;
  s.t_ns = t_ns;
  s.b_g = b_g;
  s.p_w = T_w_b.translation();
  s.q_w_b = Quat(T_w_b.linear()).normalized();
  s.v_w = v_w;
  Eigen::Matrix<double, 15, 1> sigma;
  sigma << Vec3::Constant(params_.initial_sigma_p), Vec3::Constant(params_.initial_sigma_v),
      Vec3::Constant(params_.initial_sigma_q), Vec3::Constant(params_.initial_sigma_bg),
      Vec3::Constant(params_.initial_sigma_ba);
  s.P = sigma.array().square().matrix().asDiagonal();
  history_.assign(1, s);
  events_.clear();
  pending_.clear();
}

const FusionState& FusionFilter::state() const {
  CLB_CHECK(initialized(), "fusion filter used before initialize()");
  return history_.back();
}

void FusionFilter::propagate(FusionState& s, TimeNs t_ns, const Vec3& gyro,
                             const Vec3& accel) const {
  const double dt = toSeconds(t_ns - s.t_ns);
  if (dt <= 0.0) return;
  const Vec3 omega = gyro - s.b_g;
  const Vec3 a_b = accel - s.b_a;
  const Mat3 R = s.q_w_b.toRotationMatrix();
  const Mat3 dR = expSO3(omega * dt);
  // the specific force rotated at the interval's midpoint orientation
  const Mat3 R_mid = R * expSO3(0.5 * omega * dt);
  const Vec3 a_w = R_mid * a_b + Vec3(0.0, 0.0, -params_.imu.gravity);
  s.p_w += s.v_w * dt + 0.5 * a_w * dt * dt;
  s.v_w += a_w * dt;
  s.q_w_b = (s.q_w_b * Quat(dR)).normalized();
  s.t_ns = t_ns;

  Mat15 Phi = Mat15::Identity();
  const Mat3 Ra = R * hat(a_b);
  Phi.block<3, 3>(0, 3) = Mat3::Identity() * dt;
  Phi.block<3, 3>(0, 6) = -0.5 * Ra * dt * dt;
  Phi.block<3, 3>(0, 12) = -0.5 * R * dt * dt;
  Phi.block<3, 3>(3, 6) = -Ra * dt;
  Phi.block<3, 3>(3, 12) = -R * dt;
  Phi.block<3, 3>(6, 6) = dR.transpose();
  Phi.block<3, 3>(6, 9) = -rightJacobianSO3(omega * dt) * dt;
  Eigen::Matrix<double, 15, 1> q;
  const double na = params_.imu.accel_noise_density, ng = params_.imu.gyro_noise_density;
  const double wg = params_.imu.gyro_random_walk, wa = params_.imu.accel_random_walk;
  q << Vec3::Zero(), Vec3::Constant(na * na * dt), Vec3::Constant(ng * ng * dt),
      Vec3::Constant(wg * wg * dt), Vec3::Constant(wa * wa * dt);
  s.P = Phi * s.P * Phi.transpose();
  s.P.diagonal() += q;
}

void FusionFilter::update(FusionState& s, const SE3& T_w_b) const {
  Eigen::Matrix<double, 6, 1> r;
  r.head<3>() = T_w_b.translation() - s.p_w;
  r.tail<3>() = logSO3(s.q_w_b.toRotationMatrix().transpose() * T_w_b.linear());
  Eigen::Matrix<double, 6, 15> H = Eigen::Matrix<double, 6, 15>::Zero();
  H.block<3, 3>(0, 0).setIdentity();
  H.block<3, 3>(3, 6) = rightJacobianInvSO3(r.tail<3>());
  Eigen::Matrix<double, 6, 6> Rm = Eigen::Matrix<double, 6, 6>::Zero();
  Rm.diagonal() << Vec3::Constant(params_.pose_sigma_p * params_.pose_sigma_p),
      Vec3::Constant(params_.pose_sigma_q * params_.pose_sigma_q);
  applyUpdate<6>(s, r, H, Rm);
}

template <int N>
void FusionFilter::applyUpdate(FusionState& s, const Eigen::Matrix<double, N, 1>& r,
                               const Eigen::Matrix<double, N, 15>& H,
                               const Eigen::Matrix<double, N, N>& Rm) const {
  const Eigen::Matrix<double, N, N> S = H * s.P * H.transpose() + Rm;
  const Eigen::Matrix<double, 15, N> K =
      s.P * H.transpose() * S.ldlt().solve(Eigen::Matrix<double, N, N>::Identity());
  const Eigen::Matrix<double, 15, 1> dx = K * r;
  s.p_w += dx.segment<3>(0);
  s.v_w += dx.segment<3>(3);
  s.q_w_b = (s.q_w_b * Quat(expSO3(dx.segment<3>(6)))).normalized();
  s.b_g += dx.segment<3>(9);
  s.b_a += dx.segment<3>(12);
  // Joseph form keeps P symmetric and positive definite
  const Mat15 IKH = Mat15::Identity() - K * H;
  s.P = IKH * s.P * IKH.transpose() + K * Rm * K.transpose();
  s.P = 0.5 * (s.P + s.P.transpose());
}

void FusionFilter::addImu(TimeNs t_ns, const Vec3& gyro, const Vec3& accel) {
  CLB_CHECK(initialized(), "fusion filter used before initialize()");
  CLB_CHECK(t_ns > history_.back().t_ns, "IMU samples must move forward in time");
  FusionState s = history_.back();
  propagate(s, t_ns, gyro, accel);
  events_.push_back(Event{t_ns, Kind::kImu, gyro, accel, SE3::Identity()});
  history_.push_back(s);
  last_gyro_ = gyro;
  last_accel_ = accel;
  while (!pending_.empty() && pending_.front().t_ns <= t_ns) {
    insertMeasurement(pending_.front());
    pending_.pop_front();
  }
  trimHistory();
}

MeasurementOutcome FusionFilter::addPose(TimeNs stamp_ns, const SE3& T_w_b) {
  return addMeasurement(Event{stamp_ns, Kind::kPose, Vec3::Zero(), Vec3::Zero(), T_w_b});
}

void FusionFilter::applyWorldCorrection(const SE3& T_new_old) {
  const Mat3 R = T_new_old.linear();
  Mat15 G = Mat15::Identity();
  G.block<3, 3>(0, 0) = R;
  G.block<3, 3>(3, 3) = R;  // the attitude error is a body-frame (right) perturbation: unchanged
  for (FusionState& s : history_) {
    s.p_w = T_new_old * s.p_w;
    s.v_w = R * s.v_w;
    s.q_w_b = Quat(R * s.q_w_b.toRotationMatrix()).normalized();
    s.P = G * s.P * G.transpose();
  }
  for (std::deque<Event>* events : {&events_, &pending_}) {
    for (Event& e : *events) {
      if (e.kind == Kind::kPose) e.T_w_b = T_new_old * e.T_w_b;
    }
  }
}

MeasurementOutcome FusionFilter::addMeasurement(const Event& m) {
  CLB_CHECK(initialized(), "fusion filter used before initialize()");
  Event e = m;
  if (!params_.delay_compensation) e.t_ns = std::max(m.t_ns, history_.back().t_ns);
  if (e.t_ns < history_.front().t_ns) return MeasurementOutcome::kTooOld;
  if (e.t_ns > history_.back().t_ns) {
    auto it = pending_.begin();
    while (it != pending_.end() && it->t_ns <= e.t_ns) ++it;
    pending_.insert(it, e);
    return MeasurementOutcome::kPending;
  }
  return insertMeasurement(e);
}

MeasurementOutcome FusionFilter::insertMeasurement(const Event& m) {
  // insert after every event at or before its stamp, then replay from there
  const TimeNs t_ns = m.t_ns;
  std::size_t pos = events_.size();
  while (pos > 0 && events_[pos - 1].t_ns > t_ns) --pos;
  events_.insert(events_.begin() + static_cast<std::ptrdiff_t>(pos), m);
  history_.insert(history_.begin() + static_cast<std::ptrdiff_t>(pos + 1), FusionState{});
  for (std::size_t i = pos; i < events_.size(); ++i) {
    FusionState s = history_[i];
    const Event& e = events_[i];
    if (e.kind != Kind::kImu) {
      if (s.t_ns < e.t_ns) {
        // mid-interval: propagate with the reading of the IMU sample that spans the stamp
        std::size_t j = i + 1;
        while (j < events_.size() && events_[j].kind != Kind::kImu) ++j;
        CLB_CHECK(j < events_.size(), "no IMU sample spans the measurement stamp");
        propagate(s, e.t_ns, events_[j].gyro, events_[j].accel);
      }
      update(s, e.T_w_b);
    } else {
      propagate(s, e.t_ns, e.gyro, e.accel);
    }
    history_[i + 1] = s;
  }
  return MeasurementOutcome::kApplied;
}

FusionState FusionFilter::predict(TimeNs t_ns) const {
  FusionState s = state();
  propagate(s, t_ns, last_gyro_, last_accel_);
  return s;
}

FusionState FusionFilter::stateAt(TimeNs t_ns) const {
  if (t_ns >= state().t_ns) return predict(t_ns);
  if (t_ns <= history_.front().t_ns) return history_.front();
  // history_[i] follows events_[i - 1]; find the last state at or before t_ns
  std::size_t i = history_.size() - 1;
  while (i > 0 && history_[i].t_ns > t_ns) --i;
  FusionState s = history_[i];
  std::size_t j = i;  // events_[j] is the event after history_[i]
  while (j < events_.size() && events_[j].kind != Kind::kImu) ++j;
  if (j < events_.size()) propagate(s, t_ns, events_[j].gyro, events_[j].accel);
  return s;
}

void FusionFilter::trimHistory() {
  const TimeNs keep_from = history_.back().t_ns - fromSeconds(params_.history_s);
  while (events_.size() > 1 && history_[1].t_ns < keep_from) {
    events_.pop_front();
    history_.pop_front();
  }
}

}  // namespace clb::estimation
