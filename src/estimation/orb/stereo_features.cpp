#include "clbench/estimation/orb/stereo_features.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/features2d.hpp>

#include "clbench/core/error.hpp"

namespace clb::estimation::orb {

void OrbStereoParams::visit(config::Visitor& v) {
  using config::inRange;
  v.field("features", features, {.doc = "ORB features asked per image", .rule = inRange(50, 20000)});
  v.field("levels", levels, {.doc = "pyramid levels", .rule = inRange(1, 16)});
  v.field("scale_factor", scale_factor, {.doc = "pyramid scale between levels", .rule = inRange(1.05, 2.0)});
  v.field("fast_threshold", fast_threshold, {.doc = "FAST corner threshold", .rule = inRange(1, 100)});
  v.field("grid_cols", grid_cols, {.doc = "grid columns for spreading features", .rule = inRange(1, 100)});
  v.field("grid_rows", grid_rows, {.doc = "grid rows for spreading features", .rule = inRange(1, 100)});
  v.field("max_hamming", max_hamming, {.doc = "largest descriptor distance of a stereo match", .rule = inRange(1, 256)});
  v.field("max_row_offset_px", max_row_offset_px, {.unit = "px", .doc = "row tolerance at level 0", .rule = config::positive()});
  v.field("min_disparity_px", min_disparity_px, {.unit = "px", .rule = config::atLeast(0)});
  v.field("max_disparity_px", max_disparity_px, {.unit = "px", .rule = config::positive()});
  v.field("uniqueness_ratio", uniqueness_ratio, {.doc = "best match distance at most this times the runner-up's",
                                                 .rule = inRange(0.1, 1.0)});
  v.field("patch_radius", patch_radius, {.unit = "px", .doc = "patch half-size of the sub-pixel refinement", .rule = inRange(1, 15)});
  v.field("min_ncc", min_ncc, {.doc = "least zero-mean NCC of the refined stereo match (0: no test)", .rule = inRange(0.0, 1.0)});
  v.field("refine_radius", refine_radius, {.unit = "px", .doc = "sub-pixel search +- px", .rule = inRange(0, 20)});
  v.require(min_disparity_px < max_disparity_px, "max_disparity_px", "must be above min_disparity_px");
}

Vec3 StereoFeatures::point(std::size_t i, const render::CameraParams& camera) const {
  CLB_CHECK(depth[i] > 0.0f, "feature ", i, " has no depth");
  const double z = depth[i];
  const cv::Point2f& p = keypoints[i].pt;
  return Vec3((p.x - camera.cx()) * z / camera.fx(), (p.y - camera.cy()) * z / camera.fy(), z);
}

OrbStereoExtractor::OrbStereoExtractor(const OrbStereoParams& params, const render::CameraParams& camera)
    : params_(params), camera_(camera) {}

std::vector<cv::KeyPoint> OrbStereoExtractor::detect(const cv::Mat& image, cv::Mat& descriptors) const {
  // detect a generous pool, keep the strongest per grid cell so features cover the image
  cv::Ptr<cv::ORB> orb = cv::ORB::create(params_.features * 3, static_cast<float>(params_.scale_factor),
                                         params_.levels, 19, 0, 2, cv::ORB::HARRIS_SCORE, 31, params_.fast_threshold);
  std::vector<cv::KeyPoint> pool;
  orb->detect(image, pool);
  const int cells = params_.grid_cols * params_.grid_rows;
  const std::size_t per_cell = static_cast<std::size_t>(std::max(1, params_.features / cells));
  std::vector<std::vector<cv::KeyPoint>> grid(static_cast<std::size_t>(cells));
  for (const cv::KeyPoint& kp : pool) {
    const int cx = std::clamp(static_cast<int>(kp.pt.x * params_.grid_cols / image.cols), 0, params_.grid_cols - 1);
    const int cy = std::clamp(static_cast<int>(kp.pt.y * params_.grid_rows / image.rows), 0, params_.grid_rows - 1);
    grid[static_cast<std::size_t>(cy * params_.grid_cols + cx)].push_back(kp);
  }
  std::vector<cv::KeyPoint> kept;
  for (auto& cell : grid) {
    std::stable_sort(cell.begin(), cell.end(), [](const cv::KeyPoint& a, const cv::KeyPoint& b) { return a.response > b.response; });
    for (std::size_t i = 0; i < std::min(per_cell, cell.size()); ++i) kept.push_back(cell[i]);
  }
  orb->compute(image, kept, descriptors);
  return kept;
}

namespace {
/// Sum of squared differences of two patches, each taken about its own mean (robust to
/// the small exposure differences between the cameras); a quadratic cost, so a parabola
/// through its minimum locates the sub-pixel match without the bias of SAD.
/// With `energy`, the zero-mean energy of patch a alone (b unused).
double zssd(const cv::Mat& a, const cv::Mat& b, int ax, int ay, int bx, int by, int r, bool energy = false) {
  double sa = 0.0, sab = 0.0;
  const double n = static_cast<double>((2 * r + 1) * (2 * r + 1));
  for (int dy = -r; dy <= r; ++dy) {
    const std::uint8_t* ra = a.ptr<std::uint8_t>(ay + dy);
    const std::uint8_t* rb = b.ptr<std::uint8_t>(by + dy);
    for (int dx = -r; dx <= r; ++dx) {
      const double d = static_cast<double>(ra[ax + dx]) - (energy ? 0.0 : static_cast<double>(rb[bx + dx]));
      sa += d;
      sab += d * d;
    }
  }
  return sab - sa * sa / n;
}
}  // namespace

StereoFeatures OrbStereoExtractor::extract(const render::Image8& left, const render::Image8& right) const {
  StereoFeatures out = detectLeft(left);
  matchStereo(out, left, right);
  return out;
}

StereoFeatures OrbStereoExtractor::detectLeft(const render::Image8& left) const {
  const cv::Mat L(left.height, left.width, CV_8UC1, const_cast<std::uint8_t*>(left.pixels.data()));
  StereoFeatures out;
  out.keypoints = detect(L, out.descriptors);
  out.right_x.assign(out.keypoints.size(), -1.0f);
  out.depth.assign(out.keypoints.size(), -1.0f);
  return out;
}

void OrbStereoExtractor::matchStereo(StereoFeatures& out, const render::Image8& left, const render::Image8& right) const {
  const cv::Mat L(left.height, left.width, CV_8UC1, const_cast<std::uint8_t*>(left.pixels.data()));
  const cv::Mat R(right.height, right.width, CV_8UC1, const_cast<std::uint8_t*>(right.pixels.data()));
  cv::Mat right_desc;
  const std::vector<cv::KeyPoint> right_kps = detect(R, right_desc);
  out.right_x.assign(out.keypoints.size(), -1.0f);
  out.depth.assign(out.keypoints.size(), -1.0f);
  out.matched = 0;

  // right keypoints by row band, for the search along rectified rows
  std::vector<std::vector<std::size_t>> rows(static_cast<std::size_t>(right.height));
  for (std::size_t j = 0; j < right_kps.size(); ++j) {
    const double tol = params_.max_row_offset_px * std::pow(params_.scale_factor, right_kps[j].octave);
    const int lo = std::max(0, static_cast<int>(std::floor(right_kps[j].pt.y - tol)));
    const int hi = std::min(right.height - 1, static_cast<int>(std::ceil(right_kps[j].pt.y + tol)));
    for (int y = lo; y <= hi; ++y) rows[static_cast<std::size_t>(y)].push_back(j);
  }
  const double bf = camera_.fx() * camera_.baseline;
  const int r = params_.patch_radius, w = params_.refine_radius;
  for (std::size_t i = 0; i < out.keypoints.size(); ++i) {
    const cv::KeyPoint& kl = out.keypoints[i];
    const int y = static_cast<int>(std::lround(kl.pt.y));
    if (y < 0 || y >= right.height) continue;
    int best = params_.max_hamming + 1, second = 256;
    std::size_t best_j = 0;
    for (std::size_t j : rows[static_cast<std::size_t>(y)]) {
      const cv::KeyPoint& kr = right_kps[j];
      const double disparity = kl.pt.x - kr.pt.x;
      if (disparity < params_.min_disparity_px || disparity > params_.max_disparity_px) continue;
      if (std::abs(kr.octave - kl.octave) > 1) continue;
      const int d = cv::norm(out.descriptors.row(static_cast<int>(i)), right_desc.row(static_cast<int>(j)), cv::NORM_HAMMING);
      if (d < best) {
        // the previous best becomes the runner-up unless it is the same place
        if (std::abs(right_kps[best_j].pt.x - kr.pt.x) > 2.0f) second = best;
        best = d;
        best_j = j;
      } else if (d < second && std::abs(right_kps[best_j].pt.x - kr.pt.x) > 2.0f) {
        second = d;
      }
    }
    // unique matches only: repetitive texture along the row gives wrong disparities
    if (best > params_.max_hamming || best > params_.uniqueness_ratio * second) continue;
    // sub-pixel: zero-mean SSD along the row around the match, then a parabola through the minimum
    const int xl = static_cast<int>(std::lround(kl.pt.x));
    const int xr0 = static_cast<int>(std::lround(right_kps[best_j].pt.x));
    const int margin = r + w + 1;
    if (xl < margin || xl >= left.width - margin || y < r || y >= left.height - r || xr0 < margin ||
        xr0 >= right.width - margin) {
      continue;
    }
    std::vector<double> cost(static_cast<std::size_t>(2 * w + 1));
    for (int k = -w; k <= w; ++k) cost[static_cast<std::size_t>(k + w)] = zssd(L, R, xl, y, xr0 + k, y, r);
    const auto min_it = std::min_element(cost.begin(), cost.end());
    const int k = static_cast<int>(min_it - cost.begin()) - w;
    if (k == -w || k == w) continue;  // minimum on the border: not a clear match
    const double c_m = cost[static_cast<std::size_t>(k + w - 1)], c_0 = *min_it, c_p = cost[static_cast<std::size_t>(k + w + 1)];
    if (params_.min_ncc > 0.0) {
      // zero-mean NCC from the SSD and the two patch energies: a patch straddling a depth
      // edge (the two surfaces shift by different disparities) correlates poorly
      const double e_l = zssd(L, L, xl, y, xl, y, r, true), e_r = zssd(R, R, xr0 + k, y, xr0 + k, y, r, true);
      if (e_l <= 0.0 || e_r <= 0.0 || (e_l + e_r - c_0) / (2.0 * std::sqrt(e_l * e_r)) < params_.min_ncc) continue;
    }
    const double denom = c_m - 2.0 * c_0 + c_p;
    const double delta = denom > 0.0 ? 0.5 * (c_m - c_p) / denom : 0.0;
    const double xr = static_cast<double>(xr0 + k) + std::clamp(delta, -1.0, 1.0) + (kl.pt.x - xl);
    const double disparity = kl.pt.x - xr;
    if (disparity < params_.min_disparity_px || disparity > params_.max_disparity_px) continue;
    out.right_x[i] = static_cast<float>(xr);
    out.depth[i] = static_cast<float>(bf / disparity);
    ++out.matched;
  }
}

}  // namespace clb::estimation::orb
