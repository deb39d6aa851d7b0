#include "clbench/core/geometry.hpp"

#include <gtest/gtest.h>

#include "clbench/core/random.hpp"

namespace clb {
namespace {

Vec3 randomVec(Rng& rng, double scale) {
  return Vec3(rng.gaussian(), rng.gaussian(), rng.gaussian()) * scale;
}

// Property tests over many random tangent vectors, including tiny and near-pi angles.
class GeometryProperty : public ::testing::Test {
 protected:
  std::vector<Vec3> samples() {
    Rng rng = RandomStreams(5).stream("geometry");
    std::vector<Vec3> out = {Vec3::Zero(), Vec3(1e-9, 0, 0), Vec3(0, 0, kPi - 1e-6),
                             Vec3(0.3, -0.2, 0.1)};
    for (int i = 0; i < 200; ++i) out.push_back(randomVec(rng, 1.0));
    for (int i = 0; i < 50; ++i) out.push_back(randomVec(rng, 1e-6));
    return out;
  }
};

TEST_F(GeometryProperty, ExpLogSO3RoundTrip) {
  for (Vec3 phi : samples()) {
    if (phi.norm() > kPi) phi *= (kPi - 0.01) / phi.norm();
    const Mat3 R = expSO3(phi);
    EXPECT_NEAR((R.transpose() * R - Mat3::Identity()).norm(), 0.0, 1e-12);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
    EXPECT_NEAR((logSO3(R) - phi).norm(), 0.0, 1e-9) << phi.transpose();
  }
}

TEST_F(GeometryProperty, ExpMatchesEigenAngleAxis) {
  for (const Vec3& phi : samples()) {
    if (phi.norm() < 1e-12) continue;
    const Mat3 expected = Eigen::AngleAxisd(phi.norm(), phi.normalized()).toRotationMatrix();
    EXPECT_NEAR((expSO3(phi) - expected).norm(), 0.0, 1e-12);
  }
}

TEST_F(GeometryProperty, RightJacobianMatchesNumericDerivative) {
  const double h = 1e-6;
  for (Vec3 phi : samples()) {
    if (phi.norm() > 3.0) continue;
    // Log(Exp(phi)^-1 Exp(phi + h e_i)) / h ~= Jr(phi) e_i
    Mat3 numeric;
    for (int i = 0; i < 3; ++i) {
      const Vec3 d = Vec3::Unit(i) * h;
      numeric.col(i) = (logSO3(expSO3(phi).transpose() * expSO3(phi + d)) -
                        logSO3(expSO3(phi).transpose() * expSO3(phi - d))) /
                       (2 * h);
    }
    EXPECT_NEAR((rightJacobianSO3(phi) - numeric).norm(), 0.0, 1e-7) << phi.transpose();
    EXPECT_NEAR((rightJacobianInvSO3(phi) * rightJacobianSO3(phi) - Mat3::Identity()).norm(), 0.0,
                1e-9);
    EXPECT_NEAR((leftJacobianSO3(phi) - rightJacobianSO3(-phi)).norm(), 0.0, 1e-15);
  }
}

TEST_F(GeometryProperty, ExpLogSE3RoundTrip) {
  Rng rng(9);
  for (Vec3 phi : samples()) {
    if (phi.norm() > 3.0) continue;
    Vec6 xi;
    xi << randomVec(rng, 2.0), phi;
    const SE3 T = expSE3(xi);
    EXPECT_NEAR((logSE3(T) - xi).norm(), 0.0, 1e-8);
  }
  // pure translation
  Vec6 t;
  t << 1, 2, 3, 0, 0, 0;
  EXPECT_NEAR((expSE3(t).translation() - Vec3(1, 2, 3)).norm(), 0.0, 1e-15);
}

TEST(Geometry, SE3InterpolationEndsAndMidpoint) {
  const SE3 a = makeSE3(rotationFromYaw(0.2), Vec3(0, 0, 0));
  const SE3 b = makeSE3(rotationFromYaw(1.0), Vec3(2, 4, 6));
  EXPECT_TRUE(interpolate(a, b, 0.0).isApprox(a, 1e-12));
  EXPECT_TRUE(interpolate(a, b, 1.0).isApprox(b, 1e-12));
  const SE3 mid = interpolate(a, b, 0.5);
  EXPECT_NEAR(yawFromRotation(mid.linear()), 0.6, 1e-12);
  EXPECT_NEAR((mid.translation() - Vec3(1, 2, 3)).norm(), 0.0, 1e-12);
}

TEST(Geometry, YawAndAngles) {
  EXPECT_NEAR(wrapAngle(3 * kPi), -kPi, 1e-12);
  EXPECT_NEAR(wrapAngle(-kPi / 2 - 4 * kPi), -kPi / 2, 1e-12);
  EXPECT_NEAR(wrapAngle(0.3), 0.3, 1e-15);
  for (double yaw : {-3.0, -1.0, 0.0, 0.5, 2.9}) {
    EXPECT_NEAR(yawFromQuaternion(quaternionFromYaw(yaw)), yaw, 1e-12);
    EXPECT_NEAR(yawFromRotation(rotationFromRollPitchYaw(0.1, -0.2, yaw)), yaw, 1e-12);
  }
  EXPECT_NEAR(angleBetween(quaternionFromYaw(0.1), quaternionFromYaw(0.4)), 0.3, 1e-12);
  EXPECT_NEAR(degToRad(180.0), kPi, 1e-15);
  const Mat3 noisy = expSO3(Vec3(0.1, 0.2, 0.3)) + 1e-4 * Mat3::Ones();
  const Mat3 fixed = normalizeRotation(noisy);
  EXPECT_NEAR((fixed.transpose() * fixed - Mat3::Identity()).norm(), 0.0, 1e-12);
}

TEST(Geometry, Pose2GroupLaws) {
  const Pose2 a{1.0, 2.0, 0.5}, b{-0.5, 0.3, -2.0}, c{3.0, -1.0, 2.5};
  const Pose2 ab_c = (a * b) * c, a_bc = a * (b * c);
  EXPECT_NEAR(ab_c.x, a_bc.x, 1e-12);
  EXPECT_NEAR(ab_c.y, a_bc.y, 1e-12);
  EXPECT_NEAR(ab_c.theta, a_bc.theta, 1e-12);
  const Pose2 e = a * a.inverse();
  EXPECT_NEAR(std::hypot(e.x, e.y), 0.0, 1e-12);
  EXPECT_NEAR(e.theta, 0.0, 1e-12);
  // agrees with SE(3) composition
  const SE3 T = a.toSE3() * b.toSE3();
  const Pose2 back = Pose2::fromSE3(T);
  EXPECT_NEAR(back.x, (a * b).x, 1e-12);
  EXPECT_NEAR(back.theta, (a * b).theta, 1e-12);
  const Vec2 p = a.transform(Vec2(1, 0));
  EXPECT_NEAR(p.x(), 1.0 + std::cos(0.5), 1e-12);
}

TEST(Geometry, ExpLogSE2RoundTrip) {
  for (const Vec3& twist :
       {Vec3(1, 0, 0), Vec3(0.5, 0.2, 1.2), Vec3(-1, 2, -2.5), Vec3(1, 1, 1e-12)}) {
    const Vec3 back = logSE2(expSE2(twist));
    EXPECT_NEAR((back - twist).norm(), 0.0, 1e-9);
  }
  // a unit-time arc: forward 1 m/s while turning pi/2 rad/s ends on the circle of radius 2/pi
  const Pose2 arc = expSE2(Vec3(1, 0, kPi / 2));
  EXPECT_NEAR(arc.x, 2 / kPi, 1e-12);
  EXPECT_NEAR(arc.y, 2 / kPi, 1e-12);
}

}  // namespace
}  // namespace clb
