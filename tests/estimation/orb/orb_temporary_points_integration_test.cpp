// How the last frame's stereo points that are not map points (temporary points) join the
// projection search under a matching budget (OrbParams::temporary_points), on rendered
// office frames: `always` lets them take budget places the map could fill, `fallback`
// matches them only after every map point, `off` never.
#include <gtest/gtest.h>

#include <numeric>
#include <vector>

#include "clbench/core/random.hpp"
#include "clbench/estimation/orb/orb_slam.hpp"
#include "clbench/sensors/camera.hpp"
#include "estimation/rendered_office.hpp"

namespace clb::estimation::orb {
namespace {

constexpr int kBudget = 60;

struct FrameCounts {
  int matched = 0;
  int temporary = 0;  ///< of the matched
  bool tracked = false;
};

/// 45 frames down s1's first corridor at 3 cm per frame with the exact prediction, under a
/// budget of 60 matches. The selector takes the candidates last first: the temporary points,
/// listed after the map's, come first, as the log-det selection often ranks them (fresh,
/// near, well triangulated); the policy decides whether they keep that place.
std::vector<FrameCounts> drive(TemporaryPoints policy) {
  const testing::RenderedOffice scene;
  OrbParams p;
  p.temporary_points = policy;
  p.min_inliers = 12;
  p.keyframe_track_ratio = 0.5;
  const CandidateSelector last_first = [](const std::vector<Candidate>& candidates, int budget) {
    std::vector<int> order(static_cast<std::size_t>(budget));
    std::iota(order.rbegin(), order.rend(), static_cast<int>(candidates.size()) - budget);
    return order;
  };
  OrbSlam slam(p, scene.camera, Rng(7), kBudget, last_first, true);
  Rng noise(3);
  std::vector<FrameCounts> out;
  double x = 9.0;
  for (int i = 0; i < 45; ++i, x -= 0.03) {
    const SE3 T = Pose2{x, -5.0, degToRad(180.0)}.toSE3() * sensors::defaultLeftCameraMount();
    const TrackOutcome o =
        slam.process(scene.renderer->renderStereo(T, noise, false), i, T, std::nullopt, [] {});
    out.push_back({o.matched, o.temporary_matched, o.state == TrackState::kTracked});
  }
  return out;
}

int sumTemporary(const std::vector<FrameCounts>& frames) {
  return std::accumulate(frames.begin(), frames.end(), 0,
                         [](int s, const FrameCounts& f) { return s + f.temporary; });
}

TEST(OrbTemporaryPoints, UnderABudgetTheyAreMatchedAlwaysAfterTheMapOrNever) {
  const std::vector<FrameCounts> always = drive(TemporaryPoints::kAlways);
  const std::vector<FrameCounts> fallback = drive(TemporaryPoints::kFallback);
  const std::vector<FrameCounts> off = drive(TemporaryPoints::kOff);
  for (const auto* run : {&always, &fallback, &off}) {
    for (std::size_t i = 1; i < run->size(); ++i) EXPECT_TRUE((*run)[i].tracked) << "frame " << i;
  }
  // always: temporary points ranked first take places in a full budget
  int crowded = 0;
  for (const FrameCounts& f : always) crowded += f.matched == kBudget && f.temporary > 0;
  EXPECT_GT(crowded, 5);
  // fallback: a temporary point is matched only once the map points could not fill the budget
  for (std::size_t i = 0; i < fallback.size(); ++i) {
    const FrameCounts& f = fallback[i];
    if (f.temporary > 0) {
      EXPECT_LT(f.matched - f.temporary, kBudget) << "frame " << i;
    }
  }
  EXPECT_LT(sumTemporary(fallback), sumTemporary(always) / 2);
  EXPECT_EQ(sumTemporary(off), 0);
  std::printf(
      "temporary points matched over %zu frames: always %d, fallback %d, off %d; always with the "
      "budget full %d frames\n",
      always.size(), sumTemporary(always), sumTemporary(fallback), sumTemporary(off), crowded);
}

}  // namespace
}  // namespace clb::estimation::orb
