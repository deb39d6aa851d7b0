#include "clbench/dynamics/robot_dynamics.hpp"

#include <ode/ode.h>

#include <cstdarg>
#include <cstdio>
#include <string>

#include "clbench/core/error.hpp"
#include "clbench/core/log.hpp"

namespace clb::dynamics {
namespace {

thread_local std::int64_t t_ode_messages = 0;

std::string formatOde(const char* msg, va_list ap) {
  char buffer[512];
  std::vsnprintf(buffer, sizeof(buffer), msg, ap);
  return buffer;
}

// ODE terminates the process itself after an error or debug message (its dError and
// dDebug exit/abort once the handler returns); info messages are recoverable.
void onOdeError(int errnum, const char* msg, va_list ap) {
  ++t_ode_messages;
  log::error("ODE error ", errnum, ": ", formatOde(msg, ap));
}
void onOdeDebug(int errnum, const char* msg, va_list ap) {
  ++t_ode_messages;
  log::error("ODE internal error ", errnum, ": ", formatOde(msg, ap));
}
void onOdeMessage(int errnum, const char* msg, va_list ap) {
  ++t_ode_messages;
  log::warning("ODE message ", errnum, ": ", formatOde(msg, ap));
}

/// dInitODE2 once per process (thread-safe static initialisation), dCloseODE at exit.
class OdeLibrary {
 public:
  OdeLibrary() {
    CLB_CHECK(dInitODE2(0) != 0, "dInitODE2 failed");
    dSetErrorHandler(&onOdeError);
    dSetDebugHandler(&onOdeDebug);
    dSetMessageHandler(&onOdeMessage);
  }
  ~OdeLibrary() { dCloseODE(); }
  OdeLibrary(const OdeLibrary&) = delete;
  OdeLibrary& operator=(const OdeLibrary&) = delete;
};

void ensureOdeForThisThread() {
  static OdeLibrary library;
  // per-thread collision data; repeated calls on one thread are cheap no-ops
  CLB_CHECK(dAllocateODEDataForThread(dAllocateMaskAll) != 0, "dAllocateODEDataForThread failed");
}

Vec3 toVec3(const dReal* p) { return Vec3(p[0], p[1], p[2]); }

}  // namespace

std::int64_t odeMessagesOnThisThread() { return t_ode_messages; }

Vec3 FrameState::specificForce(double gravity) const {
  return R_w_f().transpose() * (a_w + Vec3(0.0, 0.0, gravity));
}

WheelSpeeds wheelSpeedsFor(double v, double w, double wheel_radius, double wheel_separation) {
  return {.left = (v - 0.5 * w * wheel_separation) / wheel_radius,
          .right = (v + 0.5 * w * wheel_separation) / wheel_radius};
}

struct RobotDynamics::Ode {
  dWorldID world = nullptr;
  dJointGroupID contacts = nullptr;
  dBodyID chassis = nullptr;
  dBodyID wheel[2] = {nullptr, nullptr};  // left, right
  dJointID hinge[2] = {nullptr, nullptr};
  dGeomID floor = nullptr;
  dGeomID wheel_geom[2] = {nullptr, nullptr};
  dGeomID caster_geom[2] = {nullptr, nullptr};  // front, back
  dSurfaceParameters wheel_surface{};
  dSurfaceParameters caster_surface{};

  ~Ode() {
    for (dGeomID g : {floor, wheel_geom[0], wheel_geom[1], caster_geom[0], caster_geom[1]}) {
      if (g != nullptr) dGeomDestroy(g);
    }
    if (contacts != nullptr) dJointGroupDestroy(contacts);
    if (world != nullptr) dWorldDestroy(world);  // also destroys bodies and joints
  }
};

namespace {
/// Soft contact from a spring-damper: ERP = h kp / (h kp + kd), CFM = 1 / (h kp + kd).
dSurfaceParameters surfaceFor(double mu, double kp, double kd, double h) {
  dSurfaceParameters s{};
  s.mode = dContactApprox1 | dContactSoftERP | dContactSoftCFM;
  s.mu = mu;
  s.soft_erp = h * kp / (h * kp + kd);
  s.soft_cfm = 1.0 / (h * kp + kd);
  return s;
}

void setPose(dBodyID body, const SE3& T_w) {
  const Vec3 p = T_w.translation();
  dBodySetPosition(body, p.x(), p.y(), p.z());
  const Quat q(T_w.linear());
  const dQuaternion dq = {q.w(), q.x(), q.y(), q.z()};
  dBodySetQuaternion(body, dq);
}
}  // namespace

RobotDynamics::RobotDynamics(const RobotParams& params, const Pose2& start_w, TimeNs t0_ns,
                             std::uint64_t ode_seed)
    : params_(params), ode_(std::make_unique<Ode>()), t_(t0_ns) {
  if (params_.physics_step_ns <= 0 || params_.chassis_mass <= 0.0 ||
      params_.chassis_inertia.minCoeff() <= 0.0 || params_.wheel_mass <= 0.0 ||
      params_.wheel_radius <= params_.base_link_height ||
      params_.caster_radius <= params_.base_link_height) {
    throw InvalidArgument(
        "robot parameters: need physics_step_ns > 0, positive masses and inertia, and "
        "wheel and caster radii above base_link_height");
  }
  ensureOdeForThisThread();
  dRandSetSeed(static_cast<unsigned long>(ode_seed));
  messages_at_start_ = t_ode_messages;
  T_com_b_ = SE3::Identity();
  T_com_b_.translation() = -params_.chassis_com;

  Ode& o = *ode_;
  const double h = params_.stepSeconds();
  o.world = dWorldCreate();
  dWorldSetGravity(o.world, 0.0, 0.0, -params_.gravity);
  o.contacts = dJointGroupCreate(0);
  o.floor = dCreatePlane(nullptr, 0.0, 0.0, 1.0, 0.0);
  o.wheel_surface = surfaceFor(params_.wheel_mu, params_.contact_kp, params_.contact_kd, h);
  o.caster_surface = surfaceFor(params_.caster_mu, params_.contact_kp, params_.contact_kd, h);

  const SE3 T_w_b = start_w.toSE3(params_.base_link_height);
  const Mat3 R_w_b = T_w_b.linear();

  // chassis: the body frame sits at the CoM, axes along base_link
  o.chassis = dBodyCreate(o.world);
  dMass mass;
  dMassSetZero(&mass);
  mass.mass = params_.chassis_mass;
  mass.I[0] = params_.chassis_inertia.x();
  mass.I[5] = params_.chassis_inertia.y();
  mass.I[10] = params_.chassis_inertia.z();
  CLB_CHECK(dMassCheck(&mass) != 0, "invalid chassis mass");
  dBodySetMass(o.chassis, &mass);
  setPose(o.chassis, T_w_b * T_com_b_.inverse());

  // casters: frictionless spheres on the chassis, touching the floor at rest
  const double caster_z = params_.caster_radius - params_.base_link_height;
  const double caster_x[2] = {params_.front_caster_x, params_.back_caster_x};
  for (int i = 0; i < 2; ++i) {
    o.caster_geom[i] = dCreateSphere(nullptr, params_.caster_radius);
    dGeomSetBody(o.caster_geom[i], o.chassis);
    const Vec3 offset = Vec3(caster_x[i], 0.0, caster_z) - params_.chassis_com;
    dGeomSetOffsetPosition(o.caster_geom[i], offset.x(), offset.y(), offset.z());
  }

  // drive wheels: solid cylinders about y, contact modelled by a sphere of the wheel radius
  // (one contact point under the axle, as a thin wheel has)
  const double axle_z = params_.wheel_radius - params_.base_link_height;
  const double side[2] = {+1.0, -1.0};  // left at +y
  const Vec3 axis_w = R_w_b * Vec3::UnitY();
  for (int i = 0; i < 2; ++i) {
    o.wheel[i] = dBodyCreate(o.world);
    dMass wheel_mass;
    dMassSetCylinderTotal(&wheel_mass, params_.wheel_mass, 2, params_.wheel_radius,
                          params_.wheel_width);
    dBodySetMass(o.wheel[i], &wheel_mass);
    const SE3 T_w_wheel =
        T_w_b *
        makeSE3(Mat3::Identity(), Vec3(0.0, side[i] * 0.5 * params_.wheel_separation, axle_z));
    setPose(o.wheel[i], T_w_wheel);
    o.wheel_geom[i] = dCreateSphere(nullptr, params_.wheel_radius);
    dGeomSetBody(o.wheel_geom[i], o.wheel[i]);

    // hinge rate = wheel spin minus chassis spin about the axle: positive drives forward
    o.hinge[i] = dJointCreateHinge(o.world, nullptr);
    dJointAttach(o.hinge[i], o.wheel[i], o.chassis);
    const Vec3 anchor = T_w_wheel.translation();
    dJointSetHingeAnchor(o.hinge[i], anchor.x(), anchor.y(), anchor.z());
    dJointSetHingeAxis(o.hinge[i], axis_w.x(), axis_w.y(), axis_w.z());
    dJointSetHingeParam(o.hinge[i], dParamFMax, params_.wheel_max_torque);
    dJointSetHingeParam(o.hinge[i], dParamVel, 0.0);
  }
  // exact exponential orientation update: motion within a step is a constant twist
  for (dBodyID body : {o.chassis, o.wheel[0], o.wheel[1]}) {
    dBodySetFiniteRotationMode(body, 1);
    dBodySetFiniteRotationAxis(body, 0.0, 0.0, 0.0);
  }
  settle();
}

void RobotDynamics::settle() {
  // the robot is built touching the floor; let the contacts take its weight (a few um of
  // compression, a short bounce), then clear every velocity so the episode starts at rest
  for (int k = 0; k < kSettleSteps; ++k) step();
  for (dBodyID body : {ode_->chassis, ode_->wheel[0], ode_->wheel[1]}) {
    dBodySetLinearVel(body, 0.0, 0.0, 0.0);
    dBodySetAngularVel(body, 0.0, 0.0, 0.0);
  }
  t_ -= kSettleSteps * params_.physics_step_ns;
  curr_ = readChassis();
  prev_ = curr_;
}

RobotDynamics::~RobotDynamics() = default;

void RobotDynamics::command(double v, double w) {
  command_v_ = v;
  command_w_ = w;
  last_command_ns_ = t_;
  has_command_ = true;
}

WheelSpeeds RobotDynamics::wheelTargets() const {
  const TimeNs timeout_ns = fromSeconds(params_.command_timeout);
  if (!has_command_ || t_ - last_command_ns_ >= timeout_ns) return {};
  return wheelSpeedsFor(command_v_, command_w_, params_.wheel_radius, params_.wheel_separation);
}

void RobotDynamics::step() {
  Ode& o = *ode_;
  const WheelSpeeds target = wheelTargets();
  dJointSetHingeParam(o.hinge[0], dParamVel, target.left);
  dJointSetHingeParam(o.hinge[1], dParamVel, target.right);

  // contacts: each sphere against the floor plane (at most one point each)
  const auto collide = [&o](dGeomID geom, const dSurfaceParameters& surface) {
    dContact contact{};
    if (dCollide(geom, o.floor, 1, &contact.geom, sizeof(dContact)) == 0) return;
    contact.surface = surface;
    const dJointID joint = dJointCreateContact(o.world, o.contacts, &contact);
    dJointAttach(joint, dGeomGetBody(geom), nullptr);
  };
  for (int i = 0; i < 2; ++i) collide(o.wheel_geom[i], o.wheel_surface);
  for (int i = 0; i < 2; ++i) collide(o.caster_geom[i], o.caster_surface);

  CLB_CHECK(dWorldStep(o.world, params_.stepSeconds()) != 0, "dWorldStep ran out of memory");
  dJointGroupEmpty(o.contacts);
  prev_ = curr_;
  curr_ = readChassis();
  t_ += params_.physics_step_ns;
}

TimeNs RobotDynamics::stepTo(TimeNs t_ns) {
  while (t_ < t_ns) step();
  return t_;
}

RobotDynamics::BodyState RobotDynamics::readChassis() const {
  const dBodyID body = ode_->chassis;
  const dReal* q = dBodyGetQuaternion(body);
  BodyState s;
  s.T_w_com = makeSE3(Quat(q[0], q[1], q[2], q[3]).normalized(), toVec3(dBodyGetPosition(body)));
  s.v_w = toVec3(dBodyGetLinearVel(body));
  s.omega_w = toVec3(dBodyGetAngularVel(body));
  return s;
}

FrameState RobotDynamics::frameFrom(const SE3& T_w_com, const SE3& T_b_s, TimeNs t_ns) const {
  const SE3 T_com_s = T_com_b_ * T_b_s;
  const Vec3 r_com = T_com_s.translation();  // lever arm in the CoM frame
  const auto point_velocity = [&r_com](const BodyState& b) -> Vec3 {
    return b.v_w + b.omega_w.cross(b.T_w_com.linear() * r_com);
  };
  FrameState s;
  s.t_ns = t_ns;
  s.T_w_f = T_w_com * T_com_s;
  s.omega_w = curr_.omega_w;
  s.v_w = curr_.v_w + curr_.omega_w.cross(T_w_com.linear() * r_com);
  s.a_w = (point_velocity(curr_) - point_velocity(prev_)) / params_.stepSeconds();
  return s;
}

FrameState RobotDynamics::frameState(const SE3& T_b_s) const {
  return frameFrom(curr_.T_w_com, T_b_s, t_);
}

FrameState RobotDynamics::frameStateAt(const SE3& T_b_s, TimeNs t_ns) const {
  if (t_ns == t_) return frameState(T_b_s);
  CLB_CHECK(t_ns < t_ && t_ns > t_ - params_.physics_step_ns, "frameStateAt(", t_ns,
            ") outside the last step (", t_ - params_.physics_step_ns, ", ", t_, "]");
  const double alpha =
      1.0 - static_cast<double>(t_ - t_ns) / static_cast<double>(params_.physics_step_ns);
  return frameFrom(interpolate(prev_.T_w_com, curr_.T_w_com, alpha), T_b_s, t_ns);
}

std::int64_t RobotDynamics::odeMessageCount() const { return t_ode_messages - messages_at_start_; }

}  // namespace clb::dynamics
