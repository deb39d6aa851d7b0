#pragma once
/// \file Parameters of the simulated differential-drive robot (TurtleBot2 / Kobuki base)
/// and the poses of the sensors mounted on it.
///
/// Frames: `base_link` has x forward, y left, z up, its origin on the axis of the base
/// cylinder, `base_link_height` above the floor when the robot rests on a flat floor.
/// A mount gives the sensor frame s in base_link: T_b_s maps sensor coordinates to
/// base_link coordinates.
#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <string>

#include "clbench/config/visitor.hpp"
#include "clbench/core/geometry.hpp"

namespace clb::dynamics {

/// A sensor frame fixed to the base: position and orientation in base_link.
struct MountParams {
  Vec3 position{0.0, 0.0, 0.0};                          ///< m, origin of s in base_link
  Eigen::Vector4d orientation_wxyz{1.0, 0.0, 0.0, 0.0};  ///< unit quaternion (w, x, y, z) of R_b_s

  /// T_b_s: maps sensor coordinates to base_link coordinates (quaternion normalised).
  SE3 T_b_s() const;

  void visit(config::Visitor& v) {
    v.field("position", position,
            {.unit = "m", .doc = "sensor origin in base_link", .rule = config::inRange(-2, 2)});
    v.field("orientation_wxyz", orientation_wxyz,
            {.doc = "unit quaternion (w, x, y, z) rotating sensor axes into base_link"});
    v.require(std::abs(orientation_wxyz.norm() - 1.0) < 1e-3, "orientation_wxyz",
              "must be a unit quaternion (norm within 1e-3 of 1)");
  }
};

/// The robot: rigid bodies, wheel drive, contacts, physics step and sensor mounts.
/// Defaults are the reference TurtleBot2 figures (../shared/reference/benchmark-setup.md).
struct RobotParams {
  std::string name = "turtlebot2";

  // chassis: one rigid body, a cylinder about base_link's z axis
  double chassis_mass = 2.4;                          ///< kg
  Vec3 chassis_inertia{0.019995, 0.019995, 0.03675};  ///< kg m^2, principal, about the CoM
  Vec3 chassis_com{0.0, 0.0, 0.05949};                ///< m, centre of mass in base_link
  double chassis_radius = 0.178;                      ///< m (documentation of the shape)
  double chassis_height = 0.109;                      ///< m (documentation of the shape)
  double base_link_height = 0.0102;                   ///< m, base_link above the floor at rest

  // wheels: two driven wheels on hinges about base_link's y axis, axles at wheel_radius
  double wheel_radius = 0.035;      ///< m
  double wheel_separation = 0.230;  ///< m, distance between the wheel contact points
  double wheel_width = 0.0206;      ///< m, for the wheel's inertia
  double wheel_mass = 0.05;         ///< kg, each wheel (solid cylinder inertia)
  double wheel_max_torque = 1.0;    ///< N m, motor torque limit of the velocity servo
  double wheel_mu = 1.0;            ///< Coulomb friction coefficient, wheel-floor
  double command_timeout = 0.6;     ///< s; no new command for this long -> wheels stop

  // casters: frictionless spheres fixed to the chassis, touching the floor at rest
  double caster_radius = 0.017;   ///< m
  double front_caster_x = 0.115;  ///< m, in base_link
  double back_caster_x = -0.135;  ///< m, in base_link
  double caster_mu = 0.0;         ///< friction coefficient, caster-floor

  // contacts and physics
  double contact_kp = 1e6;                   ///< N/m, contact stiffness (-> ODE ERP/CFM)
  double contact_kd = 100.0;                 ///< N s/m, contact damping (-> ODE ERP/CFM)
  double gravity = 9.8;                      ///< m/s^2, along -z of the world
  std::int64_t physics_step_ns = 1'000'000;  ///< ns, fixed integration step (1 kHz)

  // sensor mounts
  MountParams imu_mount{{0.056, 0.062, 0.0202}, {1.0, 0.0, 0.0, 0.0}};
  /// Left camera, optical frame (z forward, x right, y down).
  MountParams left_camera_mount{{0.15, -0.0125, 0.30}, {0.5, -0.5, 0.5, -0.5}};
  double stereo_baseline = 0.11;  ///< m, right camera at +baseline along the left camera's x

  /// T_b_c of the right camera: the left camera's mount shifted by the baseline along its x.
  SE3 T_b_right_camera() const;
  /// Fixed step in seconds.
  double stepSeconds() const { return static_cast<double>(physics_step_ns) * 1e-9; }

  void visit(config::Visitor& v) {
    using config::atLeast;
    using config::positive;
    // bounds keep the physics sane: far beyond a TurtleBot-class base either way, well
    // short of values that overflow ODE's solver or fail its mass check (which abort)
    const auto upTo = [](double max) {
      config::Rule r = positive();
      r.max = max;
      return r;
    };
    v.field("name", name, {.doc = "label used in reports"});
    v.field("chassis_mass", chassis_mass,
            {.unit = "kg", .doc = "mass of the base", .rule = config::inRange(1e-3, 1000)});
    v.field("chassis_inertia", chassis_inertia,
            {.unit = "kg m^2",
             .doc = "principal inertia of the base about its CoM (x, y, z)",
             .rule = config::inRange(1e-9, 100)});
    v.field("chassis_com", chassis_com,
            {.unit = "m",
             .doc = "centre of mass of the base in base_link",
             .rule = config::inRange(-1, 1)});
    v.field("chassis_radius", chassis_radius,
            {.unit = "m", .doc = "base cylinder radius", .rule = positive()});
    v.field("chassis_height", chassis_height,
            {.unit = "m", .doc = "base cylinder height", .rule = positive()});
    v.field(
        "base_link_height", base_link_height,
        {.unit = "m", .doc = "height of base_link above the floor at rest", .rule = atLeast(0)});
    v.field("wheel_radius", wheel_radius,
            {.unit = "m", .doc = "drive wheel radius", .rule = config::inRange(1e-3, 1)});
    v.field("wheel_separation", wheel_separation,
            {.unit = "m", .doc = "distance between the drive wheels", .rule = upTo(5)});
    v.field("wheel_width", wheel_width,
            {.unit = "m", .doc = "drive wheel width (inertia)", .rule = upTo(1)});
    v.field("wheel_mass", wheel_mass,
            {.unit = "kg", .doc = "mass of each drive wheel", .rule = config::inRange(1e-3, 100)});
    v.field(
        "wheel_max_torque", wheel_max_torque,
        {.unit = "N m", .doc = "torque limit of each wheel's velocity servo", .rule = positive()});
    v.field("wheel_mu", wheel_mu, {.doc = "wheel-floor friction coefficient", .rule = atLeast(0)});
    v.field(
        "command_timeout", command_timeout,
        {.unit = "s", .doc = "wheels stop when no command came for this long", .rule = upTo(3600)});
    v.field("caster_radius", caster_radius,
            {.unit = "m", .doc = "caster sphere radius", .rule = upTo(1)});
    v.field("front_caster_x", front_caster_x,
            {.unit = "m", .doc = "front caster x in base_link", .rule = config::inRange(-2, 2)});
    v.field("back_caster_x", back_caster_x,
            {.unit = "m", .doc = "back caster x in base_link", .rule = config::inRange(-2, 2)});
    v.field("caster_mu", caster_mu,
            {.doc = "caster-floor friction coefficient", .rule = atLeast(0)});
    v.field("contact_kp", contact_kp,
            {.unit = "N/m", .doc = "contact stiffness", .rule = positive()});
    v.field("contact_kd", contact_kd,
            {.unit = "N s/m", .doc = "contact damping", .rule = atLeast(0)});
    v.field(
        "gravity", gravity,
        {.unit = "m/s^2", .doc = "gravity magnitude (world -z)", .rule = config::inRange(0, 100)});
    v.field("physics_step_ns", physics_step_ns,
            {.unit = "ns", .doc = "fixed physics step", .rule = config::inRange(1e4, 1e8)});
    v.field("imu_mount", imu_mount, {.doc = "IMU frame in base_link"});
    v.field("left_camera_mount", left_camera_mount,
            {.doc = "left camera optical frame (z forward, x right, y down) in base_link"});
    v.field("stereo_baseline", stereo_baseline,
            {.unit = "m",
             .doc = "right camera offset along the left camera's x axis",
             .rule = upTo(2)});
    v.require(chassis_inertia.minCoeff() > 0.0, "chassis_inertia", "every entry must be > 0");
    v.require(wheel_radius > base_link_height, "wheel_radius",
              "must exceed base_link_height (the axle sits above base_link)");
    v.require(caster_radius > base_link_height, "caster_radius", "must exceed base_link_height");
    v.require(
        front_caster_x > 0.0 && back_caster_x < 0.0, "front_caster_x",
        "the front caster must be ahead of base_link (x > 0) and the back one behind (x < 0)");
  }
};

}  // namespace clb::dynamics
