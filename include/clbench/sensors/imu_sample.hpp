#pragma once
/// \file What an IMU delivers: one reading, as an estimator or a recording sees it (the
/// simulated IMU that produces it is in imu.hpp).
#include "clbench/core/geometry.hpp"
#include "clbench/core/time.hpp"

namespace clb::sensors {

/// One IMU reading, in the IMU frame.
struct ImuSample {
  TimeNs t_ns = 0;
  Vec3 gyro = Vec3::Zero();   ///< rad/s, angular rate of the IMU frame
  Vec3 accel = Vec3::Zero();  ///< m/s^2, specific force (reads +g up at rest)
};

}  // namespace clb::sensors
