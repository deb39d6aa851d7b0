#include "clbench/estimation/orb/stereo_features.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>

#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "clbench/core/error.hpp"

namespace clb::estimation::orb {

void OrbStereoParams::visit(config::Visitor& v) {
  using config::inRange;
  v.field("features", features,
          {.doc = "ORB features asked per image", .rule = inRange(50, 20000)});
  v.field("levels", levels, {.doc = "pyramid levels", .rule = inRange(1, 16)});
  v.field("scale_factor", scale_factor,
          {.doc = "pyramid scale between levels", .rule = inRange(1.05, 2.0)});
  v.field("blur_sigma_px", blur_sigma_px,
          {.unit = "px",
           .doc = "Gaussian blur of both images before detection, descriptors and stereo (0: "
                  "none); pixel noise otherwise makes most FAST corners",
           .rule = inRange(0.0, 5.0)});
  v.field("fast_threshold", fast_threshold,
          {.doc = "FAST corner threshold", .rule = inRange(1, 100)});
  v.field("contrast_clip", contrast_clip,
          {.doc = "clip limit of a local contrast equalization (CLAHE) of the blurred image before "
                  "detection and descriptors (0: none); stereo matching keeps the blurred image",
           .rule = inRange(0.0, 40.0)});
  v.field("contrast_tiles", contrast_tiles,
          {.doc = "CLAHE tiles across the image's width and across its height",
           .rule = inRange(1, 64)});
  v.field("grid_cols", grid_cols,
          {.doc = "grid columns for spreading features", .rule = inRange(1, 100)});
  v.field("grid_rows", grid_rows,
          {.doc = "grid rows for spreading features", .rule = inRange(1, 100)});
  v.field("min_disparity_px", min_disparity_px,
          {.unit = "px",
           .doc = "smallest disparity searched and kept (farther points have no depth)",
           .rule = config::atLeast(0)});
  v.field("max_disparity_px", max_disparity_px,
          {.unit = "px",
           .doc = "largest disparity searched (nearest point bf / this)",
           .rule = config::positive()});
  v.field(
      "uniqueness_ratio", uniqueness_ratio,
      {.doc = "best patch cost at most this times the runner-up's more than 2 px away on the row",
       .rule = inRange(0.1, 1.0)});
  v.field(
      "patch_radius_px", patch_radius_px,
      {.unit = "px", .doc = "patch half-size of the sub-pixel refinement", .rule = inRange(1, 15)});
  v.field("max_half_disparity_px", max_half_disparity_px,
          {.unit = "px",
           .doc = "depth-edge test: largest disparity difference of a half patch (left, right, "
                  "top, bottom) from the whole patch (0: no test)",
           .rule = config::atLeast(0)});
  v.field("row_search_step_px", row_search_step_px,
          {.unit = "px",
           .doc = "the row scan compares every this-many-th pixel of the patch in x and y (1: "
                  "all); the refinement uses all",
           .rule = inRange(1, 4)});
  v.require(min_disparity_px < max_disparity_px, "max_disparity_px",
            "must be above min_disparity_px");
}

Vec3 StereoFeatures::point(std::size_t i, const sensors::CameraParams& camera) const {
  CLB_CHECK(depth[i] > 0.0f, "feature ", i, " has no depth");
  const double z = depth[i];
  const cv::Point2f& p = keypoints[i].pt;
  return Vec3((p.x - camera.cx()) * z / camera.fx(), (p.y - camera.cy()) * z / camera.fy(), z);
}

OrbStereoExtractor::OrbStereoExtractor(const OrbStereoParams& params,
                                       const sensors::CameraParams& camera)
    : params_(params), camera_(camera) {}

cv::Mat OrbStereoExtractor::prepared(const sensors::Image8& image) const {
  const cv::Mat raw(image.height, image.width, CV_8UC1,
                    const_cast<std::uint8_t*>(image.pixels.data()));
  if (params_.blur_sigma_px <= 0.0) return raw.clone();
  cv::Mat out;
  cv::GaussianBlur(raw, out, cv::Size(0, 0), params_.blur_sigma_px, params_.blur_sigma_px,
                   cv::BORDER_REPLICATE);
  return out;
}

cv::Mat OrbStereoExtractor::detectionImage(const cv::Mat& prepared) const {
  if (params_.contrast_clip <= 0.0) return prepared;
  cv::Mat out;
  cv::createCLAHE(params_.contrast_clip, cv::Size(params_.contrast_tiles, params_.contrast_tiles))
      ->apply(prepared, out);
  return out;
}

cv::Point2f levelZeroPosition(const cv::KeyPoint& kp, const cv::Size& image, double scale_factor) {
  if (kp.octave <= 0) return kp.pt;
  // OpenCV's ORB reports a level's pixel (x, y) as (x, y) * scale_factor^level, but the
  // level was resized to round(size / scale_factor^level) pixels, and a resize maps pixel
  // centres, x0 = (x + 0.5) * W0 / W - 0.5: the nominal scale is off by up to 0.3 % (0.75 px
  // at the image centre on level 4, a different shift on every level)
  const float scale =
      static_cast<float>(std::pow(scale_factor, kp.octave));  // as OpenCV computes it
  const double w = std::nearbyint(image.width / scale),
               h = std::nearbyint(image.height / scale);  // cvRound
  const double x = kp.pt.x / scale, y = kp.pt.y / scale;
  return {static_cast<float>((x + 0.5) * image.width / w - 0.5),
          static_cast<float>((y + 0.5) * image.height / h - 0.5)};
}

std::vector<cv::KeyPoint> OrbStereoExtractor::detect(const cv::Mat& image,
                                                     cv::Mat& descriptors) const {
  // detect a generous pool, keep the strongest per grid cell so features cover the image
  cv::Ptr<cv::ORB> orb =
      cv::ORB::create(params_.features * 3, static_cast<float>(params_.scale_factor),
                      params_.levels, 19, 0, 2, cv::ORB::HARRIS_SCORE, 31, params_.fast_threshold);
  std::vector<cv::KeyPoint> pool;
  orb->detect(image, pool);
  const int cells = params_.grid_cols * params_.grid_rows;
  const std::size_t per_cell = static_cast<std::size_t>(std::max(1, params_.features / cells));
  std::vector<std::vector<cv::KeyPoint>> grid(static_cast<std::size_t>(cells));
  for (const cv::KeyPoint& kp : pool) {
    const int cx = std::clamp(static_cast<int>(kp.pt.x * params_.grid_cols / image.cols), 0,
                              params_.grid_cols - 1);
    const int cy = std::clamp(static_cast<int>(kp.pt.y * params_.grid_rows / image.rows), 0,
                              params_.grid_rows - 1);
    grid[static_cast<std::size_t>(cy * params_.grid_cols + cx)].push_back(kp);
  }
  std::vector<cv::KeyPoint> kept;
  for (auto& cell : grid) {
    std::stable_sort(cell.begin(), cell.end(), [](const cv::KeyPoint& a, const cv::KeyPoint& b) {
      return a.response > b.response;
    });
    for (std::size_t i = 0; i < std::min(per_cell, cell.size()); ++i) kept.push_back(cell[i]);
  }
  orb->compute(image, kept, descriptors);
  for (cv::KeyPoint& kp : kept) kp.pt = levelZeroPosition(kp, image.size(), params_.scale_factor);
  return kept;
}

namespace {
constexpr int kRefineShift = 2;  // px, the refinement's search about the scan's best
constexpr int kEdgeShift = 3;    // px, the half patches' search about it
constexpr int kShifts = 2 * kEdgeShift + 1;

/// Zero-mean sums of squared differences of a left patch and the right patches about
/// xr0, each patch taken about its own mean (robust to the small exposure differences
/// between the cameras): a quadratic cost, so a parabola through its minimum locates the
/// sub-pixel match without the bias of SAD. Window 0 is the whole (2r+1)^2 patch, 1-4
/// its halves (left, right, top, bottom; each with the centre line), each at the shifts
/// -kEdgeShift..kEdgeShift. All in one pass with integer sums, so exact.
struct PatchCosts {
  std::array<std::array<double, kShifts>, 5> cost;
};

PatchCosts patchCosts(const cv::Mat& L, const cv::Mat& R, int xl, int y, int xr0, int r) {
  // [window][shift]: sum of differences, sum of squared differences
  std::array<std::array<std::int32_t, kShifts>, 5> s{}, ss{};
  for (int dy = -r; dy <= r; ++dy) {
    const std::uint8_t* a = L.ptr<std::uint8_t>(y + dy) + xl;
    const std::uint8_t* b = R.ptr<std::uint8_t>(y + dy) + xr0;
    for (int k = 0; k < kShifts; ++k) {
      const int shift = k - kEdgeShift;
      // the row in three parts: left of the centre column, the centre, right of it
      std::int32_t s_left = 0, ss_left = 0, s_right = 0, ss_right = 0;
      for (int dx = -r; dx < 0; ++dx) {
        const std::int32_t d = std::int32_t{a[dx]} - std::int32_t{b[dx + shift]};
        s_left += d;
        ss_left += d * d;
      }
      for (int dx = 1; dx <= r; ++dx) {
        const std::int32_t d = std::int32_t{a[dx]} - std::int32_t{b[dx + shift]};
        s_right += d;
        ss_right += d * d;
      }
      const std::int32_t d0 = std::int32_t{a[0]} - std::int32_t{b[shift]};
      const std::int32_t s_row = s_left + d0 + s_right, ss_row = ss_left + d0 * d0 + ss_right;
      s[0][k] += s_row, ss[0][k] += ss_row;
      s[1][k] += s_left + d0, ss[1][k] += ss_left + d0 * d0;
      s[2][k] += d0 + s_right, ss[2][k] += d0 * d0 + ss_right;
      if (dy <= 0) s[3][k] += s_row, ss[3][k] += ss_row;
      if (dy >= 0) s[4][k] += s_row, ss[4][k] += ss_row;
    }
  }
  const double n_whole = static_cast<double>((2 * r + 1) * (2 * r + 1));
  const double n_half = static_cast<double>((r + 1) * (2 * r + 1));
  PatchCosts out;
  for (int w = 0; w < 5; ++w) {
    const double n = w == 0 ? n_whole : n_half;
    for (int k = 0; k < kShifts; ++k) {
      const double sum = s[static_cast<std::size_t>(w)][static_cast<std::size_t>(k)];
      out.cost[static_cast<std::size_t>(w)][static_cast<std::size_t>(k)] =
          static_cast<double>(ss[static_cast<std::size_t>(w)][static_cast<std::size_t>(k)]) -
          sum * sum / n;
    }
  }
  return out;
}

/// The sub-pixel offset of the least of the costs at shifts -w..w (`cost[0]` at -w): the
/// minimum and a parabola through it. Empty when the minimum is on the border.
std::optional<double> subPixelMinimum(const double* cost, int w) {
  const double* min_it = std::min_element(cost, cost + 2 * w + 1);
  const int k = static_cast<int>(min_it - cost) - w;
  if (k == -w || k == w) return std::nullopt;
  const double c_m = min_it[-1], c_0 = *min_it, c_p = min_it[1];
  const double denom = c_m - 2.0 * c_0 + c_p;
  const double delta = denom > 0.0 ? 0.5 * (c_m - c_p) / denom : 0.0;
  return static_cast<double>(k) + std::clamp(delta, -1.0, 1.0);
}

/// The depth-edge test: the halves of the patch (left, right, top, bottom) each find their
/// own disparity near the whole patch's match (`offset`); on one surface they agree,
/// across a depth edge (a corner made by a nearer surface's outline over a farther one)
/// they do not, and the corner's depth belongs to neither surface. `max_px` 0: no test.
bool atDepthEdge(const PatchCosts& costs, double offset, double max_px) {
  if (max_px <= 0.0) return false;
  for (std::size_t half = 1; half <= 4; ++half) {
    const std::optional<double> h = subPixelMinimum(costs.cost[half].data(), kEdgeShift);
    if (!h || std::abs(*h - offset) > max_px) return true;
  }
  return false;
}

}  // namespace

void OrbStereoExtractor::matchStereo(StereoFeatures& out, const sensors::Image8& right) const {
  CLB_CHECK(!out.matching_left.empty(), "stereo match of features without their left image");
  const cv::Mat& L = out.matching_left;
  const cv::Mat R = prepared(right);
  out.right_x.assign(out.keypoints.size(), -1.0f);
  out.depth.assign(out.keypoints.size(), -1.0f);
  out.matched = 0;
  const double bf = camera_.fx() * camera_.baseline;
  const int r = params_.patch_radius_px;
  const int step = params_.row_search_step_px;
  const int margin = r + kEdgeShift;  // the half-patch test looks this far beyond the scan's best
  // the scan's samples: every `step`-th pixel of the patch in both directions
  std::vector<int> offsets;  // dy * stride + dx in the right image
  std::vector<int> a;
  std::vector<double> cost;
  std::vector<std::int32_t> ssd, sum_b;  // per disparity, d_hi first
  const int stride = static_cast<int>(R.step[0]);
  for (std::size_t i = 0; i < out.keypoints.size(); ++i) {
    const cv::KeyPoint& kl = out.keypoints[i];
    const int xl = static_cast<int>(std::lround(kl.pt.x)),
              y = static_cast<int>(std::lround(kl.pt.y));
    if (xl < margin || xl >= L.cols - margin || y < r || y >= L.rows - r) continue;
    // the left patch's samples, once
    a.clear();
    offsets.clear();
    long sum_a = 0;
    for (int dy = -r; dy <= r; dy += step) {
      const std::uint8_t* row = L.ptr<std::uint8_t>(y + dy);
      for (int dx = -r; dx <= r; dx += step) {
        a.push_back(row[xl + dx]);
        sum_a += row[xl + dx];
        offsets.push_back(dy * stride + dx);
      }
    }
    const double n = static_cast<double>(a.size());
    // the scan: zero-mean SSD of the samples at every integer disparity,
    // sum (a - b)^2 - (sum a - sum b)^2 / n
    const int d_lo = std::max(0, static_cast<int>(std::floor(params_.min_disparity_px)));
    const int d_hi = std::min(static_cast<int>(std::ceil(params_.max_disparity_px)), xl - margin);
    if (d_hi - d_lo < 3) continue;
    // sample by sample over all disparities at once: the right pixels of one sample at
    // disparities d_hi .. d_lo are contiguous, so the inner loop runs over memory in order
    // (and vectorizes); the sums are integers (at most 64 x 255^2), so the order of the
    // additions changes no bit of the cost
    const int disparities = d_hi - d_lo + 1;
    ssd.assign(static_cast<std::size_t>(disparities), 0);
    sum_b.assign(static_cast<std::size_t>(disparities), 0);
    const std::uint8_t* centre = R.ptr<std::uint8_t>(y) + xl;
    for (std::size_t m = 0; m < a.size(); ++m) {
      const int am = a[m];
      const std::uint8_t* p = centre + offsets[m] - d_hi;  // p[j]: disparity d_hi - j
      std::int32_t* ssd_j = ssd.data();
      std::int32_t* sum_j = sum_b.data();
      for (int j = 0; j < disparities; ++j) {
        const std::int32_t b = p[j];
        const std::int32_t e = am - b;
        ssd_j[j] += e * e;
        sum_j[j] += b;
      }
    }
    cost.assign(static_cast<std::size_t>(disparities), 0.0);
    for (int d = d_lo; d <= d_hi; ++d) {
      const auto j = static_cast<std::size_t>(d_hi - d);
      const double mean_diff = static_cast<double>(sum_a - sum_b[j]);
      cost[static_cast<std::size_t>(d - d_lo)] =
          static_cast<double>(ssd[j]) - mean_diff * mean_diff / n;
    }
    const auto best_it = std::min_element(cost.begin(), cost.end());
    const int best = static_cast<int>(best_it - cost.begin());
    if (best == 0 || best == static_cast<int>(cost.size()) - 1)
      continue;  // on the border of the range
    // uniqueness: the least cost more than 2 px from the best (repetitive texture, flat walls)
    double second = std::numeric_limits<double>::infinity();
    for (int k = 0; k < static_cast<int>(cost.size()); ++k) {
      if (std::abs(k - best) > 2) second = std::min(second, cost[static_cast<std::size_t>(k)]);
    }
    if (*best_it > params_.uniqueness_ratio * second) continue;
    // refinement with the whole patch within +-2 px of the scan's best, sub-pixel by a parabola
    const int xr0 = xl - (d_lo + best);
    const PatchCosts costs = patchCosts(L, R, xl, y, xr0, r);
    const std::optional<double> offset =
        subPixelMinimum(costs.cost[0].data() + (kEdgeShift - kRefineShift), kRefineShift);
    if (!offset) continue;
    if (atDepthEdge(costs, *offset, params_.max_half_disparity_px)) continue;
    // the patch is centred on the rounded keypoint; the surface's disparity is the same at the
    // keypoint
    const double disparity = static_cast<double>(xl - xr0) - *offset;
    if (disparity < params_.min_disparity_px || disparity > params_.max_disparity_px) continue;
    out.right_x[i] = static_cast<float>(kl.pt.x - disparity);
    out.depth[i] = static_cast<float>(bf / disparity);
    ++out.matched;
  }
}

StereoFeatures OrbStereoExtractor::extract(const sensors::Image8& left,
                                           const sensors::Image8& right) const {
  StereoFeatures out = detectLeft(left);
  matchStereo(out, right);
  return out;
}

StereoFeatures OrbStereoExtractor::detectLeft(const sensors::Image8& left) const {
  StereoFeatures out;
  out.matching_left = prepared(left);
  out.keypoints = detect(detectionImage(out.matching_left), out.descriptors);
  out.right_x.assign(out.keypoints.size(), -1.0f);
  out.depth.assign(out.keypoints.size(), -1.0f);
  return out;
}

}  // namespace clb::estimation::orb
