#include "clbench/estimation/direct/stereo_points.hpp"

#include <cmath>

#include <opencv2/imgproc.hpp>

namespace clb::estimation::direct {

StereoDetector::StereoDetector(const sensors::CameraParams& camera, const StereoOptions& options)
    : camera_(camera), options_(options) {
  cols_ = (camera.width + options.cell_px - 1) / options.cell_px;
  rows_ = (camera.height + options.cell_px - 1) / options.cell_px;
}

std::vector<StereoFeature> StereoDetector::detect(const cv::Mat& left0, const cv::Mat& left1,
                                                  const cv::Mat& right0, const cv::Mat& right1,
                                                  const std::vector<bool>& occupied) {
  cv::cornerMinEigenVal(left1, score_, 3, 3);
  // OpenCV scales 8-bit Sobel derivatives by 1 / (4 * 3 * 255) and sums the 3 x 3 block: a
  // ramp of g gray levels per px gives 9 (8 g / 3060)^2; this turns the score into the
  // smaller eigenvalue of the block's mean structure tensor, in (gray levels / px)^2
  constexpr double kToGray2 = 1.0 / (9.0 * (8.0 / 3060.0) * (8.0 / 3060.0));
  score_ *= kToGray2;
  const int half_cell = options_.cell_px / 2;
  constexpr int kBorder = 8;  // level-0 px kept clear of the image edge
  std::vector<StereoFeature> out;
  for (int r = 0; r < rows_; ++r) {
    for (int c = 0; c < cols_; ++c) {
      if (occupied[static_cast<std::size_t>(r * cols_ + c)]) continue;
      float best = static_cast<float>(options_.min_corner_score);
      int bx = -1, by = -1;
      for (int y = r * half_cell; y < std::min((r + 1) * half_cell, score_.rows); ++y) {
        const float* row = score_.ptr<float>(y);
        for (int x = c * half_cell; x < std::min((c + 1) * half_cell, score_.cols); ++x) {
          if (row[x] > best && 2 * x >= kBorder && 2 * y >= kBorder &&
              2 * x < left0.cols - kBorder && 2 * y < left0.rows - kBorder) {
            best = row[x];
            bx = x;
            by = y;
          }
        }
      }
      if (bx < 0) continue;
      out.push_back(
          {Vec2(2.0 * bx, 2.0 * by), matchRow(left0, right0, left1, right1, 2 * bx, 2 * by)});
    }
  }
  return out;
}

namespace {

/// ZNCC of the (2r+1)^2 patches of `left` at (x, y) and `right` at (x - d, y); -2 when
/// either is flat. Precondition: both patches inside their images.
double zncc(const cv::Mat& left, const cv::Mat& right, int x, int y, int d, int r) {
  double sl = 0, sr = 0, sll = 0, srr = 0, slr = 0;
  for (int dy = -r; dy <= r; ++dy) {
    const std::uint8_t* lp = left.ptr<std::uint8_t>(y + dy) + x;
    const std::uint8_t* rp = right.ptr<std::uint8_t>(y + dy) + x - d;
    for (int dx = -r; dx <= r; ++dx) {
      const double a = lp[dx], b = rp[dx];
      sl += a;
      sr += b;
      sll += a * a;
      srr += b * b;
      slr += a * b;
    }
  }
  const double n = (2 * r + 1) * (2 * r + 1);
  const double vl = sll - sl * sl / n, vr = srr - sr * sr / n;
  if (vl < n * 1.0 || vr < n * 1.0) return -2.0;  // flatter than one gray level
  return (slr - sl * sr / n) / std::sqrt(vl * vr);
}

}  // namespace

double StereoDetector::matchRow(const cv::Mat& left0, const cv::Mat& right0, const cv::Mat& left1,
                                const cv::Mat& right1, int x, int y) const {
  // coarse: the whole disparity range on level 1, where the pixel noise is a quarter
  constexpr int kR1 = 3, kR0 = 4;
  const int x1 = x / 2, y1 = y / 2;
  if (y1 < kR1 || y1 >= left1.rows - kR1 || x1 < kR1 || x1 >= left1.cols - kR1) return -1.0;
  if (y < kR0 || y >= left0.rows - kR0 || x < kR0 || x >= left0.cols - kR0) return -1.0;
  const int d_max =
      std::min(static_cast<int>(std::ceil(options_.max_disparity_px / 2.0)), x1 - kR1);
  if (d_max < 3) return -1.0;
  double best = -2.0;
  int best_d = -1;
  zncc_.assign(static_cast<std::size_t>(d_max + 1), -2.0);
  for (int d = 0; d <= d_max; ++d) {
    const double z = zncc(left1, right1, x1, y1, d, kR1);
    zncc_[static_cast<std::size_t>(d)] = z;
    if (z > best) {
      best = z;
      best_d = d;
    }
  }
  if (best < options_.min_zncc) return -1.0;
  double second = -2.0;
  for (int d = 0; d <= d_max; ++d) {
    if (std::abs(d - best_d) > 2) second = std::max(second, zncc_[static_cast<std::size_t>(d)]);
  }
  if (1.0 - best > 0.5 * (1.0 - second))
    return -1.0;  // an almost-as-good match elsewhere on the row
  // fine: +-2 px around it on level 0, and the parabola through the peak's neighbours
  const int lo = std::max(1, 2 * best_d - 2), hi = std::min(2 * best_d + 2, x - kR0 - 1);
  if (hi <= lo) return -1.0;
  double fine_best = -2.0;
  int fd = -1;
  for (int d = lo; d <= hi; ++d) {
    const double z = zncc(left0, right0, x, y, d, kR0);
    if (z > fine_best) {
      fine_best = z;
      fd = d;
    }
  }
  if (fd <= lo || fd >= hi) return -1.0;  // the peak is not inside the searched window
  const double zm = zncc(left0, right0, x, y, fd - 1, kR0),
               zp = zncc(left0, right0, x, y, fd + 1, kR0);
  const double den = zm - 2.0 * fine_best + zp;
  const double disparity = fd + (den < 0.0 ? std::clamp(0.5 * (zm - zp) / den, -0.5, 0.5) : 0.0);
  if (disparity < options_.min_disparity_px || disparity > options_.max_disparity_px) return -1.0;
  return camera_.fx() * camera_.baseline / disparity;
}

}  // namespace clb::estimation::direct
