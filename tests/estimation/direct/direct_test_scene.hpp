#pragma once
// Test helper for the direct estimator: a textured plane z = depth (camera frame of the
// reference) seen by pinhole cameras, rendered analytically (no noise).
#include <cmath>

#include "clbench/core/geometry.hpp"
#include "clbench/sensors/camera.hpp"
#include "clbench/render/renderer.hpp"

namespace clb::estimation::direct::testing {

/// A corner-rich texture (gray levels) on the plane, (x, y) in metres: coarse waves for
/// the coarse pyramid levels, fine ones (periods of 6-12 cm) for 8-px patches at 2-3 m.
inline double planeTexture(double x, double y) {
  return 128.0 + 35.0 * std::sin(7.0 * x) * std::sin(5.0 * y) +
         25.0 * std::sin(53.0 * x + 21.0 * y) + 25.0 * std::cos(67.0 * y - 31.0 * x) +
         15.0 * std::sin(97.0 * x) * std::cos(89.0 * y);
}

/// The image of the plane z = depth of frame `ref` seen by a camera at T_ref_cam.
inline sensors::Image8 renderPlane(const sensors::CameraParams& c, double depth,
                                   const SE3& T_ref_cam) {
  sensors::Image8 img{c.width, c.height,
                      std::vector<std::uint8_t>(static_cast<std::size_t>(c.width * c.height))};
  for (int v = 0; v < c.height; ++v) {
    for (int u = 0; u < c.width; ++u) {
      const Vec3 d = T_ref_cam.linear() * Vec3((u - c.cx()) / c.fx(), (v - c.cy()) / c.fy(), 1.0);
      const Vec3 o = T_ref_cam.translation();
      const double s = (depth - o.z()) / d.z();
      const Vec3 p = o + s * d;
      const double g = std::clamp(planeTexture(p.x(), p.y()), 0.0, 255.0);
      img.pixels[static_cast<std::size_t>(v * c.width + u)] =
          static_cast<std::uint8_t>(std::lround(g));
    }
  }
  return img;
}

}  // namespace clb::estimation::direct::testing
