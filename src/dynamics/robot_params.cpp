#include "clbench/dynamics/robot_params.hpp"

namespace clb::dynamics {

SE3 MountParams::T_b_s() const {
  const Quat q(orientation_wxyz[0], orientation_wxyz[1], orientation_wxyz[2], orientation_wxyz[3]);
  return makeSE3(q.normalized(), position);
}

SE3 RobotParams::T_b_right_camera() const {
  const SE3 T_b_l = left_camera_mount.T_b_s();
  SE3 T_l_r = SE3::Identity();
  T_l_r.translation() = Vec3(stereo_baseline, 0.0, 0.0);
  return T_b_l * T_l_r;
}

}  // namespace clb::dynamics
