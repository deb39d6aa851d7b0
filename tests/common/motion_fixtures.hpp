#pragma once
// Test fixtures: known analytic motions for the estimators' synthetic runs.
#include <cmath>

#include "clbench/core/geometry.hpp"
#include "clbench/core/time.hpp"
#include "clbench/dynamics/robot_dynamics.hpp"

namespace clb::testing {

/// A planar figure eight, heading along the velocity: p = (A sin wt, B sin 2wt, 0).
struct FigureEight {
  double a = 2.0, b = 1.0, w = 0.4;
  dynamics::FrameState at(TimeNs t_ns) const {
    const double t = toSeconds(t_ns);
    const Vec3 p(a * std::sin(w * t), b * std::sin(2 * w * t), 0.0);
    const Vec3 v(a * w * std::cos(w * t), 2 * b * w * std::cos(2 * w * t), 0.0);
    dynamics::FrameState s;
    s.t_ns = t_ns;
    s.T_w_f = makeSE3(rotationFromYaw(std::atan2(v.y(), v.x())), p);
    s.v_w = v;
    return s;
  }
};

}  // namespace clb::testing
