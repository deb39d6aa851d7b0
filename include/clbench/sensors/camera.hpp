#pragma once
/// \file The stereo camera: intrinsics (Kalibr keys), rig, rate, clip range, noise, and
/// the pixel -> ray map of a pinhole camera with radial-tangential distortion.
///
/// Optical frame `c`: z forward, x right, y down. Pixel (u, v): u to the right, v down;
/// the centre of the top-left pixel is (0, 0). The right camera sits `baseline` metres
/// along the left camera's +x: T_cl_cr = translation (baseline, 0, 0), same rotation.
#include <string>
#include <vector>

#include <Eigen/Core>

#include "clbench/config/visitor.hpp"
#include "clbench/core/geometry.hpp"

namespace clb::sensors {

/// Stereo camera parameters. Both cameras share the intrinsics (a rectified rig).
struct CameraParams {
  std::string name = "stereo";
  int width = 752;                                               ///< px
  int height = 480;                                              ///< px
  Eigen::Vector4d intrinsics{360.0653, 360.0653, 376.0, 240.0};  ///< px: fu, fv, pu, pv (Kalibr)
  std::string distortion_model = "radtan";                       ///< only "radtan" (k1, k2, p1, p2)
  Eigen::Vector4d distortion_coeffs{0.0, 0.0, 0.0, 0.0};  ///< k1, k2, p1, p2; zero: pure pinhole
  double baseline = 0.11;     ///< m, left to right camera along the left camera's +x
  double rate_hz = 30.0;      ///< Hz, frame rate
  double clip_near = 0.05;    ///< m, nearest depth (optical z) that is seen
  double clip_far = 50.0;     ///< m, farthest depth that is seen
  double noise_sigma = 0.02;  ///< Gaussian pixel noise, fraction of full scale (0..1)

  void visit(config::Visitor& v);

  double fx() const { return intrinsics[0]; }
  double fy() const { return intrinsics[1]; }
  double cx() const { return intrinsics[2]; }
  double cy() const { return intrinsics[3]; }
  /// Frame period in ns, rounded to the nearest ns.
  std::int64_t periodNs() const;
};

/// Applies the radial-tangential distortion to normalized coordinates (x/z, y/z).
Vec2 distortRadtan(const Eigen::Vector4d& coeffs, const Vec2& undistorted);

/// Projects a point in the optical frame (z > 0) to pixel coordinates, with distortion.
Vec2 projectPoint(const CameraParams& camera, const Vec3& p_c);

/// The normalized undistorted coordinates (x/z, y/z) of each pixel centre, row-major,
/// width * height entries: the ray of pixel (u, v) is (x, y, 1) in the optical frame.
/// Distortion is inverted by fixed-point iteration (converges for moderate distortion).
std::vector<Eigen::Vector2f> pixelRays(const CameraParams& camera);

/// The default mount of the left camera on the robot (the reference TurtleBot2 rig):
/// optical centre at base_link (0.15, -0.0125, 0.30) m, looking along the robot's +x,
/// image x to the robot's right (-y), image y down (-z). The right camera is `baseline`
/// further to the robot's right. Returns T_b_cl (left optical frame to base_link).
SE3 defaultLeftCameraMount();

/// The robot base pose on the floor, T_w_b, for a world pose (x m, y m, yaw rad).
SE3 basePoseOnFloor(double x, double y, double yaw_rad);

}  // namespace clb::sensors
