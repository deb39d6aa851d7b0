#pragma once
/// \file Rotations and rigid motions on Eigen: SO(3), SE(3) and SE(2).
///
/// Conventions: `T_a_b` maps coordinates in frame b to frame a (p_a = T_a_b * p_b).
/// Tangent vectors of SE(3) are ordered (rho, phi): translation part first, rotation
/// second. Perturbations are on the right: R * Exp(dphi).
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace clb {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat3 = Eigen::Matrix3d;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Quat = Eigen::Quaterniond;
using SE3 = Eigen::Isometry3d;

inline constexpr double kPi = 3.14159265358979323846;
constexpr double degToRad(double deg) { return deg * kPi / 180.0; }
constexpr double radToDeg(double rad) { return rad * 180.0 / kPi; }
/// Wraps an angle to [-pi, pi).
double wrapAngle(double angle_rad);

// ---------------------------------------------------------------- SO(3)
/// Skew-symmetric matrix: hat(a) * b = a x b.
Mat3 hat(const Vec3& v);
/// Inverse of hat for a skew-symmetric matrix.
Vec3 vee(const Mat3& m);
/// Exponential map so(3) -> SO(3) (Rodrigues), exact near zero.
Mat3 expSO3(const Vec3& phi);
/// Logarithm SO(3) -> so(3); |result| <= pi. `R` must be a rotation matrix.
Vec3 logSO3(const Mat3& R);
/// Right Jacobian Jr(phi): Exp(phi + dphi) ~= Exp(phi) Exp(Jr(phi) dphi).
Mat3 rightJacobianSO3(const Vec3& phi);
/// Inverse of the right Jacobian: Log(Exp(phi) Exp(dphi)) ~= phi + Jr^-1(phi) dphi.
Mat3 rightJacobianInvSO3(const Vec3& phi);
/// Left Jacobian Jl(phi) = Jr(-phi).
Mat3 leftJacobianSO3(const Vec3& phi);
/// Re-orthonormalizes a nearly orthonormal matrix (nearest rotation, SVD).
Mat3 normalizeRotation(const Mat3& R);
/// Angle in [0, pi] of the rotation from `a` to `b`.
double angleBetween(const Quat& a, const Quat& b);

// ---------------------------------------------------------------- yaw, roll, pitch
/// Rotation about +z by `yaw_rad`.
Mat3 rotationFromYaw(double yaw_rad);
Quat quaternionFromYaw(double yaw_rad);
/// Yaw (heading) of a rotation: atan2(R(1,0), R(0,0)), in [-pi, pi].
double yawFromRotation(const Mat3& R);
double yawFromQuaternion(const Quat& q);
/// R = Rz(yaw) * Ry(pitch) * Rx(roll), angles in radians.
Mat3 rotationFromRollPitchYaw(double roll_rad, double pitch_rad, double yaw_rad);

// ---------------------------------------------------------------- SE(3)
/// Builds a rigid transform from rotation and translation.
SE3 makeSE3(const Mat3& R, const Vec3& t);
SE3 makeSE3(const Quat& q, const Vec3& t);
/// Exponential map se(3) -> SE(3); `xi` = (rho, phi).
SE3 expSE3(const Vec6& xi);
/// Logarithm SE(3) -> se(3); returns (rho, phi).
Vec6 logSE3(const SE3& T);
/// Geodesic interpolation on SO(3) x R^3: alpha = 0 gives `a`, 1 gives `b`
/// (rotation by slerp, translation linear), as used for trajectory look-ups.
SE3 interpolate(const SE3& a, const SE3& b, double alpha);

// ---------------------------------------------------------------- SE(2)
/// A planar pose (x, y, theta) in metres and radians; theta is kept in [-pi, pi).
struct Pose2 {
  double x = 0.0;
  double y = 0.0;
  double theta = 0.0;

  /// this * other: `other` expressed in this pose's frame, mapped to the parent frame.
  Pose2 operator*(const Pose2& other) const;
  Pose2 inverse() const;
  /// Maps a point from this frame to the parent frame.
  Vec2 transform(const Vec2& p) const;
  /// The planar pose as SE(3) at height z (rotation about +z).
  SE3 toSE3(double z = 0.0) const;
  /// Projects an SE(3) pose to the plane: (x, y, yaw).
  static Pose2 fromSE3(const SE3& T);
};
/// Exponential of se(2), (vx, vy, w) in the pose's own frame, for a unit time.
Pose2 expSE2(const Vec3& twist);
/// Logarithm of SE(2): (vx, vy, w).
Vec3 logSE2(const Pose2& T);

}  // namespace clb
