// The stereo KLT tracker on synthetic images of known motion: an analytic texture of
// Gaussian blobs sampled exactly at shifted or rotated pixel positions, so the true
// position of every feature in every image is known to the rounding of the grey levels.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <map>
#include <string>

#include "clbench/config/config.hpp"
#include "clbench/core/error.hpp"
#include "clbench/estimation/klt/stereo_tracker.hpp"

namespace clb::estimation::klt {
namespace {

/// A smooth random texture: grey 128 plus Gaussian blobs, evaluated at any real point.
class BlobTexture {
 public:
  explicit BlobTexture(std::uint64_t seed) : cells_(static_cast<std::size_t>(kCols * kRows)) {
    Rng rng(seed);
    for (int k = 0; k < 1400; ++k) {
      const Blob b{rng.uniform(-80, 400), rng.uniform(-80, 320), rng.uniform(2.0, 5.0),
                   (rng.uniform() < 0.5 ? -1.0 : 1.0) * rng.uniform(40, 90)};
      cells_[cellIndex(cell(b.x), cell(b.y))].push_back(b);
    }
  }
  double value(double x, double y) const {
    double v = 128.0;
    const int cx = cell(x), cy = cell(y);
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if (cx + dx < 0 || cy + dy < 0 || cx + dx >= kCols || cy + dy >= kRows) continue;
        for (const Blob& b : cells_[cellIndex(cx + dx, cy + dy)]) {
          const double r2 = (x - b.x) * (x - b.x) + (y - b.y) * (y - b.y);
          v += b.amplitude * std::exp(-0.5 * r2 / (b.sigma * b.sigma));
        }
      }
    }
    return v;
  }

 private:
  struct Blob {
    double x, y, sigma, amplitude;
  };
  // cells of 16 px (>= 3 sigma: farther blobs are negligible) over [-128, 512) x [-128, 448)
  static constexpr double kCell = 16.0;
  static constexpr int kCols = 40, kRows = 36, kOffset = 8;
  static int cell(double t) { return static_cast<int>(std::floor(t / kCell)) + kOffset; }
  static std::size_t cellIndex(int cx, int cy) { return static_cast<std::size_t>(cy * kCols + cx); }
  std::vector<std::vector<Blob>> cells_;
};

sensors::CameraParams smallCamera() {
  sensors::CameraParams c;
  c.width = 320;
  c.height = 240;
  c.intrinsics = Eigen::Vector4d(200.0, 200.0, 160.0, 120.0);
  return c;
}

/// The image whose pixel p shows the texture at `source(p)`; `flat(p)` pixels are grey.
sensors::Image8 renderImage(const BlobTexture& tex, const std::function<Vec2(const Vec2&)>& source,
                            const std::function<bool(const Vec2&)>& flat = {}) {
  const sensors::CameraParams c = smallCamera();
  sensors::Image8 img{c.width, c.height,
                      std::vector<std::uint8_t>(static_cast<std::size_t>(c.width * c.height))};
  for (int y = 0; y < c.height; ++y) {
    for (int x = 0; x < c.width; ++x) {
      const Vec2 p(x, y);
      const double v = flat && flat(p) ? 128.0 : [&] {
        const Vec2 s = source(p);
        return tex.value(s.x(), s.y());
      }();
      img.pixels[static_cast<std::size_t>(y * c.width + x)] =
          static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
    }
  }
  return img;
}

sensors::Image8 shifted(const BlobTexture& tex, const Vec2& shift) {
  return renderImage(tex, [&](const Vec2& p) { return Vec2(p - shift); });
}

std::map<std::uint64_t, FeatureObservation> byId(const TrackedFrame& f) {
  std::map<std::uint64_t, FeatureObservation> m;
  for (const FeatureObservation& o : f.features) m[o.id] = o;
  return m;
}

const Mat3 kIdentity = Mat3::Identity();

/// The defaults with a lower corner floor: the synthetic images have no pixel noise.
KltParams noiseFreeParams() {
  KltParams p;
  p.min_eigenvalue = 1e-4;
  return p;
}

TEST(KltTracker, FrameToFrameShiftIsRecoveredSubPixel) {
  const BlobTexture tex(1);
  const Vec2 shift(2.3, -1.6);
  const sensors::Image8 a = shifted(tex, Vec2::Zero()), b = shifted(tex, shift);
  // with the rotation (identity): two-point RANSAC; without: fundamental-matrix RANSAC;
  // with the forward-backward check (1 px) and without it (forward_backward_px 0)
  for (const double forward_backward_px : {1.0, 0.0}) {
    for (const Mat3* R : {&kIdentity, static_cast<const Mat3*>(nullptr)}) {
      KltParams params = noiseFreeParams();
      params.forward_backward_px = forward_backward_px;
      StereoKltTracker tracker(params, smallCamera());
      const TrackedFrame f0 = tracker.track(a, a, nullptr);
      ASSERT_GE(f0.features.size(), 120u);
      EXPECT_EQ(f0.stats.added, static_cast<int>(f0.features.size()));
      const TrackedFrame f1 = tracker.track(b, b, R);
      EXPECT_GE(f1.stats.tracked, static_cast<int>(0.9 * static_cast<double>(f0.features.size())));
      EXPECT_FALSE(f1.stats.rotation_only);
      const auto first = byId(f0);
      std::vector<double> errors;
      for (const FeatureObservation& o : f1.features) {
        if (o.track_length < 2) continue;
        errors.push_back((o.left_px - first.at(o.id).left_px - shift).norm());
      }
      ASSERT_EQ(static_cast<int>(errors.size()), f1.stats.tracked);
      std::sort(errors.begin(), errors.end());
      EXPECT_LT(errors[errors.size() / 2], 0.05);
      EXPECT_LT(errors.back(), 0.25);
    }
  }
}

TEST(KltTracker, StereoMatchRecoversTheDisparity) {
  const BlobTexture tex(2);
  const double disparity = 17.4;  // right image: every point at x - disparity
  StereoKltTracker tracker(noiseFreeParams(), smallCamera());
  const TrackedFrame f =
      tracker.track(shifted(tex, Vec2::Zero()), shifted(tex, Vec2(-disparity, 0.0)), nullptr);
  ASSERT_GE(f.features.size(), 120u);
  std::vector<double> errors;
  for (const FeatureObservation& o : f.features) {
    // a point near the left border has no counterpart inside the right image
    if (!o.has_right) {
      EXPECT_LT(o.left_px.x(), disparity + 11.0) << "id " << o.id;
      continue;
    }
    errors.push_back((o.right_px - o.left_px + Vec2(disparity, 0.0)).norm());
  }
  EXPECT_EQ(static_cast<int>(errors.size()), f.stats.stereo_matched);
  EXPECT_GE(errors.size(), 0.9 * static_cast<double>(f.features.size()));
  std::sort(errors.begin(), errors.end());
  EXPECT_LT(errors[errors.size() / 2], 0.05);
  EXPECT_LT(errors.back(), 0.25);
}

TEST(KltTracker, StereoRejectsRowOffsetsAndNegativeDisparity) {
  const BlobTexture tex(3);
  StereoKltTracker tracker(noiseFreeParams(), smallCamera());
  const sensors::Image8 left = shifted(tex, Vec2::Zero());
  // right image moved down by 3 px: violates the rectified rows
  EXPECT_EQ(tracker.track(left, shifted(tex, Vec2(-10.0, 3.0)), nullptr).stats.stereo_matched, 0);
  tracker.reset();
  // right image to the right of the left one: negative disparity
  EXPECT_EQ(tracker.track(left, shifted(tex, Vec2(5.0, 0.0)), nullptr).stats.stereo_matched, 0);
}

TEST(KltTracker, IdsPersistAndEmptyCellsAreFilled) {
  const BlobTexture tex(4);
  KltParams params = noiseFreeParams();
  params.max_features = 240;  // 5 per cell of the 8 x 6 grid
  StereoKltTracker tracker(params, smallCamera());
  const auto identity = [](const Vec2& p) { return p; };
  const sensors::Image8 half =
      renderImage(tex, identity, [](const Vec2& p) { return p.x() >= 160.0; });
  const sensors::Image8 full = renderImage(tex, identity);
  const TrackedFrame f0 = tracker.track(half, half, nullptr);
  ASSERT_GE(f0.features.size(), 60u);
  std::uint64_t max_id = 0;
  for (const FeatureObservation& o : f0.features) {
    EXPECT_LT(o.left_px.x(), 165.0);
    EXPECT_EQ(o.track_length, 1);
    max_id = std::max(max_id, o.id);
  }
  const TrackedFrame f1 = tracker.track(full, full, &kIdentity);
  EXPECT_TRUE(f1.stats.rotation_only);  // nothing moved
  const auto before = byId(f0);
  std::map<int, int> right_cells;  // grid cell -> new features
  int persisted = 0;
  for (const FeatureObservation& o : f1.features) {
    const auto it = before.find(o.id);
    if (it != before.end()) {
      ++persisted;
      EXPECT_EQ(o.track_length, 2);
      // the image did not change left of the edge (a window across it sees new texture)
      if (it->second.left_px.x() < 160.0 - 11.0) {
        EXPECT_LT((o.left_px - it->second.left_px).norm(), 0.05) << "id " << o.id;
      }
    } else {
      EXPECT_GT(o.id, max_id);
      EXPECT_EQ(o.track_length, 1);
      EXPECT_GE(o.left_px.x(), 150.0) << "new feature in a full cell";
      ++right_cells[static_cast<int>(o.left_px.y() / 40.0) * 8 +
                    static_cast<int>(o.left_px.x() / 40.0)];
    }
  }
  EXPECT_GE(persisted, static_cast<int>(0.95 * static_cast<double>(f0.features.size())));
  EXPECT_EQ(f1.stats.tracked, persisted);
  EXPECT_EQ(f1.stats.added, static_cast<int>(f1.features.size()) - persisted);
  // every cell of the newly textured half has new features
  for (int row = 0; row < 6; ++row) {
    for (int col = 4; col < 8; ++col)
      EXPECT_GE(right_cells[row * 8 + col], 1) << "cell " << col << "," << row;
  }
  // increasing ids in the output
  for (std::size_t i = 1; i < f1.features.size(); ++i)
    EXPECT_LT(f1.features[i - 1].id, f1.features[i].id);
}

/// Frame b: the texture moved by `shift`, except inside `box` where it moved by `other`.
sensors::Image8 withMovingBox(const BlobTexture& tex, const Vec2& shift, const Vec2& other) {
  return renderImage(tex, [&](const Vec2& p) {
    const bool inside = p.x() >= 190 && p.x() < 290 && p.y() >= 50 && p.y() < 150;
    return Vec2(p - (inside ? other : shift));
  });
}

// Two-point RANSAC only: two image translations are both explained by one affine
// fundamental matrix (a x2 + b y2 + c x1 + d y1 + e = 0 has room for both), so the
// fundamental-matrix path cannot reject the box; with the rotation known, the translation
// direction must be the same for all points and it can.
TEST(KltTracker, TracksOfAMovingObjectAreRejected) {
  const BlobTexture tex(5);
  const Vec2 shift(3.0, 0.0), other(-3.0, 4.0);
  {
    StereoKltTracker tracker(noiseFreeParams(), smallCamera());
    const TrackedFrame f0 =
        tracker.track(shifted(tex, Vec2::Zero()), shifted(tex, Vec2::Zero()), nullptr);
    const sensors::Image8 b = withMovingBox(tex, shift, other);
    const TrackedFrame f1 = tracker.track(b, b, &kIdentity);
    const auto first = byId(f0);
    int inside_before = 0;
    for (const FeatureObservation& o : f0.features) {
      const Vec2& p = o.left_px;
      inside_before += p.x() >= 205 && p.x() < 275 && p.y() >= 65 && p.y() < 135 ? 1 : 0;
    }
    ASSERT_GE(inside_before, 8);
    EXPECT_GE(f1.stats.rejected_ransac, inside_before);
    int tracked = 0;
    for (const FeatureObservation& o : f1.features) {
      if (o.track_length < 2) continue;
      ++tracked;
      // a window straddling the box edge sees both motions; along the epipolar line
      // (here horizontal) the RANSAC cannot tell, so only clear-of-the-box tracks are checked
      const Vec2& p = first.at(o.id).left_px;
      if (p.x() >= 178 && p.x() < 302 && p.y() >= 38 && p.y() < 162) continue;
      EXPECT_LT((o.left_px - p - shift).norm(), 0.25) << "id " << o.id << " at " << p.transpose();
    }
    EXPECT_GE(tracked, static_cast<int>(0.6 * static_cast<double>(f0.features.size())));
  }
}

TEST(KltTracker, RotationPredictionFollowsAFastTurn) {
  const BlobTexture tex(6);
  const sensors::CameraParams camera = smallCamera();
  // the camera yaws by 0.1 rad about its y axis: features move ~20 px, too far for
  // Lucas-Kanade without a pyramid unless the prediction brings them close
  const Mat3 R_cprev_ccur = expSO3(Vec3(0.0, 0.1, 0.0));
  Mat3 K;
  K << camera.fx(), 0, camera.cx(), 0, camera.fy(), camera.cy(), 0, 0, 1;
  const Mat3 H_prev_cur = K * R_cprev_ccur * K.inverse();  // current pixel -> previous pixel
  const sensors::Image8 a = shifted(tex, Vec2::Zero());
  const sensors::Image8 b = renderImage(
      tex, [&](const Vec2& p) { return Vec2((H_prev_cur * p.homogeneous()).hnormalized()); });
  KltParams params = noiseFreeParams();
  params.pyramid_levels = 0;
  int correct[2] = {0, 0};
  std::vector<double> predicted_errors;
  int visible = 0;  // features whose window stays inside the image after the turn
  for (const bool predict : {true, false}) {
    StereoKltTracker tracker(params, camera);
    const TrackedFrame f0 = tracker.track(a, a, nullptr);
    visible = 0;
    for (const FeatureObservation& o : f0.features) {
      const Vec2 p = (H_prev_cur.inverse() * o.left_px.homogeneous()).hnormalized();
      visible +=
          p.x() >= 10 && p.y() >= 10 && p.x() <= camera.width - 11 && p.y() <= camera.height - 11
              ? 1
              : 0;
    }
    const TrackedFrame f1 = tracker.track(b, b, predict ? &R_cprev_ccur : nullptr);
    const auto first = byId(f0);
    for (const FeatureObservation& o : f1.features) {
      if (o.track_length < 2) continue;
      const Vec2 truth =
          (H_prev_cur.inverse() * first.at(o.id).left_px.homogeneous()).hnormalized();
      const double error = (o.left_px - truth).norm();
      if (predict) predicted_errors.push_back(error);
      correct[predict ? 0 : 1] += error < 0.5 ? 1 : 0;
    }
  }
  // the warp scales the patches by up to ~10 %, which a translation-only window matches
  // to a few tenths of a pixel
  EXPECT_GE(correct[0], static_cast<int>(0.8 * visible));
  EXPECT_LT(correct[1], correct[0] / 4);
  std::sort(predicted_errors.begin(), predicted_errors.end());
  EXPECT_LT(predicted_errors[predicted_errors.size() / 2], 0.15);
  EXPECT_LT(predicted_errors[predicted_errors.size() * 9 / 10], 0.4);
  std::printf("prediction: %d of %d within 0.5 px (median %.3f px), without: %d\n", correct[0],
              visible, predicted_errors[predicted_errors.size() / 2], correct[1]);
}

std::uint64_t hashFrames(const std::vector<TrackedFrame>& frames) {
  std::string bytes;
  const auto put = [&](const auto& value) {
    bytes.append(reinterpret_cast<const char*>(&value), sizeof(value));
  };
  for (const TrackedFrame& f : frames) {
    for (const FeatureObservation& o : f.features) {
      put(o.id);
      put(o.left_px.x());
      put(o.left_px.y());
      put(o.right_px.x());
      put(o.right_px.y());
      put(o.has_right);
      put(o.track_length);
    }
    put(f.stats.rejected_ransac);
  }
  return stableHash(bytes);
}

TEST(KltTracker, DeterministicForTheSameInputAndSeed) {
  const BlobTexture tex(7);
  std::vector<sensors::Image8> left, right;
  for (int k = 0; k < 4; ++k) {
    left.push_back(withMovingBox(tex, Vec2(1.5 * k, 0.4 * k), Vec2(-2.0 * k, 2.0 * k)));
    right.push_back(
        withMovingBox(tex, Vec2(1.5 * k - 9.0, 0.4 * k), Vec2(-2.0 * k - 9.0, 2.0 * k)));
  }
  const auto run = [&] {
    StereoKltTracker tracker(noiseFreeParams(), smallCamera(), Rng(11));
    std::vector<TrackedFrame> frames;
    for (std::size_t k = 0; k < left.size(); ++k)
      frames.push_back(tracker.track(left[k], right[k], &kIdentity));
    return frames;
  };
  const std::vector<TrackedFrame> a = run(), b = run();
  EXPECT_GT(a.back().stats.rejected_ransac, 0);
  EXPECT_GT(a.back().stats.stereo_matched, 100);
  EXPECT_EQ(hashFrames(a), hashFrames(b));
}

TEST(KltTracker, StereoMatchFollowsAChangingDisparity) {
  // a matched feature starts its next match at the previous disparity moved with the left
  // point, which needs fewer pyramid levels: the match must still follow a disparity change
  const BlobTexture tex(8);
  StereoKltTracker tracker(noiseFreeParams(), smallCamera());
  const double d0 = 17.4, d1 = 21.1;  // px
  const Vec2 shift(1.7, 0.6);
  const TrackedFrame f0 =
      tracker.track(shifted(tex, Vec2::Zero()), shifted(tex, Vec2(-d0, 0.0)), nullptr);
  const TrackedFrame f1 =
      tracker.track(shifted(tex, shift), shifted(tex, shift - Vec2(d1, 0.0)), &kIdentity);
  const auto first = byId(f0);
  std::vector<double> errors;
  int rematched = 0, matched_before = 0;
  for (const FeatureObservation& o : f1.features) {
    if (o.track_length < 2 || !first.at(o.id).has_right) continue;
    ++matched_before;
    if (!o.has_right) continue;
    ++rematched;
    errors.push_back((o.right_px - o.left_px + Vec2(d1, 0.0)).norm());
  }
  ASSERT_GE(matched_before, 100);
  EXPECT_GE(rematched, static_cast<int>(0.95 * matched_before));
  std::sort(errors.begin(), errors.end());
  EXPECT_LT(errors[errors.size() / 2], 0.05);
  EXPECT_LT(errors.back(), 0.25);
}

TEST(KltTracker, AfterResetTheOutputEqualsAFreshTrackers) {
  // the tracker reuses its pyramid and detector buffers from frame to frame: nothing of an
  // earlier sequence may leak into a new one (only the ids keep increasing)
  const BlobTexture tex(9), other(10);
  const sensors::Image8 a = shifted(tex, Vec2::Zero()), b = shifted(tex, Vec2(1.2, -0.7));
  const sensors::Image8 a_right = shifted(tex, Vec2(-9.0, 0.0)),
                        b_right = shifted(tex, Vec2(-7.8, -0.7));
  const auto run = [&](StereoKltTracker& tracker) {
    std::vector<TrackedFrame> frames;
    frames.push_back(tracker.track(a, a_right, nullptr));
    frames.push_back(tracker.track(b, b_right, &kIdentity));
    return frames;
  };
  StereoKltTracker fresh(noiseFreeParams(), smallCamera(), Rng(3));
  const std::vector<TrackedFrame> expected = run(fresh);
  StereoKltTracker used(noiseFreeParams(), smallCamera(), Rng(3));
  const sensors::Image8 c = shifted(other, Vec2::Zero());
  const std::uint64_t first_id = used.track(c, c, nullptr).features.size();  // no RANSAC ran
  used.reset();
  const std::vector<TrackedFrame> got = run(used);
  ASSERT_EQ(got.size(), expected.size());
  for (std::size_t k = 0; k < got.size(); ++k) {
    ASSERT_EQ(got[k].features.size(), expected[k].features.size()) << "frame " << k;
    EXPECT_EQ(got[k].stats.added, expected[k].stats.added);
    EXPECT_EQ(got[k].stats.stereo_matched, expected[k].stats.stereo_matched);
    EXPECT_EQ(got[k].stats.rejected_ransac, expected[k].stats.rejected_ransac);
    for (std::size_t i = 0; i < got[k].features.size(); ++i) {
      const FeatureObservation &g = got[k].features[i], &e = expected[k].features[i];
      EXPECT_EQ(g.id, e.id + first_id);
      EXPECT_EQ(g.left_px, e.left_px);
      EXPECT_EQ(g.right_px, e.right_px);
      EXPECT_EQ(g.has_right, e.has_right);
      EXPECT_EQ(g.track_length, e.track_length);
    }
  }
}

/// Blob texture left of x = 160; right of it a straight vertical step (70 | 190 grey at x =
/// 240) with Gaussian pixel noise of 6 grey levels (the renderer's is 2 % of 255): noise makes the
/// edge's smaller eigenvalue a corner's, so only the eigenvalue ratio tells it from one.
sensors::Image8 textureAndNoisyEdge(const BlobTexture& tex) {
  sensors::Image8 img = renderImage(tex, [](const Vec2& p) { return p; });
  Rng noise(11);
  for (int y = 0; y < img.height; ++y) {
    for (int x = 160; x < img.width; ++x) {
      const double v = (x < 240 ? 70.0 : 190.0) + 6.0 * noise.gaussian();
      img.pixels[static_cast<std::size_t>(y * img.width + x)] =
          static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
    }
  }
  return img;
}

TEST(KltTracker, CornersOnAStraightEdgeAreRefused) {
  const BlobTexture tex(4);
  const sensors::Image8 img = textureAndNoisyEdge(tex);
  const auto count = [&](double min_corner_ratio) {
    KltParams params;  // the default corner floor: the edge's noise passes it
    params.min_corner_ratio = min_corner_ratio;
    StereoKltTracker tracker(params, smallCamera());
    std::pair<int, int> n{0, 0};  // (on the edge, on the texture)
    for (const FeatureObservation& o : tracker.track(img, img, nullptr).features) {
      if (std::abs(o.left_px.x() - 239.5) < 4.0) ++n.first;
      if (o.left_px.x() < 150.0) ++n.second;
    }
    return n;
  };
  const auto [edge_without, texture_without] = count(0.0);
  const auto [edge_with, texture_with] = count(KltParams{}.min_corner_ratio);
  EXPECT_GE(edge_without, 5);  // without the test the edge is full of "corners"
  EXPECT_EQ(edge_with, 0);
  EXPECT_GE(texture_with, texture_without * 3 / 4);  // the blobs' corners stay
  EXPECT_GE(texture_with, 20);
}

TEST(KltParams, ConfigRulesAreChecked) {
  KltParams params, bad;
  EXPECT_THROW(config::loadText("window_px: 20\n", "test", bad), ConfigError);
  bad = KltParams{};
  EXPECT_THROW(config::loadText("max_disparity_px: 0.1\n", "test", bad), ConfigError);
  config::loadText("max_features: 150\n", "test", params);
  EXPECT_EQ(params.max_features, 150);
  params.window_px = 4;
  EXPECT_THROW(StereoKltTracker(params, smallCamera()), InvalidArgument);
}

}  // namespace
}  // namespace clb::estimation::klt
