#include "clbench/sensors/camera.hpp"

#include <cmath>

#include "clbench/core/error.hpp"

namespace clb::sensors {

void CameraParams::visit(config::Visitor& v) {
  v.field("name", name, {.doc = "camera name"});
  v.field("width", width, {.unit = "px", .doc = "image width", .rule = config::inRange(4, 16384)});
  v.field("height", height,
          {.unit = "px", .doc = "image height", .rule = config::inRange(4, 16384)});
  v.field("intrinsics", intrinsics, {.unit = "px", .doc = "fu, fv, pu, pv (Kalibr)"});
  v.field("distortion_model", distortion_model,
          {.doc = "lens distortion model", .rule = config::oneOf({"radtan"})});
  v.field("distortion_coeffs", distortion_coeffs, {.doc = "radtan k1, k2, p1, p2; zero: pinhole"});
  config::Rule on_a_robot = config::positive();  // a huge baseline puts rays outside Embree's range
  on_a_robot.max = 2.0;
  v.field("baseline", baseline,
          {.unit = "m", .doc = "left to right camera along +x", .rule = on_a_robot});
  v.field("rate_hz", rate_hz,
          {.unit = "Hz", .doc = "frame rate", .rule = config::inRange(0.1, 1000)});
  v.field("clip_near", clip_near,
          {.unit = "m", .doc = "nearest visible depth", .rule = config::positive()});
  v.field("clip_far", clip_far,
          {.unit = "m", .doc = "farthest visible depth", .rule = config::positive()});
  v.field("noise_sigma", noise_sigma,
          {.doc = "Gaussian pixel noise, fraction of full scale", .rule = config::inRange(0, 1)});
  v.require(intrinsics[0] > 0 && intrinsics[1] > 0, "intrinsics", "focal lengths must be > 0");
  v.require(clip_far > clip_near, "clip_far", "must be greater than clip_near");
}

std::int64_t CameraParams::periodNs() const { return std::llround(1e9 / rate_hz); }

Vec2 distortRadtan(const Eigen::Vector4d& k, const Vec2& p) {
  const double x = p.x(), y = p.y(), r2 = x * x + y * y;
  const double radial = 1.0 + k[0] * r2 + k[1] * r2 * r2;
  return {x * radial + 2 * k[2] * x * y + k[3] * (r2 + 2 * x * x),
          y * radial + k[2] * (r2 + 2 * y * y) + 2 * k[3] * x * y};
}

Vec2 projectPoint(const CameraParams& camera, const Vec3& p_c) {
  CLB_CHECK(p_c.z() > 0, "point behind the camera");
  const Vec2 d =
      distortRadtan(camera.distortion_coeffs, Vec2(p_c.x() / p_c.z(), p_c.y() / p_c.z()));
  return {camera.fx() * d.x() + camera.cx(), camera.fy() * d.y() + camera.cy()};
}

std::vector<Eigen::Vector2f> pixelRays(const CameraParams& camera) {
  std::vector<Eigen::Vector2f> rays(static_cast<std::size_t>(camera.width) *
                                    static_cast<std::size_t>(camera.height));
  const bool distorted = camera.distortion_coeffs.squaredNorm() > 0;
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      const Vec2 target((u - camera.cx()) / camera.fx(), (v - camera.cy()) / camera.fy());
      Vec2 p = target;
      if (distorted) {
        // fixed point: p = target - (distort(p) - p)
        for (int it = 0; it < 40; ++it)
          p = target - (distortRadtan(camera.distortion_coeffs, p) - p);
      }
      rays[static_cast<std::size_t>(v) * static_cast<std::size_t>(camera.width) +
           static_cast<std::size_t>(u)] = p.cast<float>();
    }
  }
  return rays;
}

SE3 defaultLeftCameraMount() {
  // optical axes in base_link: z_c = +x_b, x_c = -y_b, y_c = -z_b
  Mat3 R_b_c;
  R_b_c.col(0) = Vec3(0, -1, 0);
  R_b_c.col(1) = Vec3(0, 0, -1);
  R_b_c.col(2) = Vec3(1, 0, 0);
  return makeSE3(R_b_c, Vec3(0.15, -0.0125, 0.30));
}

SE3 basePoseOnFloor(double x, double y, double yaw_rad) {
  return makeSE3(rotationFromYaw(yaw_rad), Vec3(x, y, 0.0));
}

}  // namespace clb::sensors
