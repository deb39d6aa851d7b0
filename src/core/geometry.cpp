#include "clbench/core/geometry.hpp"

#include <cmath>

#include <Eigen/SVD>

namespace clb {

double wrapAngle(double angle_rad) {
  double a = std::fmod(angle_rad + kPi, 2.0 * kPi);
  if (a < 0.0) a += 2.0 * kPi;
  return a - kPi;
}

Mat3 hat(const Vec3& v) {
  Mat3 m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

Vec3 vee(const Mat3& m) { return Vec3(m(2, 1), m(0, 2), m(1, 0)); }

Mat3 expSO3(const Vec3& phi) {
  const double theta2 = phi.squaredNorm();
  const Mat3 K = hat(phi);
  double a, b;  // R = I + a K + b K^2
  if (theta2 < 1e-10) {
    a = 1.0 - theta2 / 6.0;
    b = 0.5 - theta2 / 24.0;
  } else {
    const double theta = std::sqrt(theta2);
    a = std::sin(theta) / theta;
    b = (1.0 - std::cos(theta)) / theta2;
  }
  return Mat3::Identity() + a * K + b * K * K;
}

Vec3 logSO3(const Mat3& R) {
  // via the quaternion: robust at 0 and near pi
  Quat q(R);
  q.normalize();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  const Vec3 v = q.vec();
  const double sin_half = v.norm();
  if (sin_half < 1e-10) return 2.0 * v / q.w();  // small angle: phi ~= 2 v
  const double theta = 2.0 * std::atan2(sin_half, q.w());
  return v * (theta / sin_half);
}

Mat3 rightJacobianSO3(const Vec3& phi) {
  const double theta2 = phi.squaredNorm();
  const Mat3 K = hat(phi);
  if (theta2 < 1e-10) return Mat3::Identity() - 0.5 * K + K * K / 6.0;
  const double theta = std::sqrt(theta2);
  return Mat3::Identity() - (1.0 - std::cos(theta)) / theta2 * K +
         (theta - std::sin(theta)) / (theta2 * theta) * K * K;
}

Mat3 rightJacobianInvSO3(const Vec3& phi) {
  const double theta2 = phi.squaredNorm();
  const Mat3 K = hat(phi);
  if (theta2 < 1e-10) return Mat3::Identity() + 0.5 * K + K * K / 12.0;
  const double theta = std::sqrt(theta2);
  const double c = 1.0 / theta2 - (1.0 + std::cos(theta)) / (2.0 * theta * std::sin(theta));
  return Mat3::Identity() + 0.5 * K + c * K * K;
}

Mat3 leftJacobianSO3(const Vec3& phi) { return rightJacobianSO3(-phi); }

Mat3 normalizeRotation(const Mat3& R) {
  Eigen::JacobiSVD<Mat3> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 out = svd.matrixU() * svd.matrixV().transpose();
  if (out.determinant() < 0.0) {
    Mat3 U = svd.matrixU();
    U.col(2) = -U.col(2);
    out = U * svd.matrixV().transpose();
  }
  return out;
}

double angleBetween(const Quat& a, const Quat& b) {
  return logSO3((a.conjugate() * b).normalized().toRotationMatrix()).norm();
}

Mat3 rotationFromYaw(double yaw_rad) {
  return Eigen::AngleAxisd(yaw_rad, Vec3::UnitZ()).toRotationMatrix();
}
Quat quaternionFromYaw(double yaw_rad) { return Quat(Eigen::AngleAxisd(yaw_rad, Vec3::UnitZ())); }
double yawFromRotation(const Mat3& R) { return std::atan2(R(1, 0), R(0, 0)); }
double yawFromQuaternion(const Quat& q) {
  return yawFromRotation(q.normalized().toRotationMatrix());
}

Mat3 rotationFromRollPitchYaw(double roll_rad, double pitch_rad, double yaw_rad) {
  return (Eigen::AngleAxisd(yaw_rad, Vec3::UnitZ()) * Eigen::AngleAxisd(pitch_rad, Vec3::UnitY()) *
          Eigen::AngleAxisd(roll_rad, Vec3::UnitX()))
      .toRotationMatrix();
}

SE3 makeSE3(const Mat3& R, const Vec3& t) {
  SE3 T = SE3::Identity();
  T.linear() = R;
  T.translation() = t;
  return T;
}
SE3 makeSE3(const Quat& q, const Vec3& t) { return makeSE3(q.normalized().toRotationMatrix(), t); }

namespace {
// V(phi) = Jl(phi), the matrix that maps rho to the translation in exp(se(3))
Mat3 leftJacobianV(const Vec3& phi) { return leftJacobianSO3(phi); }
}  // namespace

SE3 expSE3(const Vec6& xi) {
  const Vec3 rho = xi.head<3>();
  const Vec3 phi = xi.tail<3>();
  return makeSE3(expSO3(phi), leftJacobianV(phi) * rho);
}

Vec6 logSE3(const SE3& T) {
  const Vec3 phi = logSO3(T.linear());
  Vec6 xi;
  xi.head<3>() = leftJacobianV(phi).inverse() * T.translation();
  xi.tail<3>() = phi;
  return xi;
}

SE3 interpolate(const SE3& a, const SE3& b, double alpha) {
  const Quat qa(a.linear());
  const Quat qb(b.linear());
  return makeSE3(qa.slerp(alpha, qb), (1.0 - alpha) * a.translation() + alpha * b.translation());
}

Pose2 Pose2::operator*(const Pose2& o) const {
  const double c = std::cos(theta), s = std::sin(theta);
  return Pose2{x + c * o.x - s * o.y, y + s * o.x + c * o.y, wrapAngle(theta + o.theta)};
}

Pose2 Pose2::inverse() const {
  const double c = std::cos(theta), s = std::sin(theta);
  return Pose2{-(c * x + s * y), -(-s * x + c * y), wrapAngle(-theta)};
}

Vec2 Pose2::transform(const Vec2& p) const {
  const double c = std::cos(theta), s = std::sin(theta);
  return Vec2(x + c * p.x() - s * p.y(), y + s * p.x() + c * p.y());
}

SE3 Pose2::toSE3(double z) const { return makeSE3(rotationFromYaw(theta), Vec3(x, y, z)); }

Pose2 Pose2::fromSE3(const SE3& T) {
  return Pose2{T.translation().x(), T.translation().y(), yawFromRotation(T.linear())};
}

namespace {
/// The coefficients (sin(w)/w, (1 - cos(w))/w) of the SE(2) left Jacobian [a -b; b a].
std::pair<double, double> se2Coefficients(double w) {
  if (std::abs(w) < 1e-9) return {1.0 - w * w / 6.0, 0.5 * w};
  return {std::sin(w) / w, (1.0 - std::cos(w)) / w};
}
}  // namespace

Pose2 expSE2(const Vec3& twist) {
  const double vx = twist.x(), vy = twist.y(), w = twist.z();
  const auto [a, b] = se2Coefficients(w);
  return Pose2{a * vx - b * vy, b * vx + a * vy, wrapAngle(w)};
}

Vec3 logSE2(const Pose2& T) {
  const double w = T.theta;
  const auto [a, b] = se2Coefficients(w);
  // invert [a -b; b a]
  const double det = a * a + b * b;
  return Vec3((a * T.x + b * T.y) / det, (-b * T.x + a * T.y) / det, w);
}

}  // namespace clb
