#include "clbench/estimation/direct/odometry.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <Eigen/Eigenvalues>

#include "clbench/core/error.hpp"

namespace clb::estimation::direct {

namespace {
constexpr double kMinDepth = 0.1;  // m, nearer points are not projected
constexpr int kImageBorder = 8;    // px kept clear at level 0
// (px/m)^2, least curvature of a point's reprojection error along its weakest direction
// for it to be refined: 100 means one pixel moves it by 10 cm at most
constexpr double kMinStructureEigenvalue = 100.0;

StereoOptions stereoOptions(const DirectParams& p) {
  return {.cell_px = p.grid_cell_px,
          .min_corner_score = p.min_corner_score,
          .min_zncc = p.stereo_min_zncc,
          .min_disparity_px = p.stereo_min_disparity_px,
          .max_disparity_px = p.stereo_max_disparity_px};
}

double median(std::vector<double>& v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

/// `T` with its rotation projected back onto SO(3). SE3 is Eigen's Isometry3d, whose
/// inverse() transposes the linear part: a rotation that rounding has scaled by s is
/// inverted as s R^T instead of R^T / s, so the scale error compounds through every
/// inverse-and-compose. The tracker chains its poses (prior, sparse alignment, pose
/// refinement, the next frame's reference) with several inverses per frame, which made
/// the error about three times larger each frame until the pose ran away along the optical
/// axis; every pose it produces or takes in goes through here.
SE3 orthonormalized(const SE3& T) { return makeSE3(Quat(T.linear()), T.translation()); }

/// Tukey's biweight for a residual of norm `r` with threshold `c`.
double tukey(double r, double c) {
  if (r >= c) return 0.0;
  const double t = 1.0 - (r / c) * (r / c);
  return t * t;
}
}  // namespace

DirectOdometry::DirectOdometry(const DirectParams& params, const sensors::CameraParams& camera)
    : params_(params), camera_(camera), aligner_(camera), detector_(camera, stereoOptions(params)) {
  const std::size_t n = static_cast<std::size_t>(detector_.gridCols() * detector_.gridRows());
  cells_.resize(n);
  // a fixed scrambled order of the cells, so a capped feature count still covers the image
  cell_order_.resize(n);
  std::size_t stride = 7;
  while (std::gcd(stride, n) != 1) ++stride;
  for (std::size_t i = 0; i < n; ++i) cell_order_[i] = static_cast<int>((i * stride) % n);
}

MapStats DirectOdometry::stats() const {
  return {keyframes_.size(), points_.size(), seeds_.size(), restarts_};
}

Vec2 DirectOdometry::project(const Vec3& p_c) const {
  return Vec2(camera_.fx() * p_c.x() / p_c.z() + camera_.cx(),
              camera_.fy() * p_c.y() / p_c.z() + camera_.cy());
}

int DirectOdometry::cellOf(const Vec2& px) const {
  const int c =
      std::clamp(static_cast<int>(px.x()) / params_.grid_cell_px, 0, detector_.gridCols() - 1);
  const int r =
      std::clamp(static_cast<int>(px.y()) / params_.grid_cell_px, 0, detector_.gridRows() - 1);
  return r * detector_.gridCols() + c;
}

const DirectOdometry::Keyframe* DirectOdometry::findKeyframe(std::int64_t id) const {
  const auto it = std::lower_bound(keyframes_.begin(), keyframes_.end(), id,
                                   [](const Keyframe& k, std::int64_t i) { return k.id < i; });
  return it != keyframes_.end() && it->id == id ? &*it : nullptr;
}

TrackResult DirectOdometry::track(const sensors::StereoCapture& images, const SE3& T_w_c_prior_in) {
  CLB_CHECK(!pending_, "DirectOdometry::finishFrame was not called after the last tracked frame");
  const SE3 T_w_c_prior = orthonormalized(T_w_c_prior_in);
  ++frame_;
  buildPyramid(images.left(), params_.pyramid_levels, cur_);
  if (!initialized_) {
    startMap(images, T_w_c_prior);
    return {.tracking = true,
            .T_w_c = T_w_c_prior,
            .features = static_cast<int>(last_features_.size())};
  }
  // ---- sparse image alignment against the last frame, or the last keyframe while lost
  const Keyframe& kf = keyframes_.back();
  const Pyramid& ref = have_last_ ? last_ : kf.pyramid;
  const SE3 T_w_ref = have_last_ ? last_T_w_c_ : kf.T_w_c;
  const std::vector<Feature>& ref_features = have_last_ ? last_features_ : kf.features;
  const SE3 T_ref_w = T_w_ref.inverse();
  align_points_.clear();
  const std::size_t step = std::max<std::size_t>(
      1, ref_features.size() / static_cast<std::size_t>(params_.align_max_points) + 1);
  for (std::size_t i = 0; i < ref_features.size(); i += step) {
    const auto it = points_.find(ref_features[i].point);
    if (it != points_.end())
      align_points_.push_back({ref_features[i].px, T_ref_w * it->second.p_w});
  }
  SE3 T_cur_ref = T_w_c_prior.inverse() * T_w_ref;
  const AlignmentResult aligned =
      aligner_.align(ref, cur_, align_points_,
                     {.max_level = params_.align_max_level,
                      .min_level = params_.align_min_level,
                      .iterations = params_.align_iterations,
                      .huber_k = params_.align_huber_k,
                      .has_prior = true,
                      .prior_T_cur_ref = T_cur_ref,
                      .prior_sigma_p = params_.prior_sigma_p,
                      .prior_sigma_q = degToRad(params_.prior_sigma_q_deg)},
                     T_cur_ref);
  SE3 T_w_c = orthonormalized(T_w_ref * T_cur_ref.inverse());
  if (!aligned.converged || !T_w_c.matrix().allFinite()) return lostFrame();
  // ---- feature alignment, pose and structure refinement
  alignFeatures(T_w_c);
  if (static_cast<int>(cur_features_.size()) < params_.min_tracked) return lostFrame();
  refinePose(T_w_c_prior, T_w_c);
  if (static_cast<int>(cur_features_.size()) < params_.min_tracked || !T_w_c.matrix().allFinite()) {
    return lostFrame();
  }
  pending_ = true;
  pending_T_w_c_ = T_w_c;
  return {.tracking = true, .T_w_c = T_w_c, .features = static_cast<int>(cur_features_.size())};
}

bool DirectOdometry::finishFrame(const sensors::StereoCapture& images) {
  if (!pending_) return false;
  pending_ = false;
  const SE3& T_w_c = pending_T_w_c_;
  refineStructure(T_w_c);
  updateSeeds(T_w_c);
  const bool keyframe = needKeyframe(T_w_c);
  if (keyframe) addKeyframe(images, T_w_c);
  std::swap(last_, cur_);
  last_features_.swap(cur_features_);
  last_T_w_c_ = T_w_c;
  have_last_ = true;
  lost_frames_ = 0;
  return keyframe;
}

TrackResult DirectOdometry::lostFrame() {
  have_last_ = false;
  if (++lost_frames_ > params_.relocalize_frames) {
    // relocalization against the last keyframe failed for too long: a new map at the prior
    initialized_ = false;
    ++restarts_;
    lost_frames_ = 0;
  }
  return {};
}

void DirectOdometry::startMap(const sensors::StereoCapture& images, const SE3& T_w_c) {
  points_.clear();
  keyframes_.clear();
  seeds_.clear();
  cur_features_.clear();
  addKeyframe(images, T_w_c);
  std::swap(last_, cur_);
  last_features_.swap(cur_features_);
  last_T_w_c_ = T_w_c;
  have_last_ = true;
  initialized_ = true;
  lost_frames_ = 0;
}

void DirectOdometry::alignFeatures(const SE3& T_w_c) {
  const SE3 T_c_w = T_w_c.inverse();
  const Vec3 center = T_w_c.translation();
  for (auto& c : cells_) c.clear();
  for (const auto& [id, pt] : points_) {
    const Vec3 p_c = T_c_w * pt.p_w;
    if (p_c.z() < kMinDepth) continue;
    const Vec2 px = project(p_c);
    if (px.x() < kImageBorder || px.y() < kImageBorder || px.x() >= camera_.width - kImageBorder ||
        px.y() >= camera_.height - kImageBorder) {
      continue;
    }
    cells_[static_cast<std::size_t>(cellOf(px))].push_back(id);
  }
  cur_features_.clear();
  doomed_.clear();
  BorderedPatch patch;
  for (const int cell : cell_order_) {
    if (static_cast<int>(cur_features_.size()) >= params_.max_features) break;
    std::vector<std::int64_t>& candidates = cells_[static_cast<std::size_t>(cell)];
    // the best observed points first
    std::sort(candidates.begin(), candidates.end(), [&](std::int64_t a, std::int64_t b) {
      const MapPoint &pa = points_.at(a), &pb = points_.at(b);
      if (pa.obs.size() != pb.obs.size()) return pa.obs.size() > pb.obs.size();
      return a < b;
    });
    int tried = 0;
    for (const std::int64_t id : candidates) {
      if (tried++ >= params_.candidates_per_cell) break;
      MapPoint& pt = points_.at(id);
      // the observation whose viewing direction is closest to the current one
      const Vec3 view = (pt.p_w - center).normalized();
      const Keyframe* ref = nullptr;
      Vec2 px_ref;
      double best_cos = -2.0;
      for (const Observation& o : pt.obs) {
        const Keyframe* k = findKeyframe(o.keyframe);
        if (k == nullptr) continue;
        const double c = view.dot((pt.p_w - k->T_w_c.translation()).normalized());
        if (c > best_cos) {
          best_cos = c;
          ref = k;
          px_ref = o.px;
        }
      }
      bool ok = false;
      Vec2 px = project(T_c_w * pt.p_w);
      if (ref != nullptr && best_cos > 0.5) {
        const SE3 T_cur_ref = T_c_w * ref->T_w_c;
        const double depth_ref = (ref->T_w_c.inverse() * pt.p_w).z();
        const Mat2 A = affineWarp(camera_, px_ref, depth_ref, T_cur_ref);
        const int level = searchLevel(A, cur_.size());
        if (depth_ref > kMinDepth && warpPatch(ref->pyramid.levels[0], px_ref, A, level, patch)) {
          const double s = static_cast<double>(1 << level);
          Vec2 px_level = px / s;
          if (align2D(cur_.levels[static_cast<std::size_t>(level)], patch,
                      params_.feature_iterations, px_level)) {
            const Vec2 refined = px_level * s;
            ok = (refined - px).norm() < params_.feature_max_shift_px;
            px = refined;
          }
        }
      }
      if (ok) {
        ++pt.successes;
        cur_features_.push_back({px, id});
        break;
      }
      if (++pt.failures > params_.max_point_failures && pt.failures > pt.successes)
        doomed_.push_back(id);
    }
  }
  for (const std::int64_t id : doomed_) points_.erase(id);
}

void DirectOdometry::refinePose(const SE3& T_w_c_prior, SE3& T_w_c) {
  SE3 T_c_w = T_w_c.inverse();
  const SE3 T_c_w_prior = T_w_c_prior.inverse();
  // the motion prior's information, in the units of squared pixel residuals
  Vec6 prior_info;
  prior_info << Vec3::Constant(1.0 / (params_.prior_sigma_p * params_.prior_sigma_p)),
      Vec3::Constant(1.0 / std::pow(degToRad(params_.prior_sigma_q_deg), 2));
  for (int it = 0; it < params_.pose_iterations; ++it) {
    errors_.clear();
    for (const Feature& f : cur_features_) {
      const Vec3 p_c = T_c_w * points_.at(f.point).p_w;
      errors_.push_back(p_c.z() > kMinDepth ? (f.px - project(p_c)).norm() : 1e3);
    }
    const double sigma = std::max(1.4826 * median(errors_), 0.5);
    const double c = 4.685 * sigma;
    Mat6 H = Mat6::Zero();
    Vec6 b = Vec6::Zero();
    for (const Feature& f : cur_features_) {
      const Vec3 p_c = T_c_w * points_.at(f.point).p_w;
      if (p_c.z() <= kMinDepth) continue;
      const Vec2 e = f.px - project(p_c);
      const double w = tukey(e.norm(), c);
      if (w <= 0.0) continue;
      const Mat26 J = projectionJacobian(p_c, camera_.fx(), camera_.fy());
      H.noalias() += w * J.transpose() * J;
      b.noalias() += w * J.transpose() * e;
    }
    // prior residual log(T_prior T^-1): with T <- Exp(xi) T it becomes r - xi to first order
    const Vec6 r_prior = logSE3(T_c_w_prior * T_c_w.inverse());
    H.diagonal() += prior_info;
    b += prior_info.cwiseProduct(r_prior);
    const Vec6 xi = H.ldlt().solve(b);
    if (!xi.allFinite()) break;
    T_c_w = orthonormalized(expSE3(xi) * T_c_w);
    if (xi.norm() < 1e-8) break;
  }
  T_w_c = T_c_w.inverse();
  // drop the outliers
  std::size_t kept = 0;
  for (const Feature& f : cur_features_) {
    MapPoint& pt = points_.at(f.point);
    const Vec3 p_c = T_c_w * pt.p_w;
    if (p_c.z() > kMinDepth && (f.px - project(p_c)).norm() < params_.pose_outlier_px) {
      cur_features_[kept++] = f;
    } else {
      ++pt.failures;
    }
  }
  cur_features_.resize(kept);
}

void DirectOdometry::refineStructure(const SE3& T_w_c) {
  // Gauss-Newton on the point over its keyframe observations and the current one, for
  // points seen from two keyframes at least; skipped when the views have too little
  // parallax to fix the depth (the smallest eigenvalue of the normal equations is tiny)
  if (cur_features_.empty()) return;
  const SE3 T_c_w = T_w_c.inverse();
  const std::size_t n = cur_features_.size();
  const std::size_t count = std::min(n, static_cast<std::size_t>(params_.structure_points));
  const std::size_t offset = static_cast<std::size_t>(frame_) * count;
  for (std::size_t k = 0; k < count; ++k) {
    const Feature& f = cur_features_[(offset + k) % n];
    MapPoint& pt = points_.at(f.point);
    if (pt.obs.size() < 2) continue;
    Vec3 X = pt.p_w;
    for (int it = 0; it < 5; ++it) {
      Mat3 H = Mat3::Zero();
      Vec3 b = Vec3::Zero();
      const auto add = [&](const SE3& T, const Vec2& px) {
        const Vec3 p = T * X;
        if (p.z() <= kMinDepth) return;
        const Vec2 e = px - project(p);
        const Eigen::Matrix<double, 2, 3> J =
            projectionJacobian(p, camera_.fx(), camera_.fy()).leftCols<3>() * T.linear();
        H.noalias() += J.transpose() * J;
        b.noalias() += J.transpose() * e;
      };
      add(T_c_w, f.px);
      for (const Observation& o : pt.obs) {
        if (const Keyframe* kf = findKeyframe(o.keyframe)) add(kf->T_w_c.inverse(), o.px);
      }
      // (px/m)^2: a depth direction this weak moves the point by metres for a pixel
      const Eigen::SelfAdjointEigenSolver<Mat3> eig(H, Eigen::EigenvaluesOnly);
      if (eig.eigenvalues()[0] < kMinStructureEigenvalue) break;
      const Vec3 dx = H.ldlt().solve(b);
      if (!dx.allFinite()) break;
      X += dx;
      if (dx.norm() < 1e-6) break;
    }
    if (X.allFinite()) pt.p_w = X;
  }
}

void DirectOdometry::updateSeeds(const SE3& T_w_c) {
  if (seeds_.empty()) return;
  const SE3 T_c_w = T_w_c.inverse();
  const std::size_t count =
      std::min(seeds_.size(), static_cast<std::size_t>(params_.seed_updates_per_frame));
  std::vector<bool> drop(seeds_.size(), false);
  for (std::size_t k = 0; k < count; ++k) {
    const std::size_t i = (next_seed_ + k) % seeds_.size();
    Seed& s = seeds_[i];
    const Keyframe* kf = findKeyframe(s.keyframe);
    if (kf == nullptr) {
      drop[i] = true;
      continue;
    }
    const SE3 T_cur_ref = T_c_w * kf->T_w_c;
    if (T_cur_ref.translation().norm() < 0.02) continue;  // no baseline to the keyframe yet
    updateSeed(s, camera_, kf->pyramid.levels[0], cur_.levels[0], T_cur_ref, params_.seed_min_zncc);
    if (s.outliers > params_.seed_max_outliers) {
      drop[i] = true;
    } else if (std::sqrt(s.sigma2) < params_.seed_converged_ratio * s.mu && s.updates >= 3) {
      const Vec3 ray((s.px_ref.x() - camera_.cx()) / camera_.fx(),
                     (s.px_ref.y() - camera_.cy()) / camera_.fy(), 1.0);
      MapPoint pt{.p_w = kf->T_w_c * (ray / s.mu), .obs = {{s.keyframe, s.px_ref}}};
      points_.emplace(next_point_++, std::move(pt));
      drop[i] = true;
    }
  }
  next_seed_ += count;
  std::size_t kept = 0;
  for (std::size_t i = 0; i < seeds_.size(); ++i) {
    if (!drop[i]) seeds_[kept++] = seeds_[i];
  }
  seeds_.resize(kept);
  if (!seeds_.empty()) next_seed_ %= seeds_.size();
}

bool DirectOdometry::needKeyframe(const SE3& T_w_c) const {
  if (static_cast<int>(cur_features_.size()) < params_.keyframe_min_tracked) return true;
  for (const Keyframe& kf : keyframes_) {
    const double d = (T_w_c.translation() - kf.T_w_c.translation()).norm();
    const double angle =
        radToDeg(Eigen::AngleAxisd(kf.T_w_c.linear().transpose() * T_w_c.linear()).angle());
    if (d < params_.keyframe_distance_ratio * kf.median_depth && angle < params_.keyframe_angle_deg)
      return false;
  }
  return true;
}

void DirectOdometry::addKeyframe(const sensors::StereoCapture& images, const SE3& T_w_c) {
  Keyframe kf;
  kf.id = next_keyframe_++;
  kf.T_w_c = T_w_c;
  kf.pyramid = clonePyramid(cur_);
  std::vector<bool> occupied(cells_.size(), false);
  std::vector<double> depths;
  const SE3 T_c_w = T_w_c.inverse();
  for (const Feature& f : cur_features_) {
    MapPoint& pt = points_.at(f.point);
    pt.obs.push_back({kf.id, f.px});
    occupied[static_cast<std::size_t>(cellOf(f.px))] = true;
    depths.push_back((T_c_w * pt.p_w).z());
  }
  kf.features = cur_features_;
  buildPyramid(images.right(), 2, right_);
  const std::vector<StereoFeature> found = detector_.detect(
      cur_.levels[0], cur_.levels[1], right_.levels[0], right_.levels[1], occupied);
  std::vector<Vec2> unfixed;
  for (const StereoFeature& s : found) {
    if (s.depth <= 0.0) {
      unfixed.push_back(s.px);
      continue;
    }
    const Vec3 p_c((s.px.x() - camera_.cx()) / camera_.fx() * s.depth,
                   (s.px.y() - camera_.cy()) / camera_.fy() * s.depth, s.depth);
    const std::int64_t id = next_point_++;
    points_.emplace(id, MapPoint{.p_w = T_w_c * p_c, .obs = {{kf.id, s.px}}});
    kf.features.push_back({s.px, id});
    cur_features_.push_back({s.px, id});
    depths.push_back(s.depth);
  }
  kf.median_depth = depths.empty() ? 2.0 : median(depths);
  for (const Vec2& px : unfixed) {
    if (static_cast<int>(seeds_.size()) >= params_.max_seeds) break;
    seeds_.push_back(makeSeed(kf.id, px, 1.0 / kf.median_depth));
  }
  keyframes_.push_back(std::move(kf));
  while (static_cast<int>(keyframes_.size()) > params_.max_keyframes) dropOldestKeyframe();
}

void DirectOdometry::dropOldestKeyframe() {
  const std::int64_t id = keyframes_.front().id;
  keyframes_.pop_front();
  for (auto it = points_.begin(); it != points_.end();) {
    auto& obs = it->second.obs;
    obs.erase(std::remove_if(obs.begin(), obs.end(),
                             [&](const Observation& o) { return o.keyframe == id; }),
              obs.end());
    it = obs.empty() ? points_.erase(it) : std::next(it);
  }
  seeds_.erase(
      std::remove_if(seeds_.begin(), seeds_.end(), [&](const Seed& s) { return s.keyframe == id; }),
      seeds_.end());
  const auto gone = [&](const Feature& f) { return points_.count(f.point) == 0; };
  cur_features_.erase(std::remove_if(cur_features_.begin(), cur_features_.end(), gone),
                      cur_features_.end());
  for (Keyframe& k : keyframes_)
    k.features.erase(std::remove_if(k.features.begin(), k.features.end(), gone), k.features.end());
  next_seed_ = 0;
}

}  // namespace clb::estimation::direct
