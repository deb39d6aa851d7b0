// Map merging of the orb design on rendered office frames: tracking is lost (black frames),
// a new start puts a second map where the drifted prediction says the camera is, and when
// that map sees the first one's place again it is moved onto it and the two become one.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>

#include "clbench/core/random.hpp"
#include "clbench/estimation/orb/orb_slam.hpp"
#include "clbench/sensors/camera.hpp"
#include "estimation/rendered_office.hpp"

namespace clb::estimation::orb {
namespace {

SE3 cameraAt(double x, double y, double yaw_deg) {
  return Pose2{x, y, degToRad(yaw_deg)}.toSE3() * sensors::defaultLeftCameraMount();
}

double angleDeg(const SE3& T) { return radToDeg(Eigen::AngleAxisd(T.linear()).angle()); }

/// The drive: 60 frames along -x from s1's start at 3 cm per frame (1 m/s at 30 Hz) with
/// the exact prediction; 20 black frames while the robot turns in place to face the wall
/// on its right, and the prediction (dead reckoning) drifts by kDrift; then lit again,
/// predicted in the drifted world (which each world correction moves, as the fusion
/// filter would), 30 frames turning back and 60 driving on along -x.
const SE3 kDrift = makeSE3(expSO3(Vec3(0.0, 0.0, degToRad(0.5))), Vec3(0.3, -0.2, 0.0));

struct Drive {
  int new_start_at = -1;  ///< lit frame of the new start
  int merged_at = -1;     ///< lit frame whose outcome carried the correction
  int corrections = 0;
  SE3 correction = SE3::Identity();
  double max_error_before_m = 0.0;  ///< tracked position error before the loss
  double max_error_after_m = 0.0;   ///< tracked position error from 10 lit frames after the merge
  int failed_after = 0;             ///< failed frames from then on
  double end_error_m = 0.0;         ///< mean tracked position error over the last 20 frames
  double error_10_m = 0.0;          ///< tracked position error of lit frame 10 (-1: failed)
  int relocalized_keyframes = 0;    ///< lit frames both relocalized and made keyframes
  TrackState first_lit_state = TrackState::kInitializing;
  StageTimes times;
  bool one_map = true;
};

struct Setup {
  bool loop_closure = true;
  bool map_merge = true;
  bool turn_in_the_dark = true;  ///< false: straight on in the dark and after
  bool relocalization = false;   ///< off: the loss must end in a new start
  bool reloc_from_tracking = true;
  double reloc_max_jump_m = OrbParams{}.reloc_max_jump_m;
  double reloc_jump_growth_mps = OrbParams{}.reloc_jump_growth_mps;
  /// > 0: each keyframe's job runs when handed over and is committed after this many more
  /// frames (a mapping resource); 0: in the call (one resource)
  int mapping_hold_frames = 0;
};

/// A mapping resource counted in frames: the job runs when handed over and is committed
/// `hold` frames later; busy until then.
class FrameHeldMapping final : public ReadyMark {
 public:
  explicit FrameHeldMapping(int hold) : hold_(hold) {}
  void ready() override { ++readies; }
  bool mappingBusy() const override { return job_ != nullptr; }
  void startMapping(std::unique_ptr<MappingJob> job) override {
    job_ = std::move(job);
    job_->run();
    held_ = 0;
  }
  /// After each frame's call.
  void frameDone() {
    if (job_ && ++held_ > hold_) {
      job_->commit();
      job_.reset();
    }
  }
  int readies = 0;

 private:
  int hold_;
  int held_ = 0;
  std::unique_ptr<MappingJob> job_;
};

Drive drive(const Setup& setup) {
  const testing::RenderedOffice scene;
  OrbParams p;
  if (!setup.relocalization) p.reloc_min_inliers = 1000000;
  p.loop_closure = setup.loop_closure;
  p.map_merge = setup.map_merge;
  p.reloc_from_tracking = setup.reloc_from_tracking;
  p.reloc_max_jump_m = setup.reloc_max_jump_m;
  p.reloc_jump_growth_mps = setup.reloc_jump_growth_mps;
  // the front end without contrast equalization: on the shared base's equalized image
  // (CLAHE, FAST 8) the first lit frame tracks to a wrong pose near the drifted prediction
  // (0.2 m off at lit frame 10, accepted as tracked), so neither relocalization from
  // tracking nor the merge's 5 cm is reached; docs/estimators/orb.md, "One base"
  p.stereo.contrast_clip = 0.0;
  p.stereo.fast_threshold = 4;
  const double turn = setup.turn_in_the_dark ? 90.0 : 0.0;
  OrbSlam slam(p, scene.camera, Rng(7));
  Rng noise(3);
  int frame = 0;
  FrameHeldMapping held(setup.mapping_hold_frames);
  auto step = [&](const sensors::StereoImages& images, const SE3& T_w_c_predicted) {
    int ready = 0;
    TrackOutcome out;
    if (setup.mapping_hold_frames > 0) {
      held.readies = 0;
      out = slam.process(images, frame++, T_w_c_predicted, std::nullopt, held);
      ready = held.readies;
      held.frameDone();
    } else {
      out = slam.process(images, frame++, T_w_c_predicted, std::nullopt, [&ready] { ++ready; });
    }
    EXPECT_EQ(ready, 1);
    return out;
  };
  Drive d;
  double x = 9.0;
  for (int i = 0; i < 60; ++i, x -= 0.03) {
    const SE3 T = cameraAt(x, -5.0, 180.0);
    const TrackOutcome out = step(scene.renderer->renderStereo(T, noise, false), T);
    EXPECT_NE(out.state, TrackState::kFailed) << "frame " << i;
    if (out.state != TrackState::kFailed)
      d.max_error_before_m =
          std::max(d.max_error_before_m, (out.T_w_c.translation() - T.translation()).norm());
  }
  sensors::StereoImages dark = scene.renderer->renderStereo(cameraAt(x, -5.0, 180.0), noise, false);
  std::fill(dark.left.pixels.begin(), dark.left.pixels.end(), 0);
  std::fill(dark.right.pixels.begin(), dark.right.pixels.end(), 0);
  for (int i = 1; i <= 20; ++i) {
    EXPECT_EQ(step(dark, kDrift * cameraAt(setup.turn_in_the_dark ? x : x -= 0.03, -5.0,
                                           180.0 - turn / 20.0 * i))
                  .state,
              TrackState::kFailed);
  }
  SE3 world = kDrift;  // the estimate's world against the true one
  for (int i = 0; i < 90; ++i) {
    const SE3 T = i < 30 && setup.turn_in_the_dark ? cameraAt(x, -5.0, 90.0 + 3.0 * i)
                                                   : cameraAt(x -= 0.03, -5.0, 180.0);
    const TrackOutcome out = step(scene.renderer->renderStereo(T, noise, false), world * T);
    if (i == 0) d.first_lit_state = out.state;
    if (out.state == TrackState::kRelocalized && out.keyframe) ++d.relocalized_keyframes;
    if (d.new_start_at < 0 && out.keyframe && out.state == TrackState::kFailed) d.new_start_at = i;
    if (out.world_correction) {
      ++d.corrections;
      d.correction = *out.world_correction;
      d.merged_at = i;
      world = *out.world_correction * world;
    }
    if (i == 10)
      d.error_10_m = out.state == TrackState::kFailed
                         ? -1.0
                         : (out.T_w_c.translation() - T.translation()).norm();
    if (i >= 70 && out.state != TrackState::kFailed)
      d.end_error_m += (out.T_w_c.translation() - T.translation()).norm() / 20.0;
    if (d.merged_at >= 0 && i > d.merged_at + 10) {
      if (out.state == TrackState::kFailed) {
        ++d.failed_after;
      } else {
        d.max_error_after_m =
            std::max(d.max_error_after_m, (out.T_w_c.translation() - T.translation()).norm());
      }
    }
  }
  d.times = slam.times();
  for (const KeyFrame& kf : slam.keyframes())
    d.one_map = d.one_map && kf.map == slam.keyframes().front().map;
  return d;
}

TEST(OrbMapMerge, ANewStartMergesOntoTheOldMapWhereItSeesItsPlaceAgain) {
  const Drive d = drive({});
  ASSERT_GE(d.new_start_at, 0) << "no new start";
  ASSERT_EQ(d.corrections, 1) << "the maps were not merged once: " << d.times.merges << " merges, "
                              << d.times.loops << " loops, " << d.times.restarts << " new starts";
  const SE3 left = d.correction * kDrift;  // identity when the correction undoes the drift
  std::printf(
      "new start at lit frame %d, merged at %d: correction off by %.4f m, %.3f deg; tracked within "
      "%.4f m before, %.4f m after\n",
      d.new_start_at, d.merged_at, left.translation().norm(), angleDeg(left), d.max_error_before_m,
      d.max_error_after_m);
  EXPECT_GT(d.merged_at, d.new_start_at);
  EXPECT_LT(left.translation().norm(), 0.05);
  EXPECT_LT(angleDeg(left), 0.5);
  EXPECT_EQ(d.times.merges, 1);
  EXPECT_EQ(d.times.loops, 0);
  EXPECT_EQ(d.times.restarts, 1);
  EXPECT_TRUE(d.one_map);
  // after the merge the camera is tracked in the old map's world, which is the true one
  EXPECT_EQ(d.failed_after, 0);
  // (measured: 0.049 m before the loss, 0.097 m after the merge, up to 2 m on into new ground)
  EXPECT_LT(d.max_error_after_m, 0.15);
  EXPECT_LT(d.end_error_m, 0.15);
}

TEST(OrbMapMerge, AMergeCommittedLaterByTheMappingResourceMovesTheWorldAsWell) {
  // the keyframe jobs are committed 8 frames after they were handed over: the merge's
  // correction comes with the frame after its commit, tracking meanwhile in the new map's
  // drifted world; the prediction (in the caller's world) follows it from that frame on.
  // Which keyframe merges, and how well it aligns, changes with the hold (fewer keyframes
  // while jobs are out): on this drive a hold of 3 frames first merged on a poorer
  // alignment (0.5 m) and needed a second correction, 1, 2, 6 and 8 merged once
  const Drive inline_drive = drive({});
  const Drive d = drive({.mapping_hold_frames = 8});
  ASSERT_GE(d.new_start_at, 0) << "no new start";
  ASSERT_EQ(d.corrections, 1) << d.times.merges << " merges, " << d.times.loops << " loops";
  const SE3 left = d.correction * kDrift;
  std::printf(
      "held jobs: merged at lit frame %d (in the call: %d), correction off by %.4f m, "
      "%.3f deg; tracked within %.4f m after\n",
      d.merged_at, inline_drive.merged_at, left.translation().norm(), angleDeg(left),
      d.max_error_after_m);
  EXPECT_GT(d.merged_at, d.new_start_at);
  EXPECT_LT(left.translation().norm(), 0.08);  // of the 0.36 m drift
  EXPECT_LT(angleDeg(left), 0.5);
  EXPECT_TRUE(d.one_map);
  EXPECT_EQ(d.failed_after, 0);
  EXPECT_LT(d.max_error_after_m, 0.15);
  EXPECT_LT(d.end_error_m, 0.15);
  EXPECT_LT(d.times.keyframes, inline_drive.times.keyframes);  // none while a job is out
}

TEST(OrbMapMerge, WithoutMapMergeTheNewMapStaysInTheDriftedWorld) {
  // map_merge off, and loop_closure off (shipped: both on), which turns the search for old
  // places off and with it the merge that is one of its outcomes
  for (const orb::Setup& setup :
       {orb::Setup{.map_merge = false}, orb::Setup{.loop_closure = false}}) {
    const Drive d = drive(setup);
    ASSERT_GE(d.new_start_at, 0) << "no new start";
    EXPECT_EQ(d.corrections, 0);
    EXPECT_EQ(d.times.merges, 0);
    EXPECT_EQ(d.times.loops, 0);
    EXPECT_EQ(d.times.restarts, 1);
    EXPECT_FALSE(d.one_map);
    // the drift stays (0.36 m)
    std::printf("map_merge %d, loop_closure %d: %.4f m tracked position error at the end\n",
                setup.map_merge, setup.loop_closure, d.end_error_m);
    EXPECT_GT(d.end_error_m, 0.25);
  }
}

TEST(OrbRelocalization, ATrackedPoseFarFromTheDriftedPredictionRelocalizes) {
  // straight on in the dark: lit again, tracking finds the true pose 0.36 m from the
  // drifted prediction, which the quality test refuses (max_prediction_offset_m 0.08 m);
  // with enough inliers and within the relocalization bound it is taken as a
  // relocalization, where the descriptor matching over the whole image finds too little
  const Drive taken =
      drive({.map_merge = false, .turn_in_the_dark = false, .relocalization = true});
  const Drive refused = drive({.map_merge = false,
                               .turn_in_the_dark = false,
                               .relocalization = true,
                               .reloc_from_tracking = false});
  std::printf(
      "lit frame 10 tracked position error: %.3f m relocalized from tracking, %.3f m without\n",
      taken.error_10_m, refused.error_10_m);
  EXPECT_EQ(taken.first_lit_state, TrackState::kRelocalized);
  EXPECT_EQ(taken.times.restarts, 0);
  EXPECT_GE(taken.error_10_m, 0.0);
  EXPECT_LT(taken.error_10_m, 0.1);
  EXPECT_EQ(refused.times.restarts, 1);  // the new start is in the drifted world
  EXPECT_GT(refused.error_10_m, 0.25);
}

TEST(OrbRelocalization, TheBoundGrowsWithTheTimeLost) {
  // the 0.36 m drift after 20 dark frames (0.67 s): beyond a fixed 0.2 m bound, within
  // 0.2 m + 0.5 m/s x 0.67 s
  const Drive fixed = drive({.map_merge = false,
                             .turn_in_the_dark = false,
                             .relocalization = true,
                             .reloc_max_jump_m = 0.2,
                             .reloc_jump_growth_mps = 0.0});
  const Drive growing = drive({.map_merge = false,
                               .turn_in_the_dark = false,
                               .relocalization = true,
                               .reloc_max_jump_m = 0.2,
                               .reloc_jump_growth_mps = 0.5});
  EXPECT_NE(fixed.first_lit_state, TrackState::kRelocalized);
  EXPECT_EQ(fixed.times.restarts, 1);
  EXPECT_EQ(growing.first_lit_state, TrackState::kRelocalized);
  EXPECT_EQ(growing.times.restarts, 0);
}

}  // namespace
}  // namespace clb::estimation::orb
