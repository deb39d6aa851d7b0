#pragma once
/// \file The rigid-body simulation of the differential-drive robot (ODE).
///
/// One `RobotDynamics` is one episode's physics: an ODE world with the chassis, two drive
/// wheels on velocity-controlled hinges, frictionless casters and a floor plane, stepped
/// with `dWorldStep` (the direct, deterministic solver) at a fixed step. The same
/// commands at the same times give the same states, bit for bit.
///
/// Motion within one step: ODE's semi-implicit Euler moves every body with the step's
/// new velocity, and (finite rotation mode) rotates it by the exact exponential of the
/// step's angular velocity. So over (t_n, t_n+1] a body translates and rotates at
/// constant rates; `frameStateAt` evaluates that motion exactly at any time in the last
/// step, and accelerations are the step's velocity change divided by the step.
#include <cstdint>
#include <memory>

#include "clbench/core/geometry.hpp"
#include "clbench/core/time.hpp"
#include "clbench/dynamics/robot_params.hpp"

namespace clb::dynamics {

/// The true kinematic state of a frame f rigidly attached to the base, at time `t_ns`.
/// Velocities are those of the frame's origin; world quantities are in the world frame
/// (z up, gravity along -z); body quantities in frame f.
struct FrameState {
  TimeNs t_ns = 0;
  SE3 T_w_f = SE3::Identity();  ///< maps frame f to the world
  Vec3 v_w = Vec3::Zero();      ///< m/s, velocity of f's origin, in the world
  Vec3 omega_w = Vec3::Zero();  ///< rad/s, angular velocity, in the world
  Vec3 a_w = Vec3::Zero();  ///< m/s^2, acceleration of f's origin over the last step, in the world

  Mat3 R_w_f() const { return T_w_f.linear(); }
  Vec3 v_f() const { return R_w_f().transpose() * v_w; }          ///< velocity in f
  Vec3 omega_f() const { return R_w_f().transpose() * omega_w; }  ///< angular velocity in f
  Vec3 a_f() const { return R_w_f().transpose() * a_w; }          ///< acceleration in f
  /// Specific force in f (what an ideal accelerometer reads): R_f_w (a_w - g_w),
  /// g_w = (0, 0, -gravity).
  Vec3 specificForce(double gravity) const;
};

/// Wheel angular speeds (rad/s, positive drives forward) for a body twist: linear speed
/// `v` (m/s, along base_link x) and yaw rate `w` (rad/s, about z).
struct WheelSpeeds {
  double left = 0.0;
  double right = 0.0;
};
WheelSpeeds wheelSpeedsFor(double v, double w, double wheel_radius, double wheel_separation);

/// Number of ODE error, debug and info messages reported on the calling thread since the
/// process started. ODE's handlers are routed to clbench's log; `RobotDynamics` reports
/// its own episode's share.
std::int64_t odeMessagesOnThisThread();

/// The ODE simulation of one robot in one episode.
class RobotDynamics {
 public:
  /// Places the robot at rest on the floor at planar pose `start_w` (x, y, yaw of
  /// base_link in the world), at time `t0_ns`, and seeds ODE's global random generator
  /// with `ode_seed` (dWorldStep does not draw from it; seeding makes that irrelevant).
  /// Before t0 the robot settles on its contacts for `kSettleSteps` steps (they compress
  /// by a few micrometres) and its velocities are cleared, so at t0 it is at rest in
  /// equilibrium: the IMU reads gravity from the first sample on.
  /// Throws InvalidArgument for inconsistent parameters.
  RobotDynamics(const RobotParams& params, const Pose2& start_w, TimeNs t0_ns = 0,
                std::uint64_t ode_seed = 0);
  ~RobotDynamics();
  RobotDynamics(const RobotDynamics&) = delete;
  RobotDynamics& operator=(const RobotDynamics&) = delete;

  /// Sets the commanded body twist (v m/s, w rad/s) at the current time. It drives the
  /// wheel servos from the next step on, until a new command or until
  /// `command_timeout` passes without one (then the wheels are commanded to stop).
  void command(double v, double w);

  /// Advances one fixed step.
  void step();
  /// Advances whole steps until `time() >= t_ns` (no-op when already there), so the
  /// returned time is the first step boundary at or after `t_ns`.
  TimeNs stepTo(TimeNs t_ns);

  TimeNs time() const { return t_; }
  TimeNs stepNs() const { return params_.physics_step_ns; }
  const RobotParams& params() const { return params_; }

  /// The state of base_link now.
  FrameState baseState() const { return frameState(SE3::Identity()); }
  /// The state of a frame with extrinsic T_b_s (sensor to base_link) now.
  FrameState frameState(const SE3& T_b_s) const;
  /// The state at `t_ns` within the last step: precondition time() - stepNs() <= t_ns <=
  /// time() (or t_ns == time() before the first step). Exact for the integrator.
  FrameState frameStateAt(const SE3& T_b_s, TimeNs t_ns) const;

  /// Wheel speed targets currently sent to the servos (after the timeout rule), rad/s.
  WheelSpeeds wheelTargets() const;
  /// ODE messages (errors, debug, info) reported since this episode started.
  std::int64_t odeMessageCount() const;

 private:
  static constexpr int kSettleSteps = 300;
  void settle();
  struct Ode;  // the ODE world, bodies, joints and geoms
  /// Pose and velocity of the chassis CoM at a step boundary.
  struct BodyState {
    SE3 T_w_com = SE3::Identity();
    Vec3 v_w = Vec3::Zero();
    Vec3 omega_w = Vec3::Zero();
  };
  BodyState readChassis() const;
  /// The state of frame s given the CoM pose at the query time and the step's motion.
  FrameState frameFrom(const SE3& T_w_com, const SE3& T_b_s, TimeNs t_ns) const;

  RobotParams params_;
  std::unique_ptr<Ode> ode_;
  TimeNs t_;
  TimeNs last_command_ns_ = 0;
  bool has_command_ = false;
  double command_v_ = 0.0;
  double command_w_ = 0.0;
  BodyState prev_;  // at t_ - step
  BodyState curr_;  // at t_
  SE3 T_com_b_;     // base_link in the chassis CoM frame
  std::int64_t messages_at_start_ = 0;
};

}  // namespace clb::dynamics
