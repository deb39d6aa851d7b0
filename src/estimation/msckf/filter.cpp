#include "clbench/estimation/msckf/filter.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include <Eigen/Dense>

#include "clbench/core/error.hpp"

namespace clb::estimation::msckf {
namespace {

using Mat15 = Eigen::Matrix<double, 15, 15>;
constexpr Eigen::Index kImuDim = 15;
constexpr Eigen::Index kCloneDim = 6;
// IMU error-state offsets
constexpr Eigen::Index kTheta = 0, kP = 3, kV = 6, kBg = 9, kBa = 12;

}  // namespace

bool ImuState::allFinite() const {
  return R_w_i.allFinite() && p_w.allFinite() && v_w.allFinite() && b_g.allFinite() &&
         b_a.allFinite();
}

void propagateMean(ImuState& s, TimeNs t_ns, const Vec3& gyro, const Vec3& accel, double gravity) {
  const double dt = toSeconds(t_ns - s.t_ns);
  if (dt <= 0.0) return;
  const Vec3 omega = gyro - s.b_g;
  const Vec3 a_w = s.R_w_i * expSO3(0.5 * omega * dt) * (accel - s.b_a) + Vec3(0.0, 0.0, -gravity);
  s.p_w += s.v_w * dt + 0.5 * a_w * dt * dt;
  s.v_w += a_w * dt;
  s.R_w_i = normalizeRotation(s.R_w_i * expSO3(omega * dt));
  s.t_ns = t_ns;
}

MsckfFilter::MsckfFilter(const MsckfParams& params, const ImuNoise& noise, const StereoRig& rig,
                         double focal_px)
    : params_(params),
      noise_(noise),
      rig_(rig),
      sigma_normalized_(params.pixel_sigma_px / focal_px) {
  CLB_CHECK(focal_px > 0.0, "the focal length must be positive");
}

void MsckfFilter::initialize(const ImuState& s) {
  x_ = s;
  fej_ = s;
  clones_.clear();
  tracks_.clear();
  Eigen::Matrix<double, 15, 1> sigma;
  sigma << params_.initial_sigma_tilt, params_.initial_sigma_tilt, params_.initial_sigma_yaw,
      Vec3::Constant(params_.initial_sigma_p), Vec3::Constant(params_.initial_sigma_v),
      Vec3::Constant(params_.initial_sigma_bg), Vec3::Constant(params_.initial_sigma_ba);
  P_ = sigma.array().square().matrix().asDiagonal();
}

void MsckfFilter::setImuCovariance(const Mat15& P) {
  CLB_CHECK(clones_.empty(), "the IMU covariance can only be set before the first clone");
  P_ = P;
}

bool MsckfFilter::healthy() const { return x_.allFinite() && P_.allFinite(); }

void MsckfFilter::propagate(TimeNs t_ns, const Vec3& gyro, const Vec3& accel) {
  const double dt = toSeconds(t_ns - x_.t_ns);
  if (dt <= 0.0) return;
  const Vec3 omega = gyro - x_.b_g;
  const Vec3 a = accel - x_.b_a;
  const Mat3 R_mid = x_.R_w_i * expSO3(0.5 * omega * dt);
  propagateMean(x_, t_ns, gyro, accel, noise_.gravity);
  const Vec3 g(0.0, 0.0, -noise_.gravity);
  const Mat3 Jr = rightJacobianSO3(omega * dt);

  // transition from first estimates (fej_ before, x_ after): keeps yaw and position unobservable
  Mat15 Phi = Mat15::Identity();
  Phi.block<3, 3>(kTheta, kBg) = -x_.R_w_i * Jr * dt;
  Phi.block<3, 3>(kV, kTheta) = -hat(x_.v_w - fej_.v_w - g * dt);
  Phi.block<3, 3>(kP, kTheta) = -hat(x_.p_w - fej_.p_w - fej_.v_w * dt - 0.5 * g * dt * dt);
  Phi.block<3, 3>(kP, kV) = Mat3::Identity() * dt;
  const Mat3 v_bg = R_mid * hat(a) * rightJacobianSO3(0.5 * omega * dt) * (0.5 * dt * dt);
  Phi.block<3, 3>(kV, kBg) = v_bg;
  Phi.block<3, 3>(kP, kBg) = 0.5 * dt * v_bg;
  Phi.block<3, 3>(kV, kBa) = -R_mid * dt;
  Phi.block<3, 3>(kP, kBa) = -0.5 * R_mid * dt * dt;
  fej_ = x_;

  // discrete noise: white gyro and accel (density^2 / dt per sample), bias walks (rw^2 dt)
  Eigen::Matrix<double, 15, 12> G = Eigen::Matrix<double, 15, 12>::Zero();
  G.block<3, 3>(kTheta, 0) = -x_.R_w_i * Jr * dt;
  G.block<3, 3>(kV, 3) = -R_mid * dt;
  G.block<3, 3>(kP, 3) = -0.5 * R_mid * dt * dt;
  G.block<3, 3>(kBg, 6).setIdentity();
  G.block<3, 3>(kBa, 9).setIdentity();
  Eigen::Matrix<double, 12, 1> q;
  const double ng = noise_.gyro_noise_density, na = noise_.accel_noise_density;
  const double wg = noise_.gyro_random_walk, wa = noise_.accel_random_walk;
  q << Vec3::Constant(ng * ng / dt), Vec3::Constant(na * na / dt), Vec3::Constant(wg * wg * dt),
      Vec3::Constant(wa * wa * dt);

  const Eigen::Index n = P_.rows();
  const Mat15 P_ii = P_.topLeftCorner<15, 15>();
  P_.topLeftCorner<15, 15>() = Phi * P_ii * Phi.transpose() + G * q.asDiagonal() * G.transpose();
  if (n > kImuDim) {
    const MatX P_ic = Phi * P_.topRightCorner(kImuDim, n - kImuDim);
    P_.topRightCorner(kImuDim, n - kImuDim) = P_ic;
    P_.bottomLeftCorner(n - kImuDim, kImuDim) = P_ic.transpose();
  }
  P_.topLeftCorner<15, 15>() =
      0.5 * (P_.topLeftCorner<15, 15>() + P_.topLeftCorner<15, 15>().transpose()).eval();
}

Eigen::Index MsckfFilter::cloneIndex(std::int64_t id) const {
  for (std::size_t k = 0; k < clones_.size(); ++k) {
    if (clones_[k].id == id) return static_cast<Eigen::Index>(k);
  }
  return -1;
}

UpdateStats MsckfFilter::addFrame(const std::vector<FeatureMeasurement>& features) {
  // clone the IMU pose: the new rows are the IMU's (dtheta, dp)
  const Eigen::Index n = P_.rows();
  MatX P(n + kCloneDim, n + kCloneDim);
  P.topLeftCorner(n, n) = P_;
  P.topRightCorner(n, kCloneDim) = P_.leftCols(kCloneDim);
  P.bottomLeftCorner(kCloneDim, n) = P_.topRows(kCloneDim);
  P.bottomRightCorner(kCloneDim, kCloneDim) = P_.topLeftCorner(kCloneDim, kCloneDim);
  P_ = std::move(P);
  const std::int64_t clone_id = next_clone_id_++;
  clones_.push_back(Clone{clone_id, {x_.R_w_i, x_.p_w}, {fej_.R_w_i, fej_.p_w}});

  std::set<std::int64_t> seen;
  for (const FeatureMeasurement& f : features) {
    if (!seen.insert(f.id).second) continue;  // one observation per feature and frame
    tracks_[f.id].push_back(StereoObservation{clone_id, f.left, f.right, f.has_right});
  }
  const auto usable = [&](const Track& t) {
    return static_cast<int>(t.size()) >= params_.min_track_length;
  };

  // candidates: tracks that ended, and (window full) the tracks reaching back to the oldest clone
  std::vector<Track> candidates;
  for (auto it = tracks_.begin(); it != tracks_.end();) {
    if (seen.count(it->first) == 0) {
      if (usable(it->second)) candidates.push_back(std::move(it->second));
      it = tracks_.erase(it);
    } else {
      ++it;
    }
  }
  const bool prune = static_cast<int>(clones_.size()) > params_.max_clones;
  std::vector<std::int64_t> pruned_ids;  // tracks of the oldest clone, in candidates' order
  const std::size_t ended_count = candidates.size();
  if (prune) {
    const std::int64_t oldest = clones_.front().id;
    for (auto& [id, t] : tracks_) {
      if (t.front().clone_id == oldest && usable(t)) {
        candidates.push_back(t);
        pruned_ids.push_back(id);
      }
    }
  }
  // the longest tracks first, up to the budget (stable: ties keep the id order)
  std::vector<std::size_t> order(candidates.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return candidates[a].size() > candidates[b].size();
  });
  order.resize(std::min(order.size(), static_cast<std::size_t>(params_.max_tracks_per_update)));
  std::vector<Track> used;
  for (const std::size_t k : order) {
    used.push_back(candidates[k]);
    // a used track of the oldest clone restarts from the next frame
    if (k >= ended_count) tracks_.erase(pruned_ids[k - ended_count]);
  }
  UpdateStats stats = update(used);
  stats.features = static_cast<int>(seen.size());
  for (const FeatureMeasurement& f : features) stats.stereo += f.has_right ? 1 : 0;
  if (prune) {
    // the remaining tracks lose their observation of the oldest clone
    const std::int64_t oldest = clones_.front().id;
    for (auto it = tracks_.begin(); it != tracks_.end();) {
      Track& t = it->second;
      if (t.front().clone_id == oldest) t.erase(t.begin());
      it = t.empty() ? tracks_.erase(it) : std::next(it);
    }
    removeOldestClone();
  }
  return stats;
}

bool MsckfFilter::trackConstraint(const Track& track, MatX& H, VecX& r, UpdateStats& stats) const {
  std::vector<ClonePose> poses;
  std::vector<Eigen::Index> index;
  Eigen::Index m = 0;
  for (const StereoObservation& o : track) {
    const Eigen::Index k = cloneIndex(o.clone_id);
    CLB_CHECK(k >= 0, "a track refers to a removed clone");
    poses.push_back(clones_[static_cast<std::size_t>(k)].pose);
    index.push_back(k);
    m += o.rows();
  }
  const TriangulationLimits limits{
      params_.triangulation_iterations, params_.min_depth_m, params_.max_depth_m,
      params_.max_reprojection_px * sigma_normalized_ / params_.pixel_sigma_px};
  const std::optional<Vec3> p_f = triangulate(poses, track, rig_, limits);
  if (!p_f || m <= 3) {
    ++stats.rejected_triangulation;
    return false;
  }
  // residuals at the current estimates, Jacobians at the clones' first estimates
  const Eigen::Index nc = static_cast<Eigen::Index>(track.size());
  MatX H_x = MatX::Zero(m, kCloneDim * nc);
  MatX H_f(m, 3);
  r.resize(m);
  Eigen::Index row = 0;
  for (Eigen::Index k = 0; k < nc; ++k) {
    const StereoObservation& o = track[static_cast<std::size_t>(k)];
    const Clone& c = clones_[static_cast<std::size_t>(index[static_cast<std::size_t>(k)])];
    const std::optional<VecX> z_hat = predictObservation(c.pose, rig_, *p_f, o.has_right);
    const std::optional<VecX> z_fej = predictObservation(c.fej, rig_, *p_f, o.has_right);
    if (!z_hat || !z_fej) {
      ++stats.rejected_triangulation;
      return false;
    }
    VecX z(o.rows());
    z.head<2>() = o.left;
    if (o.has_right) z.tail<2>() = o.right;
    r.segment(row, o.rows()) = z - *z_hat;
    observationJacobians(c.fej, rig_, *p_f, o.has_right,
                         H_x.block(row, kCloneDim * k, o.rows(), kCloneDim),
                         H_f.middleRows(row, o.rows()));
    row += o.rows();
  }
  // the residual covariance H_x P H_x^T from the block structure (each observation sees one
  // clone), projected with the same reflections as the rows
  MatX S;
  if (params_.chi2_gating) {
    S.resize(m, m);
    Eigen::Index ri = 0;
    for (Eigen::Index a = 0; a < nc; ++a) {
      const int rows_a = track[static_cast<std::size_t>(a)].rows();
      const Eigen::Index ca = kImuDim + kCloneDim * index[static_cast<std::size_t>(a)];
      const MatX HP =
          H_x.block(ri, kCloneDim * a, rows_a, kCloneDim) * P_.middleRows(ca, kCloneDim);
      Eigen::Index rj = 0;
      for (Eigen::Index b = 0; b < nc; ++b) {
        const int rows_b = track[static_cast<std::size_t>(b)].rows();
        const Eigen::Index cb = kImuDim + kCloneDim * index[static_cast<std::size_t>(b)];
        S.block(ri, rj, rows_a, rows_b) =
            HP.middleCols(cb, kCloneDim) *
            H_x.block(rj, kCloneDim * b, rows_b, kCloneDim).transpose();
        rj += rows_b;
      }
      ri += rows_a;
    }
  }
  projectOnFeatureNullspace(H_f, H_x, r, params_.chi2_gating ? &S : nullptr);
  if (params_.chi2_gating) {
    S.diagonal().array() += sigma_normalized_ * sigma_normalized_;
    const double gamma = r.dot(S.ldlt().solve(r));
    if (!(gamma <= chiSquareQuantile95(static_cast<int>(r.size())))) {
      ++stats.rejected_gating;
      return false;
    }
  }
  H = MatX::Zero(H_x.rows(), P_.rows() - kImuDim);
  for (Eigen::Index k = 0; k < nc; ++k) {
    H.middleCols(kCloneDim * index[static_cast<std::size_t>(k)], kCloneDim) +=
        H_x.middleCols(kCloneDim * k, kCloneDim);
  }
  return true;
}

UpdateStats MsckfFilter::update(const std::vector<Track>& tracks) {
  UpdateStats stats;
  const Eigen::Index n = P_.rows();
  std::vector<MatX> Hs;
  std::vector<VecX> rs;
  Eigen::Index rows = 0;
  for (const Track& t : tracks) {
    MatX H;
    VecX r;
    if (!trackConstraint(t, H, r, stats)) continue;
    rows += H.rows();
    Hs.push_back(std::move(H));
    rs.push_back(std::move(r));
    ++stats.tracks_used;
  }
  stats.rows = static_cast<int>(rows);
  if (rows == 0) return stats;
  // the residuals depend on the clones only: H = [0 H_c]
  const Eigen::Index nc = n - kImuDim;
  MatX H_c(rows, nc);
  VecX r(rows);
  Eigen::Index row = 0;
  for (std::size_t k = 0; k < Hs.size(); ++k) {
    H_c.middleRows(row, Hs[k].rows()) = Hs[k];
    r.segment(row, rs[k].size()) = rs[k];
    row += Hs[k].rows();
  }
  if (rows > nc) {
    // QR compression: H_c = Q1 T; the residual Q1^T r has the same white noise
    const Eigen::HouseholderQR<MatX> qr(H_c);
    r.applyOnTheLeft(qr.householderQ().adjoint());
    r = r.head(nc).eval();
    H_c = qr.matrixQR().topRows(nc).triangularView<Eigen::Upper>();
  }
  MatX H = MatX::Zero(H_c.rows(), n);
  H.rightCols(nc) = H_c;
  const double noise = sigma_normalized_ * sigma_normalized_;
  const MatX PHt = P_ * H.transpose();
  MatX S = H * PHt;
  S.diagonal().array() += noise;
  const MatX K = S.ldlt().solve(PHt.transpose()).transpose();
  applyCorrection(K * r);
  // Joseph form: stays symmetric positive definite
  MatX IKH = -K * H;
  IKH.diagonal().array() += 1.0;
  P_ = IKH * P_ * IKH.transpose() + noise * K * K.transpose();
  P_ = 0.5 * (P_ + P_.transpose()).eval();
  return stats;
}

void MsckfFilter::applyCorrection(const VecX& dx) {
  x_.R_w_i = normalizeRotation(expSO3(dx.segment<3>(kTheta)) * x_.R_w_i);
  x_.p_w += dx.segment<3>(kP);
  x_.v_w += dx.segment<3>(kV);
  x_.b_g += dx.segment<3>(kBg);
  x_.b_a += dx.segment<3>(kBa);
  for (std::size_t k = 0; k < clones_.size(); ++k) {
    const Eigen::Index o = kImuDim + kCloneDim * static_cast<Eigen::Index>(k);
    ClonePose& c = clones_[k].pose;
    c.R_w_i = normalizeRotation(expSO3(dx.segment<3>(o)) * c.R_w_i);
    c.p_w_i += dx.segment<3>(o + 3);
  }
}

void MsckfFilter::removeOldestClone() {
  const Eigen::Index n = P_.rows();
  const Eigen::Index keep = n - kImuDim - kCloneDim;  // clones after the oldest
  MatX P(n - kCloneDim, n - kCloneDim);
  P.topLeftCorner(kImuDim, kImuDim) = P_.topLeftCorner(kImuDim, kImuDim);
  P.topRightCorner(kImuDim, keep) = P_.topRightCorner(kImuDim, keep);
  P.bottomLeftCorner(keep, kImuDim) = P_.bottomLeftCorner(keep, kImuDim);
  P.bottomRightCorner(keep, keep) = P_.bottomRightCorner(keep, keep);
  P_ = std::move(P);
  clones_.pop_front();
}

}  // namespace clb::estimation::msckf
