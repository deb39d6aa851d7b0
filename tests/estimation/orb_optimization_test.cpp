// Stereo triangulation, pose-only optimization and local bundle adjustment of the orb
// design on synthetic data with known answers.
#include "clbench/estimation/orb/optimization.hpp"

#include <gtest/gtest.h>

#include "clbench/core/random.hpp"
#include "clbench/estimation/orb/stereo_features.hpp"

namespace clb::estimation::orb {
namespace {

const render::CameraParams kCamera;  // 752 x 480, fx 360.0653, baseline 0.11

Vec2 project(const SE3& T_c_w, const Vec3& p_w) {
  const Vec3 p = T_c_w * p_w;
  return Vec2(kCamera.fx() * p.x() / p.z() + kCamera.cx(), kCamera.fy() * p.y() / p.z() + kCamera.cy());
}

/// The exact observation of p_w from T_c_w; stereo when asked (disparity_info 0: the right x
/// as a pixel).
ImageObservation observe(const SE3& T_c_w, const Vec3& p_w, bool stereo, double disparity_info = 0.0) {
  const Vec3 p = T_c_w * p_w;
  const Vec2 uv = project(T_c_w, p_w);
  return ImageObservation{uv, stereo ? uv.x() - kCamera.fx() * kCamera.baseline / p.z() : -1.0, 1.0, disparity_info};
}

/// Points 1.5-8 m in front of a camera at T_c_w, spread over its image.
std::vector<Vec3> pointsInView(const SE3& T_c_w, int n, Rng& rng) {
  std::vector<Vec3> out;
  const SE3 T_w_c = T_c_w.inverse();
  while (static_cast<int>(out.size()) < n) {
    const double z = rng.uniform(1.5, 8.0);
    const double u = rng.uniform(20.0, kCamera.width - 20.0), v = rng.uniform(20.0, kCamera.height - 20.0);
    out.push_back(T_w_c * Vec3((u - kCamera.cx()) * z / kCamera.fx(), (v - kCamera.cy()) * z / kCamera.fy(), z));
  }
  return out;
}

SE3 perturb(const SE3& T, double dp_m, double dq_rad, Rng& rng) {
  const Vec3 dq(rng.gaussian(), rng.gaussian(), rng.gaussian());
  const Vec3 dp(rng.gaussian(), rng.gaussian(), rng.gaussian());
  return makeSE3(T.linear() * expSO3(dq_rad * dq.normalized()), T.translation() + dp_m * dp.normalized());
}

double poseError(const SE3& a, const SE3& b) {
  return std::max((a.translation() - b.translation()).norm(), logSO3(a.linear().transpose() * b.linear()).norm());
}

TEST(OrbStereoTriangulation, ADisparityGivesTheKnownPoint) {
  const Vec3 p_c(0.7, -0.4, 3.2);
  const double u = kCamera.fx() * p_c.x() / p_c.z() + kCamera.cx(), v = kCamera.fy() * p_c.y() / p_c.z() + kCamera.cy();
  const double u_right = u - kCamera.fx() * kCamera.baseline / p_c.z();
  StereoFeatures f;
  f.keypoints.emplace_back(static_cast<float>(u), static_cast<float>(v), 31.0f);
  f.right_x.push_back(static_cast<float>(u_right));
  f.depth.push_back(static_cast<float>(kCamera.fx() * kCamera.baseline / (u - u_right)));
  EXPECT_LT((f.point(0, kCamera) - p_c).norm(), 1e-5);  // float pixels
  // and the stereo residual of the exact point is zero
  EXPECT_NEAR(reprojectionChi2(kCamera, SE3::Identity(), p_c, ImageObservation{Vec2(u, v), u_right, 1.0}), 0.0, 1e-18);
  // behind the camera: infinite
  EXPECT_TRUE(std::isinf(reprojectionChi2(kCamera, SE3::Identity(), -p_c, ImageObservation{Vec2(u, v), u_right, 1.0})));
}

TEST(OrbStereoTriangulation, TheDisparityResidualIgnoresAShiftTheRightXShares) {
  const Vec3 p_c(0.7, -0.4, 3.2);
  const double u = kCamera.fx() * p_c.x() / p_c.z() + kCamera.cx(), v = kCamera.fy() * p_c.y() / p_c.z() + kCamera.cy();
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
  for (std::size_t i = 0; i < p_w.size(); ++i) obs.push_back(observe(T_c_w, p_w[i], i % 2 == 0, i % 4 == 0 ? 25.0 : 0.0));
  const SE3 start = perturb(T_c_w, 0.08, degToRad(3.0), rng);
  const PoseOnlyResult r = optimizePose(kCamera, start, p_w, obs);
  EXPECT_LT(poseError(r.T_c_w, T_c_w), 1e-6);
  EXPECT_EQ(r.inliers, 80);
}

/// The pose error (position in the world, right perturbation of R_w_c) of `est` from `truth`.
Eigen::Matrix<double, 6, 1> worldPoseError(const SE3& est_c_w, const SE3& truth_c_w) {
  const SE3 e = est_c_w.inverse(), t = truth_c_w.inverse();
  Eigen::Matrix<double, 6, 1> d;
  d << e.translation() - t.translation(), logSO3(t.linear().transpose() * e.linear());
  return d;
}

TEST(OrbPoseOnly, TheCovarianceIsTheSpreadOfThePoseUnderPixelNoise) {
  // pixel noise of the observations' sigmas: the spread of the optimized pose over many
  // draws against the covariance each optimization reports
  Rng rng(21);
  const SE3 T_c_w = makeSE3(rotationFromRollPitchYaw(0.05, -0.2, 0.7), Vec3(0.5, 1.0, -0.3));
  const std::vector<Vec3> p_w = pointsInView(T_c_w, 40, rng);
  const double sigma_px = 1.0, disparity_sigma_px = 0.3;
  // one plain least-squares round: the covariance is that estimator's (the default four
  // rounds, which drop the observations past the chi-square bound in between, spread
  // about 25 % wider with these stereo points, 1.2-1.3 in variance)
  PoseOnlyOptions least_squares;
  least_squares.rounds = 1;
  least_squares.iterations = 50;
  least_squares.covariance = true;
  constexpr int kDraws = 400;
  Mat6 spread = Mat6::Zero();
  Mat6 reported = Mat6::Zero();
  for (int k = 0; k < kDraws; ++k) {
    std::vector<ImageObservation> obs;
    for (std::size_t i = 0; i < p_w.size(); ++i) {
      ImageObservation o = observe(T_c_w, p_w[i], i % 4 != 0, 1.0 / (disparity_sigma_px * disparity_sigma_px));
      o.info = 1.0 / (sigma_px * sigma_px);
      const Vec2 n(sigma_px * rng.gaussian(), sigma_px * rng.gaussian());
      if (o.stereo()) o.u_right += n.x() + disparity_sigma_px * rng.gaussian();  // the match shares the keypoint's u noise
      o.uv += n;
      obs.push_back(o);
    }
    const PoseOnlyResult r = optimizePose(kCamera, T_c_w, p_w, obs, least_squares);

    ASSERT_TRUE(r.covariance_w_c.has_value());
    const Eigen::Matrix<double, 6, 1> d = worldPoseError(r.T_c_w, T_c_w);
    spread += d * d.transpose() / kDraws;
    reported += *r.covariance_w_c / kDraws;
  }
  // each direction's variance within 20 % (400 draws: about 7 % sampling error; the
  // covariance counts only the inliers after the round, about 95 % of the observations),
  // and the cross terms where the spread has them
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(spread(i, i) / reported(i, i), 1.0, 0.2) << "direction " << i;
  }
  const Eigen::Matrix<double, 6, 1> s = reported.diagonal().cwiseSqrt();
  const Mat6 correlation_spread = s.cwiseInverse().asDiagonal() * spread * s.cwiseInverse().asDiagonal();
  const Mat6 correlation_reported = s.cwiseInverse().asDiagonal() * reported * s.cwiseInverse().asDiagonal();
  EXPECT_LT((correlation_spread - correlation_reported).cwiseAbs().maxCoeff(), 0.2);
  // a far wall: points 6-8 m away in a narrow patch leave the pose looser along the optical
  // axis than the spread-out view does
  std::vector<Vec3> wall;
  for (int i = 0; i < 40; ++i) {
    const double z = rng.uniform(6.0, 8.0), u = rng.uniform(330.0, 420.0), v = rng.uniform(200.0, 280.0);
    wall.push_back(T_c_w.inverse() * Vec3((u - kCamera.cx()) * z / kCamera.fx(), (v - kCamera.cy()) * z / kCamera.fy(), z));
  }
  std::vector<ImageObservation> wall_obs;
  for (const Vec3& p : wall) wall_obs.push_back(observe(T_c_w, p, true, 1.0 / (disparity_sigma_px * disparity_sigma_px)));
  const PoseOnlyResult far = optimizePose(kCamera, T_c_w, wall, wall_obs, least_squares);
  ASSERT_TRUE(far.covariance_w_c.has_value());
  const Vec3 axis_w = T_c_w.inverse().linear().col(2);  // the optical axis in the world
  const double along_far = axis_w.dot(far.covariance_w_c->topLeftCorner<3, 3>() * axis_w);
  const double along_near = axis_w.dot(reported.topLeftCorner<3, 3>() * axis_w);
  EXPECT_GT(along_far, 10.0 * along_near);
}

TEST(OrbPoseOnly, TheCovarianceCountsThePriorsThatHoldTheAttitude) {
  // a far wall, 30 points 6-8 m away in a narrow patch: the image alone barely tells a
  // small turn from a slide sideways, so its position is loose across the view; the tilt
  // and heading priors of the optimization hold the attitude, and with it the slide
  Rng rng(22);
  const SE3 T_c_w = makeSE3(rotationFromRollPitchYaw(-kPi / 2.0 + 0.02, 0.01, 0.4), Vec3(0.3, -0.5, 0.2));
  std::vector<Vec3> wall;
  std::vector<ImageObservation> obs;
  for (int i = 0; i < 30; ++i) {
    const double z = rng.uniform(6.0, 8.0), u = rng.uniform(330.0, 420.0), v = rng.uniform(200.0, 280.0);
    wall.push_back(T_c_w.inverse() * Vec3((u - kCamera.cx()) * z / kCamera.fx(), (v - kCamera.cy()) * z / kCamera.fy(), z));
    obs.push_back(observe(T_c_w, wall.back(), true, 1.0 / (0.3 * 0.3)));
  }
  PoseOnlyOptions options;
  options.covariance = true;
  const PoseOnlyResult image = optimizePose(kCamera, T_c_w, wall, obs, options);
  const double tilt = degToRad(0.1), heading = degToRad(0.3);
  options.tilt = tiltPrior(T_c_w, tilt, heading);
  const PoseOnlyResult held = optimizePose(kCamera, T_c_w, wall, obs, options);
  ASSERT_TRUE(image.covariance_w_c.has_value());
  ASSERT_TRUE(held.covariance_w_c.has_value());
  EXPECT_LT(poseError(held.T_c_w, T_c_w), 1e-6);  // a prior at the truth moves nothing
  // the attitude in the world frame: no looser than the priors
  const Mat3 R_w_c = T_c_w.inverse().linear();
  const Mat3 attitude = R_w_c * held.covariance_w_c->bottomRightCorner<3, 3>() * R_w_c.transpose();
  EXPECT_LE(attitude(0, 0), tilt * tilt);
  EXPECT_LE(attitude(1, 1), tilt * tilt);
  EXPECT_LE(attitude(2, 2), heading * heading);
  // across the view the priors tighten the position: up and down (the camera's y axis) by
  // the tilt's 0.1 deg, over fivefold in variance (0.1 deg at 7 m is 12 mm); sideways (its
  // x axis) by the heading's 0.3 deg, about twofold (37 mm at 7 m, the image's own sigma
  // there 35 mm); along the optical axis, which the disparity fixes, hardly at all
  const Vec3 sideways = R_w_c.col(0), down = R_w_c.col(1), along = R_w_c.col(2);
  const auto variance = [](const PoseOnlyResult& r, const Vec3& a) { return a.dot(r.covariance_w_c->topLeftCorner<3, 3>() * a); };
  EXPECT_LT(variance(held, down), 0.25 * variance(image, down));
  EXPECT_LT(variance(held, sideways), 0.6 * variance(image, sideways));
  EXPECT_LE(variance(held, along), variance(image, along));
  EXPECT_GT(variance(held, along), 0.9 * variance(image, along));
}

TEST(OrbPoseOnly, GrossOutliersAreRejected) {
  Rng rng(12);
  const SE3 T_c_w = makeSE3(rotationFromRollPitchYaw(0.0, 0.2, -1.0), Vec3(-3.0, 1.0, 0.3));
  const std::vector<Vec3> p_w = pointsInView(T_c_w, 100, rng);
  std::vector<ImageObservation> obs;
  for (std::size_t i = 0; i < p_w.size(); ++i) {
    obs.push_back(observe(T_c_w, p_w[i], i % 3 != 0));
    if (i % 5 == 0) obs.back().uv += Vec2(rng.uniform(15.0, 40.0), rng.uniform(-40.0, -15.0));  // a wrong match
  }
  const PoseOnlyResult r = optimizePose(kCamera, perturb(T_c_w, 0.03, degToRad(1.0), rng), p_w, obs);
  EXPECT_LT(poseError(r.T_c_w, T_c_w), 1e-6);
  for (std::size_t i = 0; i < p_w.size(); ++i) EXPECT_EQ(r.inlier[i], i % 5 != 0) << i;
}

TEST(OrbBundleAdjustment, ASmallMapConvergesToTheTruth) {
  Rng rng(13);
  // four keyframes moving along a corridor, 120 points seen by all of them
  std::vector<SE3> truth;
  for (int k = 0; k < 4; ++k) truth.push_back(makeSE3(rotationFromRollPitchYaw(0.0, 0.05 * k, 0.0), Vec3(-0.3 * k, 0.0, 0.1 * k)));
  const std::vector<Vec3> points = pointsInView(truth[0], 120, rng);
  BundleProblem bp;
  for (int k = 0; k < 4; ++k) {
    bp.T_c_w.push_back(k == 0 ? truth[0] : perturb(truth[static_cast<std::size_t>(k)], 0.05, degToRad(1.5), rng));
    bp.fixed.push_back(k == 0);
  }
  for (std::size_t j = 0; j < points.size(); ++j) {
    bp.p_w.push_back(points[j] + 0.05 * Vec3(rng.gaussian(), rng.gaussian(), rng.gaussian()));
    for (int k = 0; k < 4; ++k) {
      const SE3& T = truth[static_cast<std::size_t>(k)];
      const Vec2 uv = project(T, points[j]);
      if (uv.x() < 0 || uv.y() < 0 || uv.x() > kCamera.width || uv.y() > kCamera.height) continue;
      bp.edges.push_back({k, static_cast<int>(j), observe(T, points[j], (j + static_cast<std::size_t>(k)) % 2 == 0, j % 3 == 0 ? 25.0 : 0.0)});
    }
  }
  const std::vector<bool> outlier = bundleAdjust(kCamera, bp, BundleOptions{30});
  EXPECT_EQ(std::count(outlier.begin(), outlier.end(), true), 0);
  EXPECT_LT(poseError(bp.T_c_w[0], truth[0]), 1e-12);  // fixed
  for (std::size_t k = 1; k < 4; ++k) EXPECT_LT(poseError(bp.T_c_w[k], truth[k]), 1e-6) << k;
  double worst = 0.0;
  for (std::size_t j = 0; j < points.size(); ++j) worst = std::max(worst, (bp.p_w[j] - points[j]).norm());
  EXPECT_LT(worst, 1e-5);
}

/// Degrees between two unit vectors.
double angleDeg(const Vec3& a, const Vec3& b) { return radToDeg(std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0))); }

/// T_c_w of the robot's left camera (looking level) with the robot at (x, y, yaw).
SE3 cameraLooking(double x, double y, double yaw_deg) {
  return (Pose2{x, y, degToRad(yaw_deg)}.toSE3() * render::defaultLeftCameraMount()).inverse();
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
  const PoseOnlyResult r = optimizePose(kCamera, perturb(T_c_w, 0.05, degToRad(2.0), rng), p_w, obs, options);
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
  const SE3 tilted = makeSE3(T_c_w.linear() * expSO3(Vec3(degToRad(1.0), 0.0, 0.0)), T_c_w.translation());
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

TEST(OrbPoseOnly, APositionPriorWeighsAViewByWhatItKnows) {
  Rng rng(16);
  const SE3 T_c_w = cameraLooking(1.0, 2.0, 60.0);
  const Vec3 centre = T_c_w.inverse().translation();
  const auto centreOf = [](const SE3& T) { return Vec3(T.inverse().translation()); };
  // a prior 5 cm beside the truth, at 2 cm
  const Vec3 offset(0.03, -0.04, 0.0);
  PoseOnlyOptions options;
  options.position = {centre + offset, 0.02};
  ASSERT_TRUE(options.position.active());
  // a view of 80 stereo points, spread out at 1.5-8 m: the points win
  const std::vector<Vec3> p_w = pointsInView(T_c_w, 80, rng);
  std::vector<ImageObservation> obs;
  for (const Vec3& p : p_w) obs.push_back(observe(T_c_w, p, true));
  const double strong = (centreOf(optimizePose(kCamera, T_c_w, p_w, obs, options).T_c_w) - centre).norm();
  // a dark wall's view: 15 points 6-8 m away in a narrow patch, moved part of the way
  std::vector<Vec3> wall;
  for (int i = 0; i < 15; ++i) {
    const double z = rng.uniform(6.0, 8.0), u = rng.uniform(330.0, 420.0), v = rng.uniform(200.0, 280.0);
    wall.push_back(T_c_w.inverse() * Vec3((u - kCamera.cx()) * z / kCamera.fx(), (v - kCamera.cy()) * z / kCamera.fy(), z));
  }
  std::vector<ImageObservation> wall_obs;
  for (const Vec3& p : wall) wall_obs.push_back(observe(T_c_w, p, true));
  const Vec3 weak = centreOf(optimizePose(kCamera, T_c_w, wall, wall_obs, options).T_c_w) - centre;
  EXPECT_LT(strong, 0.002);  // 0.2 mm
  EXPECT_GT(weak.dot(offset.normalized()), 0.02);  // 4.6 cm of the 5
  EXPECT_LT(weak.norm(), offset.norm());
  // without the prior, or with one at the truth, the exact points give the pose
  EXPECT_LT(poseError(optimizePose(kCamera, T_c_w, wall, wall_obs).T_c_w, T_c_w), 1e-6);
  options.position.centre_w = centre;
  EXPECT_LT(poseError(optimizePose(kCamera, perturb(T_c_w, 0.05, degToRad(2.0), rng), p_w, obs, options).T_c_w, T_c_w), 1e-6);
  // a prior far firmer than the points: the centre is the prior's
  options.position = {centre + offset, 1e-6};
  EXPECT_LT((centreOf(optimizePose(kCamera, T_c_w, wall, wall_obs, options).T_c_w) - (centre + offset)).norm(), 1e-4);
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
  EXPECT_NEAR(headingDeg(optimizePose(kCamera, T_c_w, p_w, obs, options).T_c_w), headingDeg(T_c_w), 1e-6);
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
  const TiltPrior expected = tiltPrior(makeSE3(T_c_w.linear() * R.transpose(), T_c_w.translation()), 0.1, 0.2);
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
  const TiltPrior expected = tiltPrior(makeSE3(T_c_w.linear() * R.transpose(), T_c_w.translation()), 0.1, 0.2);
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
      bp.edges.push_back({k, static_cast<int>(j), observe(truth[static_cast<std::size_t>(k)], points[j], true)});
    }
  }
  // firm priors 0.5 deg off the truth on every pose; the fixed one must ignore its own
  for (const SE3& T : truth) bp.tilt.push_back(tiltPrior(makeSE3(T.linear() * expSO3(Vec3(0.0, degToRad(0.5), 0.0)), T.translation()), 1e-6));
  bundleAdjust(kCamera, bp, BundleOptions{30});
  EXPECT_LT(poseError(bp.T_c_w[0], truth[0]), 1e-12);
  for (std::size_t k = 1; k < 3; ++k) {
    EXPECT_LT(angleDeg(upOf(bp.T_c_w[k]), bp.tilt[k].up_c), 0.01) << k;
    EXPECT_GT(angleDeg(upOf(bp.T_c_w[k]), upOf(truth[k])), 0.45) << k;
  }
}

}  // namespace
}  // namespace clb::estimation::orb
