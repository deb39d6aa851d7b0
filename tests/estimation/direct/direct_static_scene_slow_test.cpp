// The direct odometry on a static, noisy rendered office scene (label slow: about 60
// rendered stereo frames). Regression test for the runaway of docs/estimators/direct.md:
// before the fix the pose held to about 1 mm for 25 frames, then its error grew about
// threefold per frame (600 mm at frame 32) until the tracker was lost.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "clbench/config/config.hpp"
#include "clbench/estimation/direct/direct_estimator.hpp"
#include "clbench/estimation/direct/odometry.hpp"
#include "clbench/estimation/estimator_params.hpp"
#include "clbench/render/renderer.hpp"
#include "clbench/world/world.hpp"

namespace clb::estimation::direct {
namespace {

const std::string kConfigs = std::string(CLBENCH_SOURCE_DIR) + "/configs";

TEST(DirectStaticScene, HoldsItsPoseOverSixtyNoisyFrames) {
  world::WorldSpec spec;
  config::loadFile(kConfigs + "/worlds/office.yaml", spec);
  sensors::CameraParams camera;
  config::loadFile(kConfigs + "/cameras/stereo_vi.yaml", camera);  // with its 2 % pixel noise
  EstimatorParams estimator;
  config::loadFile(kConfigs + "/estimators/direct.yaml", estimator);
  const DirectParams& params = estimator.as<DirectEstimatorParams>().odometry;
  const world::World w = world::buildWorld(spec);
  const render::Renderer renderer(w, camera);
  Rng rng(5);
  const SE3 T_w_c = Pose2{2.0, -3.0, degToRad(90)}.toSE3() * sensors::defaultLeftCameraMount();
  DirectOdometry odometry(params, camera);
  SE3 last = T_w_c;  // the prior: the last estimate (no motion model)
  double worst_mm = 0.0;
  int tracked = 0;
  for (int k = 0; k < 60; ++k) {
    const sensors::StereoImages images = renderer.renderStereo(T_w_c, rng, false);
    const TrackResult r = odometry.track(images, last);
    if (!r.tracking) continue;
    odometry.finishFrame(images);
    ++tracked;
    last = r.T_w_c;
    // the rotation must stay a rotation (its drifting scale was the runaway)
    EXPECT_NEAR(r.T_w_c.linear().determinant(), 1.0, 1e-9) << "frame " << k;
    worst_mm = std::max(worst_mm, (T_w_c.inverse() * r.T_w_c).translation().norm() * 1e3);
  }
  std::printf("tracked %d of 60 frames, worst position error %.2f mm\n", tracked, worst_mm);
  EXPECT_EQ(tracked, 60);
  EXPECT_LT(worst_mm, 10.0);
}

}  // namespace
}  // namespace clb::estimation::direct
