// The SLAM core's keyframe job on the mapping resource (OrbSlam, estimation::MappingJob), on
// rendered office frames: the job's keyframe, points and adjustments reach tracking only
// when it is committed, and tracking makes no keyframe while a job is out.
#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "clbench/core/random.hpp"
#include "clbench/estimation/orb/orb_slam.hpp"
#include "clbench/sensors/camera.hpp"
#include "estimation/rendered_office.hpp"

namespace clb::estimation::orb {
namespace {

/// A mapping resource the test drives: it keeps the job handed over, and is busy until the
/// test has committed it.
class HeldMapping final : public ReadyMark {
 public:
  void ready() override { ++readies; }
  bool mappingBusy() const override { return job != nullptr; }
  void startMapping(std::unique_ptr<MappingJob> j) override {
    EXPECT_EQ(job, nullptr);
    job = std::move(j);
  }
  std::unique_ptr<MappingJob> job;
  int readies = 0;
};

SE3 corridorPose(int i) {
  return Pose2{9.0 - 0.03 * i, -5.0, degToRad(180.0)}.toSE3() * sensors::defaultLeftCameraMount();
}

TEST(OrbMappingJob, ItsKeyframeReachesTheMapOnlyWhenCommittedAndNoneIsMadeMeanwhile) {
  const testing::RenderedOffice scene;
  OrbSlam slam(OrbParams{}, scene.camera, Rng(7));
  Rng noise(3);
  HeldMapping mapping;
  constexpr int kHoldFrames = 6;  // frames a job stays out before it is committed
  int jobs = 0, held_for = 0;
  std::size_t keyframes_at_hand_over = 0, points_at_hand_over = 0;
  std::int64_t handed_by = -1;
  for (int i = 0; i < 60; ++i) {
    const bool busy = mapping.mappingBusy();
    const TrackOutcome o = slam.process(scene.renderer->renderStereo(corridorPose(i), noise, false),
                                        i, corridorPose(i), std::nullopt, mapping);
    EXPECT_EQ(mapping.readies, i + 1);
    if (i == 0) {
      // the first keyframe of a map is inserted at once
      ASSERT_TRUE(o.keyframe);
      EXPECT_EQ(slam.keyframes().size(), 1u);
      EXPECT_EQ(mapping.job, nullptr);
      continue;
    }
    EXPECT_EQ(o.state, TrackState::kTracked) << "frame " << i;
    if (busy) {
      EXPECT_FALSE(o.keyframe) << "a keyframe while mapping was busy, frame " << i;
    } else if (o.keyframe) {
      ASSERT_NE(mapping.job, nullptr) << "frame " << i;
      keyframes_at_hand_over = slam.keyframes().size();
      points_at_hand_over = slam.points().size();
      handed_by = i;
      // the job computes at its start, and gives the map back as it was
      mapping.job->run();
      EXPECT_EQ(slam.keyframes().size(), keyframes_at_hand_over);
      EXPECT_EQ(slam.points().size(), points_at_hand_over);
      held_for = 0;
      ++jobs;
      continue;
    }
    if (mapping.job && ++held_for == kHoldFrames) {
      EXPECT_EQ(slam.keyframes().size(), keyframes_at_hand_over);
      mapping.job->commit();
      mapping.job.reset();
      ASSERT_EQ(slam.keyframes().size(), keyframes_at_hand_over + 1);
      EXPECT_EQ(slam.keyframes().back().frame, handed_by);
      EXPECT_GT(slam.points().size(), points_at_hand_over);  // its new stereo points
    }
  }
  EXPECT_GE(jobs, 3);
}

TEST(OrbMappingJob, OnOneResourceTheKeyframeJoinsInTheCall) {
  const testing::RenderedOffice scene;
  OrbSlam slam(OrbParams{}, scene.camera, Rng(7));
  Rng noise(3);
  int keyframes = 0;
  for (int i = 0; i < 30; ++i) {
    const std::size_t before = slam.keyframes().size();
    const TrackOutcome o = slam.process(scene.renderer->renderStereo(corridorPose(i), noise, false),
                                        i, corridorPose(i), std::nullopt, [] {});
    EXPECT_EQ(slam.keyframes().size(), before + (o.keyframe ? 1 : 0)) << "frame " << i;
    keyframes += o.keyframe;
  }
  EXPECT_GE(keyframes, 3);
}

}  // namespace
}  // namespace clb::estimation::orb
