#include "clbench/estimation/klt/stereo_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <tuple>

#include <Eigen/Eigenvalues>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "clbench/core/error.hpp"

namespace clb::estimation::klt {

void KltParams::visit(config::Visitor& v) {
  using config::inRange;
  using config::positive;
  v.field("max_features", max_features,
          {.doc = "features kept per frame (tracked + new)", .rule = inRange(1, 5000)});
  v.field("grid_cols", grid_cols, {.doc = "detection grid columns", .rule = inRange(1, 100)});
  v.field("grid_rows", grid_rows, {.doc = "detection grid rows", .rule = inRange(1, 100)});
  v.field("quality_level", quality_level,
          {.doc = "corner threshold relative to the strongest Shi-Tomasi response",
           .rule = inRange(0.0, 1.0)});
  v.field(
      "min_eigenvalue", min_eigenvalue,
      {.doc = "absolute floor of the corner threshold (OpenCV's normalised min-eigenvalue units; "
              "the default is above the corners 2 % pixel noise makes on plain surfaces)",
       .rule = config::atLeast(0)});
  v.field("min_distance_px", min_distance_px,
          {.unit = "px", .doc = "least distance between two features", .rule = config::atLeast(0)});
  v.field("pyramid_levels", pyramid_levels,
          {.doc = "pyramid levels above the full image", .rule = inRange(0, 8)});
  v.field("window_px", window_px,
          {.unit = "px", .doc = "Lucas-Kanade window side (odd)", .rule = inRange(5, 101)});
  v.field("max_iterations", max_iterations,
          {.doc = "Lucas-Kanade iterations per level", .rule = inRange(1, 1000)});
  v.field("epsilon_px", epsilon_px,
          {.unit = "px", .doc = "Lucas-Kanade convergence step", .rule = positive()});
  v.field("max_track_error", max_track_error,
          {.doc = "largest mean absolute patch difference (grey levels) of a Lucas-Kanade result",
           .rule = positive()});
  v.field(
      "forward_backward_px", forward_backward_px,
      {.unit = "px",
       .doc =
           "largest forward-backward disagreement of a track and of a stereo match; 0 = no check",
       .rule = config::atLeast(0)});
  v.field("stereo_max_row_error_px", stereo_max_row_error_px,
          {.unit = "px", .doc = "largest row difference of a stereo match", .rule = positive()});
  v.field("min_disparity_px", min_disparity_px,
          {.unit = "px",
           .doc = "smallest disparity kept as a stereo match",
           .rule = config::atLeast(0)});
  v.field("max_disparity_px", max_disparity_px,
          {.unit = "px",
           .doc = "largest disparity of a stereo match (nearest point about bf / this)",
           .rule = positive()});
  v.field(
      "ransac_threshold_px", ransac_threshold_px,
      {.unit = "px", .doc = "epipolar distance of a frame-to-frame inlier", .rule = positive()});
  v.field("ransac_iterations", ransac_iterations,
          {.doc = "two-point RANSAC hypotheses", .rule = inRange(1, 100000)});
  v.field("min_parallax_px", min_parallax_px,
          {.unit = "px",
           .doc = "median rotation-compensated motion below which a frame pair is rotation only",
           .rule = config::atLeast(0)});
  v.field("min_corner_ratio", min_corner_ratio,
          {.doc = "least ratio of the smaller to the larger eigenvalue of the structure tensor "
                  "over the Lucas-Kanade window, at detection and after each track (an edge "
                  "lets a window slide along it); 0 = no test",
           .rule = inRange(0.0, 1.0)});
  v.require(window_px % 2 == 1, "window_px", "must be odd");
  v.require(min_disparity_px < max_disparity_px, "max_disparity_px",
            "must be above min_disparity_px");
}

/// The Lucas-Kanade pyramids (with derivatives) of the current and the previous frame and
/// the detector's buffers, kept from frame to frame so that their memory is reused.
struct StereoKltTracker::Frame {
  cv::Mat left;                        // view of the left image, during track() only
  std::vector<cv::Mat> left_pyr;       // this frame's
  std::vector<cv::Mat> right_pyr;      // this frame's
  std::vector<cv::Mat> prev_left_pyr;  // the previous frame's; valid if has_prev
  bool has_prev = false;
  cv::Mat response, dilated;  // Shi-Tomasi response of one detection rectangle
};

namespace {

cv::Mat wrap(const sensors::Image8& image) {
  return cv::Mat(image.height, image.width, CV_8UC1,
                 const_cast<std::uint8_t*>(image.pixels.data()));
}

cv::Point2f toCv(const Vec2& p) {
  return cv::Point2f(static_cast<float>(p.x()), static_cast<float>(p.y()));
}
Vec2 toVec(const cv::Point2f& p) { return Vec2(p.x, p.y); }

/// Points bucketed in square cells of side `radius`, for "is any added point closer than
/// `radius` to p" in constant time.
class PointBuckets {
 public:
  PointBuckets(int width, int height, double radius)
      : cell_(std::max(1.0, radius)),
        radius_(radius),
        cols_(static_cast<int>(std::ceil(width / cell_)) + 1),
        rows_(static_cast<int>(std::ceil(height / cell_)) + 1),
        cells_(static_cast<std::size_t>(cols_ * rows_)) {}

  bool anyWithin(const Vec2& p) const {
    if (radius_ <= 0.0) return false;
    const int cx = cellX(p), cy = cellY(p);
    for (int y = std::max(0, cy - 1); y <= std::min(rows_ - 1, cy + 1); ++y) {
      for (int x = std::max(0, cx - 1); x <= std::min(cols_ - 1, cx + 1); ++x) {
        for (const Vec2& q : cells_[static_cast<std::size_t>(y * cols_ + x)]) {
          if ((p - q).norm() < radius_) return true;
        }
      }
    }
    return false;
  }
  void add(const Vec2& p) {
    cells_[static_cast<std::size_t>(cellY(p) * cols_ + cellX(p))].push_back(p);
  }

 private:
  int cellX(const Vec2& p) const {
    return std::clamp(static_cast<int>(p.x() / cell_), 0, cols_ - 1);
  }
  int cellY(const Vec2& p) const {
    return std::clamp(static_cast<int>(p.y() / cell_), 0, rows_ - 1);
  }
  double cell_, radius_;
  int cols_, rows_;
  std::vector<std::vector<Vec2>> cells_;
};

double median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  const auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), mid, values.end());
  return *mid;
}

/// The ratio of the smaller to the larger eigenvalue of the structure tensor (sums of
/// central-difference gradient products) over the `window` x `window` pixels around p
/// (rounded; the part of it one pixel inside the image): near 1 at a corner, near 0 on a
/// straight edge, where a Lucas-Kanade window is held across the edge but free along it.
/// 0 for a flat window.
double cornerRatio(const cv::Mat& image, const Vec2& p, int window) {
  const int cx = static_cast<int>(std::lround(p.x())), cy = static_cast<int>(std::lround(p.y()));
  const int half = window / 2;
  const int x0 = std::max(1, cx - half), x1 = std::min(image.cols - 2, cx + half);
  const int y0 = std::max(1, cy - half), y1 = std::min(image.rows - 2, cy + half);
  std::int64_t xx = 0, yy = 0, xy = 0;
  for (int y = y0; y <= y1; ++y) {
    const std::uint8_t* above = image.ptr<std::uint8_t>(y - 1);
    const std::uint8_t* row = image.ptr<std::uint8_t>(y);
    const std::uint8_t* below = image.ptr<std::uint8_t>(y + 1);
    for (int x = x0; x <= x1; ++x) {
      const int gx = row[x + 1] - row[x - 1], gy = below[x] - above[x];
      xx += gx * gx;
      yy += gy * gy;
      xy += gx * gy;
    }
  }
  const double a = static_cast<double>(xx), b = static_cast<double>(yy),
               c = static_cast<double>(xy);
  const double mean = 0.5 * (a + b), spread = std::hypot(0.5 * (a - b), c);
  return mean + spread > 0.0 ? (mean - spread) / (mean + spread) : 0.0;
}

/// Pyramidal Lucas-Kanade from `from` to `to` of the points `p`, starting at `q` (updated),
/// on `levels` pyramid levels above the full image (at most the pyramids' own).
/// With fb_px > 0, also back from the result to `from`: a point whose round trip misses
/// its start by more than fb_px fails. Returns per point: converged and error within bounds.
std::vector<char> lucasKanade(const std::vector<cv::Mat>& from, const std::vector<cv::Mat>& to,
                              const std::vector<cv::Point2f>& p, std::vector<cv::Point2f>& q,
                              const KltParams& params, int levels) {
  const cv::Size win(params.window_px, params.window_px);
  const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS,
                                  params.max_iterations, params.epsilon_px);
  std::vector<unsigned char> status;
  std::vector<float> err;
  cv::calcOpticalFlowPyrLK(from, to, p, q, status, err, win, levels, criteria,
                           cv::OPTFLOW_USE_INITIAL_FLOW);
  std::vector<char> ok(p.size());
  for (std::size_t i = 0; i < p.size(); ++i)
    ok[i] = status[i] != 0 && err[i] <= params.max_track_error;
  if (params.forward_backward_px > 0.0) {
    std::vector<cv::Point2f> back = p;
    std::vector<unsigned char> back_status;
    std::vector<float> back_err;
    cv::calcOpticalFlowPyrLK(to, from, q, back, back_status, back_err, win, levels, criteria,
                             cv::OPTFLOW_USE_INITIAL_FLOW);
    for (std::size_t i = 0; i < p.size(); ++i) {
      ok[i] = ok[i] && back_status[i] != 0 &&
              std::hypot(back[i].x - p[i].x, back[i].y - p[i].y) <= params.forward_backward_px;
    }
  }
  return ok;
}

}  // namespace

StereoKltTracker::StereoKltTracker(const KltParams& params, const sensors::CameraParams& camera,
                                   Rng rng)
    : params_(params), camera_(camera), rng_(rng) {
  if (params_.window_px < 5 || params_.window_px % 2 == 0) {
    throw InvalidArgument(
        internal::concat("KLT window_px must be odd and >= 5, got ", params_.window_px));
  }
}

StereoKltTracker::~StereoKltTracker() = default;
StereoKltTracker::StereoKltTracker(StereoKltTracker&&) noexcept = default;
StereoKltTracker& StereoKltTracker::operator=(StereoKltTracker&&) noexcept = default;

void StereoKltTracker::reset() {
  tracks_.clear();
  if (frames_ != nullptr) frames_->has_prev = false;
}

bool StereoKltTracker::windowInside(const Vec2& px) const {
  const double half = params_.window_px / 2;
  return px.x() >= half && px.y() >= half && px.x() <= camera_.width - 1 - half &&
         px.y() <= camera_.height - 1 - half;
}

Vec2 StereoKltTracker::normalized(const Vec2& px) const {
  return Vec2((px.x() - camera_.cx()) / camera_.fx(), (px.y() - camera_.cy()) / camera_.fy());
}

TrackedFrame StereoKltTracker::track(const sensors::Image8& left, const sensors::Image8& right,
                                     const Mat3* R_cprev_ccur) {
  CLB_CHECK(left.width == camera_.width && left.height == camera_.height &&
                right.width == camera_.width && right.height == camera_.height &&
                left.pixels.size() == static_cast<std::size_t>(left.width * left.height) &&
                right.pixels.size() == left.pixels.size(),
            "KLT tracker: images must be ", camera_.width, " x ", camera_.height);
  if (frames_ == nullptr) frames_ = std::make_unique<Frame>();
  Frame& frame = *frames_;
  std::swap(frame.prev_left_pyr,
            frame.left_pyr);  // last frame's pyramid; its old buffers are reused
  frame.left = wrap(left);
  const cv::Size win(params_.window_px, params_.window_px);
  // copies with borders, never views of the caller's pixels (the left one is kept)
  cv::buildOpticalFlowPyramid(frame.left, frame.left_pyr, win, params_.pyramid_levels, true,
                              cv::BORDER_REFLECT_101, cv::BORDER_CONSTANT, false);
  cv::buildOpticalFlowPyramid(wrap(right), frame.right_pyr, win, params_.pyramid_levels, true,
                              cv::BORDER_REFLECT_101, cv::BORDER_CONSTANT, false);

  TrackedFrame out;
  if (frame.has_prev && !tracks_.empty()) {
    trackFromPrevious(frame, R_cprev_ccur, out.stats);
    mergeClose(out.stats);
  } else {
    tracks_.clear();
  }
  out.stats.tracked = static_cast<int>(tracks_.size());
  detect(frame, out.stats);
  matchStereo(frame);
  frame.left.release();  // a view of the caller's pixels
  frame.has_prev = true;

  out.features.reserve(tracks_.size());
  for (const Track& t : tracks_) {
    FeatureObservation f;
    f.id = t.id;
    f.left_px = t.left;
    f.has_right = t.has_right;
    f.right_px = t.has_right ? t.right : Vec2::Zero();
    f.track_length = t.length;
    out.stats.stereo_matched += t.has_right ? 1 : 0;
    out.features.push_back(f);
  }
  return out;
}

void StereoKltTracker::trackFromPrevious(const Frame& frame, const Mat3* R_cprev_ccur,
                                         TrackStats& stats) {
  const std::size_t n = tracks_.size();
  std::vector<cv::Point2f> prev(n), cur(n);
  // the infinite homography K R_ccur_cprev K^-1 predicts where a distant point moves
  Mat3 H = Mat3::Identity();
  if (R_cprev_ccur != nullptr) {
    Mat3 K;
    K << camera_.fx(), 0, camera_.cx(), 0, camera_.fy(), camera_.cy(), 0, 0, 1;
    H = K * R_cprev_ccur->transpose() * K.inverse();
  }
  for (std::size_t i = 0; i < n; ++i) {
    prev[i] = toCv(tracks_[i].left);
    const Vec3 q = H * tracks_[i].left.homogeneous();
    cur[i] = q.z() > 1e-9 ? toCv(q.hnormalized()) : prev[i];
  }
  const std::vector<char> ok =
      lucasKanade(frame.prev_left_pyr, frame.left_pyr, prev, cur, params_, params_.pyramid_levels);
  std::vector<std::size_t> alive;
  std::vector<Vec2> prev_alive, cur_alive;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 p = toVec(cur[i]);
    if (ok[i] && windowInside(p)) {
      alive.push_back(i);
      prev_alive.push_back(tracks_[i].left);
      cur_alive.push_back(p);
    } else {
      ++stats.lost;
    }
  }
  const std::vector<char> inlier =
      ransacInliers(prev_alive, cur_alive, R_cprev_ccur, stats.rotation_only);
  std::vector<Track> kept;
  for (std::size_t k = 0; k < alive.size(); ++k) {
    if (!inlier[k]) {
      ++stats.rejected_ransac;
      continue;
    }
    if (params_.min_corner_ratio > 0.0 &&
        cornerRatio(frame.left, cur_alive[k], params_.window_px) < params_.min_corner_ratio) {
      ++stats.rejected_edge;
      continue;
    }
    Track t = tracks_[alive[k]];
    // the right point moves with the left one: the initial guess of this frame's match
    t.right += cur_alive[k] - t.left;
    t.left = cur_alive[k];
    ++t.length;
    kept.push_back(t);
  }
  tracks_ = std::move(kept);
}

std::vector<char> StereoKltTracker::ransacInliers(const std::vector<Vec2>& prev,
                                                  const std::vector<Vec2>& cur,
                                                  const Mat3* R_cprev_ccur, bool& rotation_only) {
  const std::size_t n = prev.size();
  std::vector<char> inlier(n, 1);
  if (n < 5) return inlier;  // too few to tell inliers from outliers
  const double f = camera_.fx();
  const Mat3 R_ccur_cprev =
      R_cprev_ccur != nullptr ? Mat3(R_cprev_ccur->transpose()) : Mat3::Identity();
  // bearing of each previous point rotated into the current frame, and of each current point
  std::vector<Vec3> a(n), b(n);
  std::vector<double> motion_px(n);
  for (std::size_t i = 0; i < n; ++i) {
    a[i] = R_ccur_cprev * normalized(prev[i]).homogeneous();
    b[i] = normalized(cur[i]).homogeneous();
    motion_px[i] = a[i].z() > 1e-9 ? f * (a[i].hnormalized() - b[i].head<2>()).norm() : 1e9;
  }
  // too little parallax: the epipolar test is blind, so a track must simply stay put
  // (after the rotation) within a few thresholds
  rotation_only = median(motion_px) < params_.min_parallax_px;
  if (rotation_only) {
    for (std::size_t i = 0; i < n; ++i)
      inlier[i] = motion_px[i] < 3.0 * params_.ransac_threshold_px;
    return inlier;
  }
  if (R_cprev_ccur == nullptr) {
    if (n < 8) return inlier;
    std::vector<cv::Point2f> p(n), q(n);
    for (std::size_t i = 0; i < n; ++i) {
      p[i] = toCv(prev[i]);
      q[i] = toCv(cur[i]);
    }
    std::vector<unsigned char> mask;
    cv::findFundamentalMat(p, q, cv::FM_RANSAC, params_.ransac_threshold_px, 0.99, mask);
    if (mask.size() == n) {
      for (std::size_t i = 0; i < n; ++i) inlier[i] = mask[i] != 0;
    }
    return inlier;
  }
  // two-point RANSAC on the translation direction t: with the rotation known, the
  // epipolar constraint b^T [t]x a = 0 is linear in t, t . (a x b) = 0; the distance of b
  // to its epipolar line t x a is |t . (a x b)| / |(t x a)_xy|
  std::vector<Vec3> normal(n);
  for (std::size_t i = 0; i < n; ++i) normal[i] = a[i].cross(b[i]);
  const auto residualPx = [&](const Vec3& t, std::size_t i) {
    const Vec3 line = t.cross(a[i]);
    const double norm = line.head<2>().norm();
    return norm > 1e-12 ? f * std::abs(t.dot(normal[i])) / norm : 1e9;
  };
  const auto countInliers = [&](const Vec3& t) {
    int count = 0;
    for (std::size_t i = 0; i < n; ++i)
      count += residualPx(t, i) < params_.ransac_threshold_px ? 1 : 0;
    return count;
  };
  Vec3 best_t = Vec3::Zero();
  int best_count = -1;
  for (int it = 0; it < params_.ransac_iterations; ++it) {
    const std::size_t i = rng_.uniformIndex(n);
    std::size_t j = rng_.uniformIndex(n - 1);
    if (j >= i) ++j;
    Vec3 t = normal[i].cross(normal[j]);
    if (t.norm() < 1e-12) continue;
    t.normalize();
    const int count = countInliers(t);
    if (count > best_count) {
      best_count = count;
      best_t = t;
    }
  }
  if (best_count < 0) return inlier;
  // refine on the inliers: t is the least-squares null vector of their normals
  Mat3 scatter = Mat3::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    if (residualPx(best_t, i) < params_.ransac_threshold_px)
      scatter += normal[i] * normal[i].transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(scatter);
  const Vec3 refined = eig.eigenvectors().col(0);
  if (countInliers(refined) >= best_count) best_t = refined;
  for (std::size_t i = 0; i < n; ++i)
    inlier[i] = residualPx(best_t, i) < params_.ransac_threshold_px;
  return inlier;
}

void StereoKltTracker::mergeClose(TrackStats& stats) {
  // where two tracks converge, keep the longer (then the older)
  std::vector<std::size_t> order(tracks_.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
    return tracks_[x].length > tracks_[y].length;
  });
  PointBuckets kept_points(camera_.width, camera_.height, params_.min_distance_px);
  std::vector<char> keep(tracks_.size(), 0);
  for (std::size_t i : order) {
    if (kept_points.anyWithin(tracks_[i].left)) {
      ++stats.merged;
      continue;
    }
    kept_points.add(tracks_[i].left);
    keep[i] = 1;
  }
  std::vector<Track> kept;
  for (std::size_t i = 0; i < tracks_.size(); ++i) {
    if (keep[i]) kept.push_back(tracks_[i]);
  }
  tracks_ = std::move(kept);
}

void StereoKltTracker::detect(Frame& frame, TrackStats& stats) {
  const int max_features = params_.max_features;
  if (static_cast<int>(tracks_.size()) >= max_features) return;
  const cv::Mat& image = frame.left;
  const int cols = params_.grid_cols, rows = params_.grid_rows;
  const int per_cell = (max_features + cols * rows - 1) / (cols * rows);
  const auto cellOf = [&](const Vec2& p) {
    const int cx = std::clamp(static_cast<int>(p.x() * cols / image.cols), 0, cols - 1);
    const int cy = std::clamp(static_cast<int>(p.y() * rows / image.rows), 0, rows - 1);
    return static_cast<std::size_t>(cy * cols + cx);
  };
  std::vector<int> in_cell(static_cast<std::size_t>(cols * rows), 0);
  PointBuckets taken(image.cols, image.rows, params_.min_distance_px);
  for (const Track& t : tracks_) {
    ++in_cell[cellOf(t.left)];
    taken.add(t.left);
  }

  // Shi-Tomasi corners: local maxima (3 x 3) of the smaller eigenvalue of the structure
  // tensor above the threshold, away from the border by half a window; searched only in
  // the cells that lack features (each run of such cells along a grid row is one
  // rectangle: cornerMinEigenVal reads the image around it, so the response inside equals
  // the whole image's)
  const int margin = params_.window_px / 2 + 1;  // windowInside with a pixel to spare
  const auto edge = [](int k, int size, int n) {
    return (k * size + n - 1) / n;
  };                                                    // first pixel of cell k
  std::vector<std::tuple<float, int, int>> candidates;  // (response, y, x)
  double max_response = 0.0;
  for (int cy = 0; cy < rows; ++cy) {
    for (int cx = 0; cx < cols;) {
      if (in_cell[static_cast<std::size_t>(cy * cols + cx)] >= per_cell) {
        ++cx;
        continue;
      }
      int cx_end = cx + 1;
      while (cx_end < cols && in_cell[static_cast<std::size_t>(cy * cols + cx_end)] < per_cell)
        ++cx_end;
      const int x0 = std::max(edge(cx, image.cols, cols), margin),
                x1 = std::min(edge(cx_end, image.cols, cols), image.cols - margin);
      const int y0 = std::max(edge(cy, image.rows, rows), margin),
                y1 = std::min(edge(cy + 1, image.rows, rows), image.rows - margin);
      cx = cx_end;
      if (x0 >= x1 || y0 >= y1) continue;
      // the response on the rectangle plus 2 px: the outer ring is computed with a border
      // of its own, the inner extra pixel feeds the 3 x 3 maximum
      const cv::Rect outer = cv::Rect(x0 - 2, y0 - 2, x1 - x0 + 4, y1 - y0 + 4) &
                             cv::Rect(0, 0, image.cols, image.rows);
      cv::cornerMinEigenVal(image(outer), frame.response, 3, 3);
      cv::dilate(frame.response, frame.dilated, cv::Mat());
      for (int y = y0; y < y1; ++y) {
        const float* r = frame.response.ptr<float>(y - outer.y) - outer.x;
        const float* d = frame.dilated.ptr<float>(y - outer.y) - outer.x;
        for (int x = x0; x < x1; ++x) {
          max_response = std::max(max_response, static_cast<double>(r[x]));
          if (r[x] >= params_.min_eigenvalue && r[x] >= d[x]) candidates.emplace_back(r[x], y, x);
        }
      }
    }
  }
  // the relative threshold: of the strongest response in the searched cells
  const double threshold = std::max(params_.quality_level * max_response, params_.min_eigenvalue);
  std::erase_if(candidates, [&](const auto& c) { return std::get<0>(c) < threshold; });
  // strongest first; ties in raster order, so the choice is deterministic
  std::sort(candidates.begin(), candidates.end(), [](const auto& p, const auto& q) {
    if (std::get<0>(p) != std::get<0>(q)) return std::get<0>(p) > std::get<0>(q);
    return std::make_pair(std::get<1>(p), std::get<2>(p)) <
           std::make_pair(std::get<1>(q), std::get<2>(q));
  });
  for (const auto& [score, y, x] : candidates) {
    if (static_cast<int>(tracks_.size()) >= max_features) break;
    const Vec2 p(x, y);
    const std::size_t cell = cellOf(p);
    if (in_cell[cell] >= per_cell || taken.anyWithin(p)) continue;
    if (params_.min_corner_ratio > 0.0 &&
        cornerRatio(image, p, params_.window_px) < params_.min_corner_ratio)
      continue;  // an edge point, not a corner
    ++in_cell[cell];
    taken.add(p);
    tracks_.push_back(Track{next_id_++, p, p, false, 1});
    ++stats.added;
  }
}

void StereoKltTracker::matchStereo(const Frame& frame) {
  const std::size_t n = tracks_.size();
  if (n == 0) return;
  // a track matched in the previous frame starts at its previous disparity (moved with the
  // left point), within a few pixels of the match: one pyramid level above the full image
  // suffices; a new one starts at zero disparity and needs the whole pyramid
  std::vector<cv::Point2f> right(n);
  std::vector<char> ok(n);
  std::vector<std::size_t> index;
  std::vector<cv::Point2f> from, to;
  for (const bool matched_before : {true, false}) {
    index.clear();
    for (std::size_t i = 0; i < n; ++i) {
      if (tracks_[i].has_right == matched_before) index.push_back(i);
    }
    if (index.empty()) continue;
    from.resize(index.size());
    to.resize(index.size());
    for (std::size_t k = 0; k < index.size(); ++k) {
      from[k] = toCv(tracks_[index[k]].left);
      to[k] = toCv(matched_before ? tracks_[index[k]].right : tracks_[index[k]].left);
    }
    const int levels =
        matched_before ? std::min(1, params_.pyramid_levels) : params_.pyramid_levels;
    const std::vector<char> group_ok =
        lucasKanade(frame.left_pyr, frame.right_pyr, from, to, params_, levels);
    for (std::size_t k = 0; k < index.size(); ++k) {
      ok[index[k]] = group_ok[k];
      right[index[k]] = to[k];
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 l = tracks_[i].left, r = toVec(right[i]);
    const double disparity = l.x() - r.x();
    tracks_[i].has_right =
        ok[i] && windowInside(r) && std::abs(l.y() - r.y()) <= params_.stereo_max_row_error_px &&
        disparity >= params_.min_disparity_px && disparity <= params_.max_disparity_px;
    tracks_[i].right = tracks_[i].has_right ? r : l;
  }
}

}  // namespace clb::estimation::klt
