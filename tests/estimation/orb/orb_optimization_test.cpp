// Stereo triangulation, pose-only optimization and local bundle adjustment of the orb
// design on synthetic data with known answers.
#include "clbench/estimation/orb/optimization.hpp"

#include <gtest/gtest.h>

#include "clbench/core/random.hpp"
#include "clbench/estimation/orb/stereo_features.hpp"

namespace clb::estimation::orb {
namespace {

const sensors::CameraParams kCamera;  // 752 x 480, fx 360.0653, baseline 0.11

Vec2 project(const SE3& T_c_w, const Vec3& p_w) {
  const Vec3 p = T_c_w * p_w;
  return Vec2(kCamera.fx() * p.x() / p.z() + kCamera.cx(),
              kCamera.fy() * p.y() / p.z() + kCamera.cy());
}

/// The exact observation of p_w from T_c_w; stereo when asked (disparity_info 0: the right x
/// as a pixel).
ImageObservation observe(const SE3& T_c_w, const Vec3& p_w, bool stereo,
                         double disparity_info = 0.0) {
  const Vec3 p = T_c_w * p_w;
  const Vec2 uv = project(T_c_w, p_w);
  return ImageObservation{uv, stereo ? uv.x() - kCamera.fx() * kCamera.baseline / p.z() : -1.0, 1.0,
                          disparity_info};
}

/// Points 1.5-8 m in front of a camera at T_c_w, spread over its image.
std::vector<Vec3> pointsInView(const SE3& T_c_w, int n, Rng& rng) {
  std::vector<Vec3> out;
  const SE3 T_w_c = T_c_w.inverse();
  while (static_cast<int>(out.size()) < n) {
    const double z = rng.uniform(1.5, 8.0);
    const double u = rng.uniform(20.0, kCamera.width - 20.0),
                 v = rng.uniform(20.0, kCamera.height - 20.0);
    out.push_back(T_w_c * Vec3((u - kCamera.cx()) * z / kCamera.fx(),
                               (v - kCamera.cy()) * z / kCamera.fy(), z));
  }
  return out;
}

SE3 perturb(const SE3& T, double dp_m, double dq_rad, Rng& rng) {
  const Vec3 dq(rng.gaussian(), rng.gaussian(), rng.gaussian());
  const Vec3 dp(rng.gaussian(), rng.gaussian(), rng.gaussian());
  return makeSE3(T.linear() * expSO3(dq_rad * dq.normalized()),
                 T.translation() + dp_m * dp.normalized());
}

double poseError(const SE3& a, const SE3& b) {
  return std::max((a.translation() - b.translation()).norm(),
                  logSO3(a.linear().transpose() * b.linear()).norm());
}

TEST(OrbStereoTriangulation, ADisparityGivesTheKnownPoint) {
  const Vec3 p_c(0.7, -0.4, 3.2);
  const double u = kCamera.fx() * p_c.x() / p_c.z() + kCamera.cx(),
               v = kCamera.fy() * p_c.y() / p_c.z() + kCamera.cy();
  const double u_right = u - kCamera.fx() * kCamera.baseline / p_c.z();
  StereoFeatures f;
  f.keypoints.emplace_back(static_cast<float>(u), static_cast<float>(v), 31.0f);
  f.right_x.push_back(static_cast<float>(u_right));
  f.depth.push_back(static_cast<float>(kCamera.fx() * kCamera.baseline / (u - u_right)));
  EXPECT_LT((f.point(0, kCamera) - p_c).norm(), 1e-5);  // float pixels
  // and the stereo residual of the exact point is zero
  EXPECT_NEAR(
      reprojectionChi2(kCamera, SE3::Identity(), p_c, ImageObservation{Vec2(u, v), u_right, 1.0}),
      0.0, 1e-18);
  // behind the camera: infinite
  EXPECT_TRUE(std::isinf(reprojectionChi2(kCamera, SE3::Identity(), -p_c,
                                          ImageObservation{Vec2(u, v), u_right, 1.0})));
}

TEST(OrbStereoTriangulation, TheDisparityResidualIgnoresAShiftTheRightXShares) {
  const Vec3 p_c(0.7, -0.4, 3.2);
  const double u = kCamera.fx() * p_c.x() / p_c.z() + kCamera.cx(),
               v = kCamera.fy() * p_c.y() / p_c.z() + kCamera.cy();
  const double d = kCamera.fx() * kCamera.baseline / p_c.z();
  // the keypoint 1 px off in x, its right match (the same patch) with it: only the u residual
  const ImageObservation shifted{Vec2(u + 1.0, v), u + 1.0 - d, 0.25, 4.0};
  EXPECT_NEAR(reprojectionChi2(kCamera, SE3::Identity(), p_c, shifted), 0.25, 1e-9);
  // the right x as a pixel (disparity_info 0) counts the shift twice
  ImageObservation as_pixel = shifted;
  as_pixel.disparity_info = 0.0;
  EXPECT_NEAR(reprojectionChi2(kCamera, SE3::Identity(), p_c, as_pixel), 0.5, 1e-9);
  // a disparity 0.5 px off: its own information, 4 x 0.25
  const ImageObservation off{Vec2(u, v), u - d - 0.5, 0.25, 4.0};
  EXPECT_NEAR(reprojectionChi2(kCamera, SE3::Identity(), p_c, off), 1.0, 1e-9);
}

TEST(OrbPoseOnly, ExactCorrespondencesRecoverThePose) {
  Rng rng(11);
  const SE3 T_c_w = makeSE3(rotationFromRollPitchYaw(0.1, -0.3, 2.0), Vec3(1.0, -2.0, 0.5));
  const std::vector<Vec3> p_w = pointsInView(T_c_w, 80, rng);
  std::vector<ImageObservation> obs;
  // monocular, stereo with the right x as a pixel, stereo with the disparity
  for (std::size_t i = 0; i < p_w.size(); ++i)
    obs.push_back(observe(T_c_w, p_w[i], i % 2 == 0, i % 4 == 0 ? 25.0 : 0.0));
  const SE3 start = perturb(T_c_w, 0.08, degToRad(3.0), rng);
  const PoseOnlyResult r = optimizePose(kCamera, start, p_w, obs);
  EXPECT_LT(poseError(r.T_c_w, T_c_w), 1e-6);
  EXPECT_EQ(r.inliers, 80);
}

TEST(OrbPoseOnly, GrossOutliersAreRejected) {
  Rng rng(12);
  const SE3 T_c_w = makeSE3(rotationFromRollPitchYaw(0.0, 0.2, -1.0), Vec3(-3.0, 1.0, 0.3));
  const std::vector<Vec3> p_w = pointsInView(T_c_w, 100, rng);
  std::vector<ImageObservation> obs;
  for (std::size_t i = 0; i < p_w.size(); ++i) {
    obs.push_back(observe(T_c_w, p_w[i], i % 3 != 0));
    if (i % 5 == 0)
      obs.back().uv += Vec2(rng.uniform(15.0, 40.0), rng.uniform(-40.0, -15.0));  // a wrong match
  }
  const PoseOnlyResult r =
      optimizePose(kCamera, perturb(T_c_w, 0.03, degToRad(1.0), rng), p_w, obs);
  EXPECT_LT(poseError(r.T_c_w, T_c_w), 1e-6);
  for (std::size_t i = 0; i < p_w.size(); ++i) EXPECT_EQ(r.inlier[i], i % 5 != 0) << i;
}

TEST(OrbBundleAdjustment, ASmallMapConvergesToTheTruth) {
  Rng rng(13);
  // four keyframes moving along a corridor, 120 points seen by all of them
  std::vector<SE3> truth;
  for (int k = 0; k < 4; ++k)
    truth.push_back(
        makeSE3(rotationFromRollPitchYaw(0.0, 0.05 * k, 0.0), Vec3(-0.3 * k, 0.0, 0.1 * k)));
  const std::vector<Vec3> points = pointsInView(truth[0], 120, rng);
  BundleProblem bp;
  for (int k = 0; k < 4; ++k) {
    bp.T_c_w.push_back(
        k == 0 ? truth[0] : perturb(truth[static_cast<std::size_t>(k)], 0.05, degToRad(1.5), rng));
    bp.fixed.push_back(k == 0);
  }
  for (std::size_t j = 0; j < points.size(); ++j) {
    bp.p_w.push_back(points[j] + 0.05 * Vec3(rng.gaussian(), rng.gaussian(), rng.gaussian()));
    for (int k = 0; k < 4; ++k) {
      const SE3& T = truth[static_cast<std::size_t>(k)];
      const Vec2 uv = project(T, points[j]);
      if (uv.x() < 0 || uv.y() < 0 || uv.x() > kCamera.width || uv.y() > kCamera.height) continue;
      bp.edges.push_back({k, static_cast<int>(j),
                          observe(T, points[j], (j + static_cast<std::size_t>(k)) % 2 == 0,
                                  j % 3 == 0 ? 25.0 : 0.0)});
    }
  }
  const std::vector<bool> outlier = bundleAdjust(kCamera, bp, BundleOptions{30});
  EXPECT_EQ(std::count(outlier.begin(), outlier.end(), true), 0);
  EXPECT_LT(poseError(bp.T_c_w[0], truth[0]), 1e-12);  // fixed
  for (std::size_t k = 1; k < 4; ++k) EXPECT_LT(poseError(bp.T_c_w[k], truth[k]), 1e-6) << k;
  double worst = 0.0;
  for (std::size_t j = 0; j < points.size(); ++j)
    worst = std::max(worst, (bp.p_w[j] - points[j]).norm());
  EXPECT_LT(worst, 1e-5);
}

/// Degrees between two unit vectors.
double angleDeg(const Vec3& a, const Vec3& b) {
  return radToDeg(std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)));
}

/// T_c_w of the robot's left camera (looking level) with the robot at (x, y, yaw).
SE3 cameraLooking(double x, double y, double yaw_deg) {
  return (Pose2{x, y, degToRad(yaw_deg)}.toSE3() * sensors::defaultLeftCameraMount()).inverse();
}

/// The world's up axis seen from T_c_w, and the camera's heading (optical axis, from above).
Vec3 upOf(const SE3& T_c_w) { return T_c_w.linear().col(2); }
double headingDeg(const SE3& T_c_w) {
  const Vec3 axis = T_c_w.linear().row(2).transpose();
  return radToDeg(std::atan2(axis.y(), axis.x()));
}

TEST(OrbPoseOnly, ATiltPriorAgreeingWithThePointsChangesNothing) {
  Rng rng(14);
  const SE3 T_c_w = cameraLooking(2.0, 1.0, 40.0);
  const std::vector<Vec3> p_w = pointsInView(T_c_w, 40, rng);
  std::vector<ImageObservation> obs;
  for (const Vec3& p : p_w) obs.push_back(observe(T_c_w, p, false));
  PoseOnlyOptions options;
  options.tilt = tiltPrior(T_c_w, degToRad(0.1));
  ASSERT_TRUE(options.tilt.active());
  const PoseOnlyResult r =
      optimizePose(kCamera, perturb(T_c_w, 0.05, degToRad(2.0), rng), p_w, obs, options);
  EXPECT_LT(poseError(r.T_c_w, T_c_w), 1e-6);
}

TEST(OrbPoseOnly, ATiltPriorHoldsRollAndPitchButNotTheHeading) {
  Rng rng(15);
  const SE3 T_c_w = cameraLooking(0.5, -1.0, -25.0);
  const std::vector<Vec3> p_w = pointsInView(T_c_w, 40, rng);
  std::vector<ImageObservation> obs;
  for (const Vec3& p : p_w) obs.push_back(observe(T_c_w, p, false));
  // the prior says the camera is tilted 1 deg off what the points say, and it says so
  // far more firmly (1e-5 rad) than 40 one-pixel observations can argue
  const SE3 tilted =
      makeSE3(T_c_w.linear() * expSO3(Vec3(degToRad(1.0), 0.0, 0.0)), T_c_w.translation());
  PoseOnlyOptions options;
  options.tilt = tiltPrior(tilted, 1e-5);
  const PoseOnlyResult r = optimizePose(kCamera, T_c_w, p_w, obs, options);
  EXPECT_LT(angleDeg(upOf(r.T_c_w), upOf(tilted)), 0.01);
  EXPECT_NEAR(angleDeg(upOf(r.T_c_w), upOf(T_c_w)), 1.0, 0.01);
  // without the prior the points win
  EXPECT_LT(poseError(optimizePose(kCamera, tilted, p_w, obs).T_c_w, T_c_w), 1e-6);
  // and the heading is not the prior's to say: a prior from a camera turned 5 deg about
  // the world's vertical is the true camera's prior
  const SE3 turned = makeSE3(T_c_w.linear() * rotationFromYaw(degToRad(5.0)), T_c_w.translation());
  EXPECT_NEAR(headingDeg(turned), headingDeg(T_c_w) - 5.0, 1e-9);
  options.tilt = tiltPrior(turned, 1e-5);
  EXPECT_LT(poseError(optimizePose(kCamera, tilted, p_w, obs, options).T_c_w, T_c_w), 1e-6);
}

TEST(OrbPoseOnly, AHeadingPriorHoldsTheHeading) {
  Rng rng(17);
  const SE3 T_c_w = cameraLooking(0.5, -1.0, -25.0);
  const std::vector<Vec3> p_w = pointsInView(T_c_w, 40, rng);
  std::vector<ImageObservation> obs;
  for (const Vec3& p : p_w) obs.push_back(observe(T_c_w, p, false));
  // a prior from the camera turned 2 deg about the vertical, firm: the heading is the
  // prior's; without the heading part (tilt only) the points keep theirs
  const SE3 turned = makeSE3(T_c_w.linear() * rotationFromYaw(degToRad(2.0)), T_c_w.translation());
  PoseOnlyOptions options;
  options.tilt = tiltPrior(turned, 1e-5, 1e-5);
  const PoseOnlyResult r = optimizePose(kCamera, T_c_w, p_w, obs, options);
  EXPECT_NEAR(headingDeg(r.T_c_w), headingDeg(turned), 0.01);
  EXPECT_LT(angleDeg(upOf(r.T_c_w), upOf(T_c_w)), 0.01);
  options.tilt = tiltPrior(turned, 1e-5);
  EXPECT_NEAR(headingDeg(optimizePose(kCamera, T_c_w, p_w, obs, options).T_c_w), headingDeg(T_c_w),
              1e-6);
  // a prior that agrees with the points changes nothing
  options.tilt = tiltPrior(T_c_w, degToRad(0.1), degToRad(0.3));
  EXPECT_LT(poseError(optimizePose(kCamera, turned, p_w, obs, options).T_c_w, T_c_w), 1e-6);
}

TEST(OrbPoseOnly, APriorMovesWithTheWorldFrame) {
  // a loop's correction new = R * old of the world turns the camera's predicted R_c_w
  // into R_c_w R^T: the moved prior is the prior of the moved pose, about any axis
  const SE3 T_c_w = makeSE3(expSO3(Vec3(0.3, -1.2, 0.4)), Vec3(1.0, 2.0, 3.0));
  const Mat3 R = expSO3(Vec3(0.02, -0.01, 0.3));
  const TiltPrior moved = tiltPrior(T_c_w, 0.1, 0.2).inMovedWorld(R);
  const TiltPrior expected =
      tiltPrior(makeSE3(T_c_w.linear() * R.transpose(), T_c_w.translation()), 0.1, 0.2);
  EXPECT_LT((moved.up_c - expected.up_c).norm(), 1e-12);
  EXPECT_LT((moved.x_c - expected.x_c).norm(), 1e-12);
  EXPECT_EQ(moved.sigma_rad, 0.1);
  EXPECT_EQ(moved.heading_sigma_rad, 0.2);
  // an unset prior stays unset
  EXPECT_FALSE(TiltPrior{}.inMovedWorld(R).active());
}

TEST(OrbPoseOnly, AGyroHeadingStaysWhenTheWorldFrameMoves) {
  // the gyro's heading is not the map's: a correction of the map turns the up axis the
  // prediction gave, and leaves the world-fixed heading as it was
  const SE3 T_c_w = makeSE3(expSO3(Vec3(0.3, -1.2, 0.4)), Vec3(1.0, 2.0, 3.0));
  const Mat3 R = expSO3(Vec3(0.02, -0.01, 0.3));
  TiltPrior fixed = tiltPrior(T_c_w, 0.1, 0.2);
  fixed.heading_fixed = true;
  const TiltPrior moved = fixed.inMovedWorld(R);
  const TiltPrior expected =
      tiltPrior(makeSE3(T_c_w.linear() * R.transpose(), T_c_w.translation()), 0.1, 0.2);
  EXPECT_LT((moved.up_c - expected.up_c).norm(), 1e-12);
  EXPECT_LT((moved.x_c - fixed.x_c).norm(), 1e-15);
  EXPECT_GT((moved.x_c - expected.x_c).norm(), 0.1);
}

TEST(OrbBundleAdjustment, TiltPriorsLevelTheFreeKeyframes) {
  Rng rng(16);
  std::vector<SE3> truth;
  for (int k = 0; k < 3; ++k) truth.push_back(cameraLooking(0.4 * k, 0.0, 1.0 * k));
  const std::vector<Vec3> points = pointsInView(truth[0], 80, rng);
  BundleProblem bp;
  bp.T_c_w = truth;
  bp.fixed = {true, false, false};
  for (std::size_t j = 0; j < points.size(); ++j) {
    bp.p_w.push_back(points[j]);
    for (int k = 0; k < 3; ++k) {
      const Vec2 uv = project(truth[static_cast<std::size_t>(k)], points[j]);
      if (uv.x() < 0 || uv.y() < 0 || uv.x() > kCamera.width || uv.y() > kCamera.height) continue;
      bp.edges.push_back(
          {k, static_cast<int>(j), observe(truth[static_cast<std::size_t>(k)], points[j], true)});
    }
  }
  // firm priors 0.5 deg off the truth on every pose; the fixed one must ignore its own
  for (const SE3& T : truth)
    bp.tilt.push_back(tiltPrior(
        makeSE3(T.linear() * expSO3(Vec3(0.0, degToRad(0.5), 0.0)), T.translation()), 1e-6));
  bundleAdjust(kCamera, bp, BundleOptions{30});
  EXPECT_LT(poseError(bp.T_c_w[0], truth[0]), 1e-12);
  for (std::size_t k = 1; k < 3; ++k) {
    EXPECT_LT(angleDeg(upOf(bp.T_c_w[k]), bp.tilt[k].up_c), 0.01) << k;
    EXPECT_GT(angleDeg(upOf(bp.T_c_w[k]), upOf(truth[k])), 0.45) << k;
  }
}

}  // namespace
}  // namespace clb::estimation::orb
