#include "baton/sim/mujoco_world.hpp"

#include <mujoco/mujoco.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <mutex>
#include <vector>

#include "baton/error.hpp"
#include "mujoco_names.hpp"

namespace baton::sim {

namespace {

constexpr double kHoldForce = 0.2;  // a finger presses the rod with more than this: touching [N]
// The fingers settle on a rod within this long of the hand's closing: their actuator follows the
// hand's closure with a lag, and the first finger to touch a rod off the palm's centre pushes it
// across to the other (56 ms in `workspace-0154`, the one late grasp of `workspace --world mujoco
// --n 200`; up to 0.15 s with fingers further in front of the rod, docs/physics.md) [s].
constexpr double kGraspSettleTime = 0.3;
constexpr double kDivergedSpeed = 1e3;  // a joint or the rod faster than this: diverged [rad/s]
// A joint of the robot faster than this many times its velocity limit has run away from the
// command (which the world checks against that limit): the simulated servo, not the skill, has
// failed, and the trial ends as diverged (docs/physics.md, "The joint-level tracking loop").
constexpr double kRunawayFactor = 2.0;
// The robot lets go of the rod when its fingers have not both pressed on it for this long [s]:
// while the hand opens on a rod the person pulls, the contact solver's stick-slip drops one
// finger's contact for 1–8 ms at a time (docs/physics.md, "Who holds the rod").
constexpr double kLetGoTime = 0.02;

Eigen::VectorXd initial_q(const model::RobotModel& model, const Scenario& s) {
  return s.q0.size() > 0 ? s.q0 : model.description().ready;
}

using RowMatrix3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;

Frame body_frame(const mjData* d, int body) noexcept {
  Frame f;
  f.p = Eigen::Map<const Vector3>(d->xpos + 3 * body);
  f.R = Eigen::Map<const RowMatrix3>(d->xmat + 9 * body);
  return f;
}

Vector3 rotation_vector(const Matrix3& R) noexcept {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

// The stiffness [N·m/rad] and damping [N·m·s/rad] of a rotational spring-damper of stiffness k
// and damping ratio zeta on one axis of inertia I [kg·m²], integrated explicitly with step h [s]
// (the force from the state at the step's start, semi-implicit Euler): its natural frequency is
// capped at 0.5 / h. Semi-implicit Euler with an explicit damper is stable for a = ω h when
// ζ a < 1 and 4 − 4 ζ a − a² > 0; at a ≤ 0.5 that holds for every ζ ≤ 1.5 (k h² / I ≤ 0.25,
// c h / I = 2 ζ a ≤ 1.5). A thin rod's inertia about its own axis (½ m r², 1e-5 kg·m²) is 100–1000
// times its transverse one: one damper sized for the transverse axes has c h / I above 2 about
// the axis, and the rod spins up until the simulation diverges (test
// Physics.AThinRodHeldByThePersonDoesNotSpinUp).
Eigen::Vector2d axis_gain(double k, double zeta, double inertia, double h) noexcept {
  const double omega = std::min(std::sqrt(k / inertia), 0.5 / h);
  return {inertia * omega * omega, 2.0 * zeta * inertia * omega};
}

// What a geom is in the judge's eyes.
enum class Role : std::uint8_t { other, robot, finger_a, finger_b, rod, table, person };

int rank(Role r) noexcept {
  switch (r) {
    case Role::robot:
      return 0;
    case Role::finger_a:
    case Role::finger_b:
      return 1;
    case Role::rod:
      return 2;
    default:
      return 3;
  }
}

struct ModelDeleter {
  void operator()(mjModel* m) const noexcept { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const noexcept { mj_deleteData(d); }
};

}  // namespace

struct MujocoWorld::Impl {
  MujocoWorld* self;  // the world whose shared part (WorldBase) this backend works on
  PhysicsParams params;
  std::unique_ptr<mjModel, ModelDeleter> m;
  std::unique_ptr<mjData, DataDeleter> d;
  Robot command;  // the command checks and the desired position q_d
  Robot actual;   // MuJoCo's joint state

  // Indices into MuJoCo's arrays.
  std::vector<int> qpos_adr, dof_adr;
  int rod_body = -1, rod_qpos = -1, rod_dof = -1, rod_geom = -1;
  int finger_qpos = -1, finger_b_qpos = -1, hand_actuator = -1, wrist_site = -1;
  int force_adr = -1, torque_adr = -1;
  int tool_body = -1;
  std::array<int, kBodyParts> person_body{}, person_geom{};
  std::vector<Role> role;         // per geom
  std::vector<int> geom_capsule;  // per geom: the robot capsule index, or the body part
  int hand_link = -1;
  int finger_capsule = -1;  // the robot capsule a finger's contact counts as
  std::array<int, 2> finger_geom{};
  std::size_t ncap = 0;
  double palm_x = 0.0;  // the palm's front on x_tf (palm_front, computed once: it allocates) [m]

  // Per step.
  Eigen::VectorXd q, qd, q_d_prev, tau, tau_prev, qdot_c;
  Eigen::VectorXd runaway_speed;  // per joint: kRunawayFactor × its velocity limit [rad/s]
  Vector3 target_grip_prev = Vector3::Zero();
  // The velocity of the person's target grip point the arm's damper follows [m/s]: the target's
  // motion with its acceleration limited to PhysicsParams::hand_acceleration, so that a step of
  // the target (the person stops pulling, drops the tremor) is no velocity (update_target).
  Vector3 target_velocity = Vector3::Zero();
  Vector3 rod_p_prev = Vector3::Zero();
  Vector3 person_force = Vector3::Zero();
  // The person's rotational spring-damper on the rod per principal axis of its inertia (x, y the
  // transverse axes about the grip, z the rod's own): stiffness [N·m/rad], damping [N·m·s/rad].
  Eigen::Matrix<double, 3, 2> rotation_gain = Eigen::Matrix<double, 3, 2>::Zero();
  bool robot_holds = false;
  double grasp_deadline = -1.0;  // the hand closed: the grasp is decided by then [s]; −1: none
  int apart_steps = 0;           // control steps since both fingers last pressed on the rod
  bool finger_a_touch = false, finger_b_touch = false;
  // The net force robot geoms (links, fingers) exert on the rod, |Σ f| over their contacts [N]:
  // the fingers' squeeze cancels in the sum, a push on the rod does not.
  double robot_rod_force = 0.0;
  // Touching now / before, per pair (robot capsule × {person part, rod, table, hand back, self}).
  std::vector<char> touch, touched;

  Impl(MujocoWorld* world, const std::filesystem::path& urdf, const PhysicsParams& p);
  void load(const std::string& xml, const std::filesystem::path& urdf);
  void index();
  void reset(const Eigen::VectorXd& q0) noexcept;
  void place_initial(bool again) noexcept;
  void set_rotation_gain() noexcept;
  void set_person_body() noexcept;
  void update_target(double dt) noexcept;
  void apply_person_force() noexcept;
  void table_contact() noexcept;
  double rod_lowest() const noexcept;
  void control_torque(double alpha) noexcept;
  void read_contacts() noexcept;
  void read_wrench() noexcept;
  void fill_truth() noexcept;
  Frame rod_frame() const noexcept { return body_frame(d.get(), rod_body); }
  void rod_axis(const Frame& rod, Vector3& bottom, Vector3& top) const noexcept {
    self->rod_axis(rod, bottom, top);
  }
  std::size_t pair(std::size_t capsule, std::size_t other) const noexcept {
    return capsule * (ncap + kBodyParts + 3) + other;
  }
};

MujocoWorld::Impl::Impl(MujocoWorld* world, const std::filesystem::path& urdf,
                        const PhysicsParams& p)
    : self(world),
      params(p),
      command(self->model_, initial_q(*self->model_, self->scenario_)),
      actual(self->model_, initial_q(*self->model_, self->scenario_)) {
  if (self->model_->num_joints() != 7) {
    throw Error("sim::MujocoWorld: the physics world drives a 7-joint Panda; the model has " +
                std::to_string(self->model_->num_joints()) + " joints");
  }
  if (params.substeps < 1 || params.substeps > 100) {
    throw Error("sim::MujocoWorld: substeps must be in [1, 100]");
  }
  if (!(params.torque_rate_limit > 0.0)) {
    throw Error("sim::MujocoWorld: torque_rate_limit must be > 0 (infinite: no limit)");
  }
  if (!(params.arm_damping_ratio >= 0.0 && params.arm_damping_ratio <= 1.5)) {
    throw Error(
        "sim::MujocoWorld: arm_damping_ratio must be in [0, 1.5] (stable explicit damping)");
  }
  if (!(params.hand_acceleration >= 0.0)) {
    throw Error("sim::MujocoWorld: hand_acceleration must be >= 0");
  }
  if (!(params.wrist_stiffness >= 0.0)) {
    throw Error("sim::MujocoWorld: wrist_stiffness must be >= 0");
  }
  load(mujoco_model_xml(urdf, *self->model_, self->scenario_, params), urdf);
  index();
  set_rotation_gain();
  palm_x = palm_front(*self->model_);
  const int n = self->model_->num_joints();
  q = Eigen::VectorXd::Zero(n);
  qd = q;
  tau = q;
  tau_prev = q;
  qdot_c = q;
  q_d_prev = command.q();
  runaway_speed = self->model_->velocity_limits();
  for (Eigen::Index i = 0; i < n; ++i) {
    const double limit = runaway_speed[i];
    runaway_speed[i] = limit > 0.0 ? kRunawayFactor * limit : kDivergedSpeed;
  }
  touch.assign(ncap * (ncap + kBodyParts + 3), 0);
  touched = touch;
}

void MujocoWorld::Impl::load(const std::string& xml, const std::filesystem::path& urdf) {
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const char* file = "baton_handover.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), file, static_cast<int>(xml.size())) != 0) {
    throw Error("sim::MujocoWorld: cannot make MuJoCo's virtual file");
  }
  const int i = mj_findFileVFS(vfs.get(), file);
  std::memcpy(vfs->filedata[i], xml.data(), xml.size());
  char error[1000] = "";
  // One load at a time: campaign workers build worlds concurrently, and MuJoCo 2.2.2's XML loader
  // keeps the last parsed model in a global (mj_saveLastXML).
  static std::mutex loading;
  mjModel* raw = nullptr;
  {
    const std::lock_guard lock(loading);
    raw = mj_loadXML(file, vfs.get(), error, sizeof error);
  }
  mj_deleteVFS(vfs.get());
  if (!raw) {
    throw Error("sim::MujocoWorld: MuJoCo rejected the model generated from " + urdf.string() +
                ": " + error);
  }
  m.reset(raw);
  d.reset(mj_makeData(m.get()));
  if (!d) throw Error("sim::MujocoWorld: mj_makeData failed");
}

void MujocoWorld::Impl::index() {
  const mjModel* mm = m.get();
  const auto id = [&](mjtObj type, const std::string& name) {
    const int k = mj_name2id(mm, type, name.c_str());
    if (k < 0) throw Error("sim::MujocoWorld: the model has no '" + name + "'");
    return k;
  };
  for (const model::Joint& j : self->model_->joints()) {
    const int k = id(mjOBJ_JOINT, j.name);
    qpos_adr.push_back(mm->jnt_qposadr[k]);
    dof_adr.push_back(mm->jnt_dofadr[k]);
  }
  rod_body = id(mjOBJ_BODY, kRod);
  rod_qpos = mm->jnt_qposadr[id(mjOBJ_JOINT, kRod)];
  rod_dof = mm->jnt_dofadr[id(mjOBJ_JOINT, kRod)];
  finger_qpos = mm->jnt_qposadr[id(mjOBJ_JOINT, kFingerA)];
  finger_b_qpos = mm->jnt_qposadr[id(mjOBJ_JOINT, kFingerB)];
  hand_actuator = id(mjOBJ_ACTUATOR, kHandActuator);
  wrist_site = id(mjOBJ_SITE, kWristSite);
  force_adr = mm->sensor_adr[id(mjOBJ_SENSOR, "wrist_force")];
  torque_adr = mm->sensor_adr[id(mjOBJ_SENSOR, "wrist_torque")];
  const model::RobotDescription& description = self->model_->description();
  tool_body = id(mjOBJ_BODY, description.tool);
  hand_link = self->model_->link_index(description.hand);
  ncap = self->model_->collision_capsules().size();
  role.assign(static_cast<std::size_t>(mm->ngeom), Role::other);
  geom_capsule.assign(static_cast<std::size_t>(mm->ngeom), -1);
  // A finger's contact with the person, the table or a link is judged as the fingers' envelope
  // (the description's `fingers`, a capsule without a geom here) or, without one, as the palm.
  const auto first_capsule = [&](const std::string& link) {
    const auto& caps = self->model_->collision_capsules();
    for (std::size_t i = 0; i < caps.size(); ++i) {
      if (caps[i].link == link) return static_cast<int>(i);
    }
    return -1;
  };
  finger_capsule = description.fingers.empty() ? first_capsule(description.hand)
                                               : first_capsule(description.fingers);
  for (std::size_t i = 0; i < ncap; ++i) {
    if (self->model_->collision_capsules()[i].link == description.fingers) continue;
    const auto g = static_cast<std::size_t>(id(mjOBJ_GEOM, capsule_geom_name(i)));
    role[g] = Role::robot;
    geom_capsule[g] = static_cast<int>(i);
  }
  finger_geom = {id(mjOBJ_GEOM, kFingerA), id(mjOBJ_GEOM, kFingerB)};
  role[static_cast<std::size_t>(finger_geom[0])] = Role::finger_a;
  role[static_cast<std::size_t>(finger_geom[1])] = Role::finger_b;
  rod_geom = id(mjOBJ_GEOM, kRod);
  role[static_cast<std::size_t>(rod_geom)] = Role::rod;
  role[static_cast<std::size_t>(id(mjOBJ_GEOM, kTable))] = Role::table;
  for (std::size_t b = 0; b < kBodyParts; ++b) {
    const int body_id = id(mjOBJ_BODY, person_geom_name(b));
    person_body[b] = mm->body_mocapid[body_id];
    person_geom[b] = id(mjOBJ_GEOM, person_geom_name(b));
    role[static_cast<std::size_t>(person_geom[b])] = Role::person;
    geom_capsule[static_cast<std::size_t>(person_geom[b])] = static_cast<int>(b);
  }
}

void MujocoWorld::Impl::set_rotation_gain() noexcept {
  // The transverse axes turn about the person's grip (the arm's spring holds it): their inertia
  // there; the rod's own axis passes through the grip.
  const RodParams& r = self->scenario_.rod;
  const double lever = r.com() - r.grip_height;
  const double* inertia = m->body_inertia + 3 * rod_body;
  for (int i = 0; i < 3; ++i) {
    const double about_grip = inertia[i] + (i < 2 ? r.mass * lever * lever : 0.0);
    rotation_gain.row(i) =
        axis_gain(params.wrist_stiffness, params.arm_damping_ratio, about_grip, m->opt.timestep)
            .transpose();
  }
}

// Back to the state the constructor leaves before place_initial(), the robot at q0 (the same size
// as the model's joints: no allocation): MuJoCo's data as mj_makeData makes it (mj_resetData), the
// robots, the tracking loop, the person's arm damper, the grasp and the contact state.
void MujocoWorld::Impl::reset(const Eigen::VectorXd& q0) noexcept {
  mj_resetData(m.get(), d.get());
  command.reset(q0);
  actual.reset(q0);
  q.setZero();
  qd.setZero();
  tau.setZero();
  tau_prev.setZero();
  qdot_c.setZero();
  q_d_prev = command.q();
  target_grip_prev.setZero();
  target_velocity.setZero();
  rod_p_prev.setZero();
  person_force.setZero();
  robot_holds = false;
  apart_steps = 0;
  grasp_deadline = -1.0;
  finger_a_touch = finger_b_touch = false;
  robot_rod_force = 0.0;
  std::fill(touch.begin(), touch.end(), 0);
  std::fill(touched.begin(), touched.end(), 0);
}

// Everything of the initial state that depends on where the robot starts (the constructor's last
// part, and restart()'s; `again`: the sensors were primed before, their random draws are kept).
// The person's capsules (mjModel's geom sizes) and the rod's table contact are set here, from the
// person's state, whatever an earlier call left.
void MujocoWorld::Impl::place_initial(bool again) noexcept {
  mjData* dd = d.get();
  const Eigen::VectorXd& q0 = command.q();
  for (std::size_t i = 0; i < qpos_adr.size(); ++i)
    dd->qpos[qpos_adr[i]] = q0[static_cast<Eigen::Index>(i)];
  mj_kinematics(m.get(), dd);
  Frame rod;
  if (self->scenario_.human.role == HumanRole::receiver) {
    // The rod in the closed hand: its axis along z_tf, against the palm, the fingers on it.
    self->hand_.set_closed();
    const Frame tf = body_frame(dd, tool_body);
    const double x = palm_x + self->scenario_.rod.radius + 1e-3;
    rod.R = tf.R;
    rod.p = tf.p + x * tf.R.col(0);
    const double closed =
        FingerGeometry::travel - self->scenario_.rod.radius - FingerGeometry::radius;
    dd->qpos[finger_qpos] = closed;
    dd->qpos[finger_b_qpos] = closed;
    dd->ctrl[hand_actuator] = FingerGeometry::travel;
    robot_holds = true;
  } else {
    rod = self->human_.target();
  }
  Eigen::Map<Vector3>(dd->qpos + rod_qpos) = rod.p;
  const Eigen::Quaterniond qr(rod.R);
  dd->qpos[rod_qpos + 3] = qr.w();
  dd->qpos[rod_qpos + 4] = qr.x();
  dd->qpos[rod_qpos + 5] = qr.y();
  dd->qpos[rod_qpos + 6] = qr.z();
  rod_p_prev = rod.p;
  target_grip_prev = self->human_.grip_point(self->human_.target());
  mj_kinematics(m.get(), dd);
  set_person_body();
  table_contact();
  mj_forward(m.get(), dd);
  for (std::size_t i = 0; i < dof_adr.size(); ++i)
    dd->qfrc_applied[dof_adr[i]] = dd->qfrc_bias[dof_adr[i]];
  mj_forward(m.get(), dd);
  for (std::size_t i = 0; i < qpos_adr.size(); ++i)
    q[static_cast<Eigen::Index>(i)] = dd->qpos[qpos_adr[i]];
  actual.set_state(q, qd, self->scenario_.dt);
  self->hand_motion_.reset(actual.tool());
  read_contacts();
  read_wrench();
  self->prime_sensors(rod_frame(), !self->rod_occluded(rod_frame(), actual.capsules()), again);
  fill_truth();
}

void MujocoWorld::Impl::set_person_body() noexcept {
  const Frame rod = rod_frame();
  self->body_ = self->human_.body(self->human_.holds() ? self->human_.grip_point(rod)
                                                       : self->human_.free_hand());
  mjData* dd = d.get();
  for (std::size_t b = 0; b < kBodyParts; ++b) {
    const WorldCapsule& c = self->body_[b];
    const Vector3 axis = c.b - c.a;
    const double len = axis.norm();
    const Eigen::Quaterniond qb =
        len > 1e-9 ? Eigen::Quaterniond::FromTwoVectors(Vector3::UnitZ(), axis / len)
                   : Eigen::Quaterniond::Identity();
    const int k = person_body[b];
    Eigen::Map<Vector3>(dd->mocap_pos + 3 * k) = 0.5 * (c.a + c.b);
    dd->mocap_quat[4 * k] = qb.w();
    dd->mocap_quat[4 * k + 1] = qb.x();
    dd->mocap_quat[4 * k + 2] = qb.y();
    dd->mocap_quat[4 * k + 3] = qb.z();
    // The capsule's size follows the body (the person leans in); mjModel is ours to change.
    const int g = person_geom[b];
    m->geom_size[3 * g] = c.radius;
    m->geom_size[3 * g + 1] = std::max(1e-4, 0.5 * len);
    m->geom_rbound[g] = c.radius + 0.5 * len;
  }
}

double MujocoWorld::Impl::rod_lowest() const noexcept {
  Vector3 bottom, top;
  rod_axis(rod_frame(), bottom, top);
  return std::min(bottom.z(), top.z());
}

void MujocoWorld::Impl::table_contact() noexcept {
  // The table is the kinematic world's plane at the base, everywhere: a person standing beyond
  // the robot's table may hold the rod lower than its top (a hand at rest). While someone holds
  // it below the plane, the rod does not touch the table (as in the kinematic world, where only a
  // falling rod meets it): else it is inside the table when the contact turns on and the contact
  // shoots it out — when the robot's hand closed on a rod held 5 cm into the table, it shot the
  // rod out along its axis at 4 m/s and pulled the person with 112 N (workspace-0173,
  // docs/physics.md "The table"). Once it is above, or nobody holds it, it does.
  const bool below = rod_lowest() < self->scenario_.world.table_height - 1e-3;
  const bool off = below && (self->human_.holds() || robot_holds);
  m->geom_contype[rod_geom] = off ? 8 : 9;
  m->geom_conaffinity[rod_geom] = off ? 0 : 1;
}

void MujocoWorld::Impl::update_target(double dt) noexcept {
  // The target grip point moves smoothly (minimum-jerk reaches, tremor, drift) and jumps where
  // the person changes their mind: the pull's offset vanishes when the robot lets go, the tremor
  // and drift when the person withdraws. Differentiated, a jump of a centimetre is a velocity of
  // 10 m/s for one step, and the damper turned it into a 200 N blow on the rod (the demo's 128 N
  // contact spike, docs/physics.md). The damper follows the target's velocity with its change per
  // step limited to what a hand's planned motion can do; the jump acts through the spring alone.
  const Vector3 target_grip = self->human_.grip_point(self->human_.target());
  const Vector3 raw = (target_grip - target_grip_prev) / dt;
  const Vector3 change = raw - target_velocity;
  const double limit = params.hand_acceleration * dt;
  target_velocity += change.norm() > limit ? Vector3(change * (limit / change.norm())) : change;
  target_grip_prev = target_grip;
}

void MujocoWorld::Impl::apply_person_force() noexcept {
  // The person's arm: Human::force_on_rod (the spring to the target grip and the weight share,
  // scaled by the grip), a damper on the grip point's velocity relative to the target's
  // (update_target), and a rotational spring-damper to the target orientation; applied at the
  // grip point.
  mjData* dd = d.get();
  double* xf = dd->xfrc_applied + 6 * rod_body;
  std::fill(xf, xf + 6, 0.0);
  person_force.setZero();
  if (!self->human_.holds()) return;
  const Frame rod = rod_frame();
  const RodParams& r = self->scenario_.rod;
  const double grip = self->human_.grip_strength();
  double vel[6];
  mj_objectVelocity(m.get(), dd, mjOBJ_BODY, rod_body, vel, 0);
  const Vector3 w(vel[0], vel[1], vel[2]);
  const Vector3 v(vel[3], vel[4], vel[5]);
  const Vector3 grip_point = self->human_.grip_point(rod);
  const Vector3 v_grip = v + w.cross(grip_point - rod.p);
  const double c =
      2.0 * params.arm_damping_ratio * std::sqrt(self->scenario_.human.stiffness * r.mass);
  const Vector3 F = self->human_.force_on_rod(rod, r.mass) - grip * c * (v_grip - target_velocity);
  // The rotational spring-damper per principal axis of the rod (rotation_gain, set_rotation_gain).
  const Matrix3 Ri = Eigen::Map<const RowMatrix3>(dd->ximat + 9 * rod_body);
  const Vector3 error =
      Ri.transpose() * rotation_vector(self->human_.target().R * rod.R.transpose());
  const Vector3 torque = grip * (Ri * (rotation_gain.col(0).cwiseProduct(error) -
                                       rotation_gain.col(1).cwiseProduct(Ri.transpose() * w)));
  // The weight the person carries (Human::force_on_rod's weight share) is carried with its
  // moment: the wrist holds the rod's orientation against its weight as the arm holds its position
  // (the kinematic world's person holds the target pose exactly), so that share acts at the centre
  // of mass. Applied at the grip, its moment about the grip, m g ℓ sin θ (2 N·m for a 1 kg rod with
  // its centre of mass 0.21 m above the grip), against the wrist's 3 N·m/rad tipped an offer by
  // 28° before the robot reached it (docs/physics.md, "The person's grip").
  const Vector3 carried = self->human_.weight_share() * r.mass * kGravity * Vector3::UnitZ();
  const Vector3 com = Eigen::Map<const Vector3>(dd->xipos + 3 * rod_body);
  const Vector3 moment = torque + (grip_point - com).cross(Vector3(F - carried));
  for (int i = 0; i < 3; ++i) {
    xf[i] = F[i];
    xf[3 + i] = moment[i];
  }
  person_force = F;
}

void MujocoWorld::Impl::control_torque(double alpha) noexcept {
  // Joint impedance to the desired state (interpolated within the control step), the Panda's
  // torque-rate and torque limits, then gravity and Coriolis compensation (docs/physics.md).
  mjData* dd = d.get();
  const double h = m->opt.timestep;
  const Eigen::VectorXd& q_d = command.q();
  for (std::size_t i = 0; i < qpos_adr.size(); ++i) {
    const auto e = static_cast<Eigen::Index>(i);
    const double qdes = q_d_prev[e] + alpha * (q_d[e] - q_d_prev[e]);
    double t = params.kp[i] * (qdes - dd->qpos[qpos_adr[i]]) +
               params.kd[i] * (qdot_c[e] - dd->qvel[dof_adr[i]]);
    const double rate = params.torque_rate_limit * h;
    t = std::clamp(t, tau_prev[e] - rate, tau_prev[e] + rate);
    t = std::clamp(t, -params.torque_limit[i], params.torque_limit[i]);
    tau[e] = t;
    tau_prev[e] = t;
    dd->qfrc_applied[dof_adr[i]] = dd->qfrc_bias[dof_adr[i]] + t;
  }
}

void MujocoWorld::Impl::read_contacts() noexcept {
  const mjData* dd = d.get();
  std::fill(touch.begin(), touch.end(), 0);
  finger_a_touch = finger_b_touch = false;
  Vector3 on_rod = Vector3::Zero();
  bool rod_on_table = false;
  const bool rod_held = robot_holds || self->human_.holds();
  const Frame tf = body_frame(dd, tool_body);
  const double back = -self->scenario_.contact.palm_depth;
  for (int i = 0; i < dd->ncon; ++i) {
    const mjContact& c = dd->contact[i];
    auto g1 = static_cast<std::size_t>(c.geom1), g2 = static_cast<std::size_t>(c.geom2);
    Role r1 = role[g1], r2 = role[g2];
    // Ordered: robot, then fingers, then the rod, then the rest.
    const bool swapped = rank(r2) < rank(r1);
    if (swapped) {
      std::swap(g1, g2);
      std::swap(r1, r2);
    }
    double f[6];
    mj_contactForce(m.get(), dd, i, f);
    // The force on MuJoCo's geom2 in {w} (the contact frame's rows are its axes in {w}), then on
    // the ordered second geom.
    const Vector3 force =
        (swapped ? -1.0 : 1.0) *
        (Eigen::Map<const RowMatrix3>(c.frame).transpose() * Vector3(f[0], f[1], f[2]));
    const double normal = f[0];
    const double depth = -c.dist;
    const bool fingers = r1 == Role::finger_a || r1 == Role::finger_b;
    if (fingers && r2 == Role::rod) {
      on_rod += force;
      if (normal > kHoldForce) (r1 == Role::finger_a ? finger_a_touch : finger_b_touch) = true;
      continue;
    }
    if (r1 == Role::rod && r2 == Role::table) {
      rod_on_table = true;
      continue;
    }
    if (fingers && (r2 == Role::person || r2 == Role::table)) {
      // Judged as the fingers' envelope (the kinematic world checks the same capsule).
      if (finger_capsule < 0 || depth <= 0.0) continue;
      const auto k = static_cast<std::size_t>(finger_capsule);
      const std::size_t other =
          r2 == Role::person ? static_cast<std::size_t>(geom_capsule[g2]) : ncap + kBodyParts;
      touch[pair(k, other)] = 1;
      if (!touched[pair(k, other)]) {
        if (r2 == Role::person) {
          self->record(CollisionKind::robot_person, static_cast<int>(k),
                       to_string(static_cast<BodyPart>(geom_capsule[g2])), depth);
        } else {
          self->record(CollisionKind::robot_table, static_cast<int>(k), {}, depth);
        }
      }
      continue;
    }
    if (r1 != Role::robot) continue;
    const auto k = static_cast<std::size_t>(geom_capsule[g1]);
    const bool is_hand =
        self->model_->link_index(self->model_->collision_capsules()[k].link) == hand_link;
    if (r2 == Role::rod) {
      on_rod += force;
      if (!rod_held || depth <= 0.0) continue;
      // The palm (the hand capsule's front) holds the rod; its back, sides and other links
      // strike it.
      const Vector3 p = Eigen::Map<const Vector3>(c.pos);
      const Vector3 local = tf.R.transpose() * (p - tf.p);
      const bool palm = is_hand && local.x() >= back &&
                        std::abs(local.y()) <= self->scenario_.contact.palm_half_width;
      if (palm) continue;
      const std::size_t other = ncap + kBodyParts + 1;
      touch[pair(k, other)] = 1;
      if (!touched[pair(k, other)]) {
        self->record(is_hand ? CollisionKind::rod_hand_back : CollisionKind::rod_link,
                     static_cast<int>(k), {}, depth);
      }
    } else if (r2 == Role::person && depth > 0.0) {
      const auto part = static_cast<std::size_t>(geom_capsule[g2]);
      touch[pair(k, part)] = 1;
      if (!touched[pair(k, part)]) {
        self->record(CollisionKind::robot_person, static_cast<int>(k),
                     to_string(static_cast<BodyPart>(part)), depth);
      }
    } else if (r2 == Role::table && depth > 0.0) {
      touch[pair(k, ncap + kBodyParts)] = 1;
      if (!touched[pair(k, ncap + kBodyParts)]) {
        self->record(CollisionKind::robot_table, static_cast<int>(k), {}, depth);
      }
    } else if ((r2 == Role::robot || r2 == Role::finger_a || r2 == Role::finger_b) && depth > 0.0) {
      // A link touching a finger touches the fingers' envelope.
      if (r2 != Role::robot && finger_capsule < 0) continue;
      const auto k2 =
          static_cast<std::size_t>(r2 == Role::robot ? geom_capsule[g2] : finger_capsule);
      const std::size_t a = std::min(k, k2), b = std::max(k, k2);
      touch[pair(a, kBodyParts + 3 + b)] = 1;
      if (!touched[pair(a, kBodyParts + 3 + b)]) {
        self->record(CollisionKind::self, static_cast<int>(a),
                     self->model_->collision_capsules()[b].link, depth);
      }
    }
  }
  touched.swap(touch);
  robot_rod_force = on_rod.norm();
  // The robot holds the rod while both fingers press on it, and lets go when they have not both
  // pressed for kLetGoTime (a contact that chatters while the hand opens is still a grasp). An
  // opening hand that has let go does not take hold again: a rod the person draws out brushes
  // both opening fingers (under 1 N for 70 ms in the physics demo) without being gripped.
  const bool regrip = robot_holds || self->hand_.state() != HandState::opening;
  const bool both = finger_a_touch && finger_b_touch && regrip;
  apart_steps = both ? 0 : apart_steps + 1;
  const bool holds = both || (robot_holds && apart_steps * self->scenario_.dt < kLetGoTime - 1e-12);
  if (robot_holds && !holds && self->hand_.state() == HandState::opening) {
    self->status_.robot_release_time = self->meas_.time;
  }
  robot_holds = holds;
  // A rod let go below the table's plane has landed where it was.
  rod_on_table = rod_on_table || rod_lowest() < self->scenario_.world.table_height;
  if (rod_on_table && !robot_holds && !self->human_.holds() && !self->status_.rod_dropped) {
    self->status_.rod_dropped = true;
    self->status_.drop_time = self->meas_.time;
  }
}

void MujocoWorld::Impl::read_wrench() noexcept {
  // MuJoCo's force/torque sensor: the force the flange exerts on the hand's subtree (the hand, the
  // fingers and through them what the hand holds), in the site's frame, the torque about the
  // site. To {w}, the moment about the {tf} origin.
  const mjData* dd = d.get();
  const Matrix3 Rs = Eigen::Map<const RowMatrix3>(dd->site_xmat + 9 * wrist_site);
  const Vector3 ps = Eigen::Map<const Vector3>(dd->site_xpos + 3 * wrist_site);
  const Vector3 F = Rs * Eigen::Map<const Vector3>(dd->sensordata + force_adr);
  const Vector3 M = Rs * Eigen::Map<const Vector3>(dd->sensordata + torque_adr);
  const Frame tf = body_frame(dd, tool_body);
  self->truth_.wrench.force = F;
  self->truth_.wrench.moment = M + (ps - tf.p).cross(F);
  self->truth_.human_force = person_force;
  self->truth_.human_load = person_force.z();
  // Force exchanged through the rod beyond the weight (as the kinematic world defines it): while
  // both hold, the person's force less their share of the weight; while only the person does,
  // the net force of the robot on the rod (the kinematic world's palm force). A finger squeezing
  // the rod against the palm before the other finger arrives is internal to the hand and the rod:
  // the sum of the normal forces counted it (18.5 N in giver_default's closing while the person
  // felt 2 N, docs/physics.md, "The contact force").
  if (robot_holds && self->human_.holds()) {
    self->truth_.contact_force =
        (person_force -
         self->human_.weight_share() * self->scenario_.rod.mass * kGravity * Vector3::UnitZ())
            .norm();
  } else if (self->human_.holds()) {
    self->truth_.contact_force = robot_rod_force;
  } else {
    self->truth_.contact_force = 0.0;
  }
}

void MujocoWorld::Impl::fill_truth() noexcept {
  self->fill_truth(rod_frame(), actual.tool(), robot_holds);
  double closest = std::numeric_limits<double>::infinity(), closest_hand = closest;
  const auto approach = [&](const WorldCapsule& c) {
    for (std::size_t b = 0; b < kBodyParts; ++b) {
      const double dist = capsule_distance(c, self->body_[b]);
      closest = std::min(closest, dist);
      if (b <= static_cast<std::size_t>(BodyPart::forearm)) {
        closest_hand = std::min(closest_hand, dist);
      }
    }
  };
  // The links' capsules, and the finger geoms in the place of the fingers' envelope.
  const auto caps = actual.capsules();
  const std::string& fingers = self->model_->description().fingers;
  for (std::size_t i = 0; i < caps.size(); ++i) {
    if (self->model_->collision_capsules()[i].link != fingers) approach(caps[i]);
  }
  for (const int g : finger_geom) {
    const Vector3 p = Eigen::Map<const Vector3>(d->geom_xpos + 3 * g);
    const Vector3 axis = Eigen::Map<const RowMatrix3>(d->geom_xmat + 9 * g).col(2);
    const double half = m->geom_size[3 * g + 1];
    approach({p - half * axis, p + half * axis, m->geom_size[3 * g]});
  }
  self->truth_.human_robot_distance = closest;
  self->truth_.hand_robot_distance = closest_hand;
}

MujocoWorld::MujocoWorld(std::shared_ptr<const model::RobotModel> model, const Scenario& scenario,
                         const std::filesystem::path& urdf, const PhysicsParams& params)
    : WorldBase(std::move(model), scenario, "sim::MujocoWorld"),
      impl_(std::make_unique<Impl>(this, urdf, params)) {
  impl_->place_initial(false);
}

bool MujocoWorld::restart(const Eigen::VectorXd& q0, double duration) noexcept {
  Impl& w = *impl_;
  if (status_.steps != 0 || q0.size() != scenario_.q0.size() || q0.size() != w.q.size() ||
      !q0.allFinite() || !(duration > 0.0)) {
    return false;
  }
  // What place_initial() does not set again: the scenario's start, the status (the grasp and
  // collision record), the collision events, the truth. The person, the hand's timing and the
  // sensors have not stepped: they are as built (the receiver's hand is closed again, the trackers
  // reprimed with their draws).
  scenario_.q0 = q0;  // the same size: no allocation
  scenario_.duration = duration;
  status_ = WorldStatus{};
  event_count_ = 0;
  truth_ = Truth{};
  w.reset(q0);
  w.place_initial(true);
  return true;
}

MujocoWorld::~MujocoWorld() = default;
MujocoWorld::MujocoWorld(MujocoWorld&& other) noexcept
    : WorldBase(std::move(other)), impl_(std::move(other.impl_)) {
  impl_->self = this;
}
MujocoWorld& MujocoWorld::operator=(MujocoWorld&& other) noexcept {
  WorldBase::operator=(std::move(other));
  impl_ = std::move(other.impl_);
  impl_->self = this;
  return *this;
}

const Measurements& MujocoWorld::step(const Eigen::Ref<const Eigen::VectorXd>& qdot,
                                      HandCommand hand_command) noexcept {
  Impl& w = *impl_;
  mjData* d = w.d.get();
  const double dt = scenario_.dt;
  const std::uint64_t k = begin_step();
  const double t = meas_.time;
  if (status_.diverged_time >= 0.0) return meas_;  // the physics has failed: frozen
  // What the person perceives comes from the previous step.
  const Frame rod_before = w.rod_frame();
  const HumanPerception in =
      perception(rod_before, (rod_before.p - w.rod_p_prev) / dt, w.robot_holds);
  w.rod_p_prev = rod_before.p;

  // The command: checked like a Panda checks it, integrated into the desired position.
  w.q_d_prev = w.command.q();
  w.command.step(qdot, dt);
  w.qdot_c = w.command.qdot();
  const bool finished_closing = hand_.step(hand_command, dt);
  d->ctrl[w.hand_actuator] = hand_.closure() * FingerGeometry::travel;
  human_.step(t, dt, in);
  w.update_target(dt);
  w.set_person_body();

  w.table_contact();
  const int n = w.params.substeps;
  for (int s = 0; s < n; ++s) {
    mj_step1(w.m.get(), d);
    w.apply_person_force();
    w.control_torque(static_cast<double>(s + 1) / n);
    mj_step2(w.m.get(), d);
  }
  // Contacts, body poses and sensors are those of the last substep's start (mj_step2 integrates
  // after computing them): half a millisecond old at the default two substeps.

  // A NaN, a runaway (a body faster than kDivergedSpeed, a joint beyond its runaway speed) or
  // MuJoCo's bad acceleration: the simulation has failed.
  bool sane = true;
  for (int i = 0; i < w.m->nq && sane; ++i)
    sane = std::isfinite(d->qpos[i]);
  for (int i = 0; i < w.m->nv && sane; ++i)
    sane = std::abs(d->qvel[i]) < kDivergedSpeed;
  for (std::size_t i = 0; i < w.dof_adr.size() && sane; ++i)
    sane = std::abs(d->qvel[w.dof_adr[i]]) < w.runaway_speed[static_cast<Eigen::Index>(i)];
  if (!sane || d->warning[mjWARN_BADQACC].number > 0) {
    status_.diverged_time = t;
    status_.failed = true;
    return meas_;
  }
  for (std::size_t i = 0; i < w.qpos_adr.size(); ++i) {
    w.q[static_cast<Eigen::Index>(i)] = d->qpos[w.qpos_adr[i]];
    w.qd[static_cast<Eigen::Index>(i)] = d->qvel[w.dof_adr[i]];
  }
  w.actual.set_state(w.q, w.qd, dt);
  hand_motion_.update(w.actual.tool(), dt);

  w.read_contacts();
  // The grasp is decided when the hand has closed (as in the kinematic world): both fingers press
  // on the rod, at once or within kGraspSettleTime while the fingers, which follow the hand's
  // closure through their actuator, settle on it.
  if (finished_closing) w.grasp_deadline = t + kGraspSettleTime;
  if (w.grasp_deadline >= 0.0) {
    if (w.robot_holds) {
      ++status_.grasps;
      if (status_.grasp_time < 0.0) status_.grasp_time = t;
      w.grasp_deadline = -1.0;
    } else if (t >= w.grasp_deadline - 1e-12 || hand_.state() != HandState::closed) {
      ++status_.failed_grasps;
      w.grasp_deadline = -1.0;
    }
  }
  w.read_wrench();
  w.fill_truth();
  sense(k, w.rod_frame(), w.robot_holds, truth_.axis_distance <= WorldLimits::reach_distance,
        w.actual, w.command);
  return meas_;
}

const Robot& MujocoWorld::robot() const noexcept {
  return impl_->actual;
}
const Eigen::VectorXd& MujocoWorld::desired_q() const noexcept {
  return impl_->command.q();
}
const Eigen::VectorXd& MujocoWorld::torque() const noexcept {
  return impl_->tau;
}
double MujocoWorld::finger_closure() const noexcept {
  return impl_->d->qpos[impl_->finger_qpos] / FingerGeometry::travel;
}
const mjModel_* MujocoWorld::mj_model() const noexcept {
  return impl_->m.get();
}
const mjData_* MujocoWorld::mj_data() const noexcept {
  return impl_->d.get();
}

void MujocoWorld::continue_from(const WorldBackend& previous) {
  const auto* p = dynamic_cast<const MujocoWorld*>(&previous);
  if (!p) {
    throw Error("sim::MujocoWorld: cannot continue from a '" + std::string(previous.name()) +
                "' world (a trial's stages run in one kind of world)");
  }
  Impl& w = *impl_;
  const Impl& o = *p->impl_;
  if (o.m->nq != w.m->nq || o.m->nv != w.m->nv || o.m->nu != w.m->nu) {
    throw Error(
        "sim::MujocoWorld: the next stage's model differs from the previous one's (the "
        "rod and the hand must stay the same)");
  }
  mjData* d = w.d.get();
  std::copy(o.d->qpos, o.d->qpos + w.m->nq, d->qpos);
  std::copy(o.d->qvel, o.d->qvel + w.m->nv, d->qvel);
  std::copy(o.d->qacc_warmstart, o.d->qacc_warmstart + w.m->nv, d->qacc_warmstart);
  std::copy(o.d->ctrl, o.d->ctrl + w.m->nu, d->ctrl);
  w.command = o.command;
  w.command.clear_status();
  w.q_d_prev = o.q_d_prev;
  w.tau_prev = o.tau_prev;
  w.qdot_c = o.qdot_c;
  hand_ = p->hand_;
  wrench_ = p->wrench_;
  hand_motion_ = p->hand_motion_;
  w.actual = o.actual;
  w.robot_holds = o.robot_holds;
  w.apart_steps = o.apart_steps;
  w.rod_p_prev = o.rod_p_prev;
  mj_forward(w.m.get(), d);
  w.read_contacts();
  w.read_wrench();
  meas_.q = p->meas_.q;
  meas_.qdot = p->meas_.qdot;
  tracker_.prime(w.rod_frame());
  meas_.object = tracker_.output();
  body_ = p->body_;
  meas_.hand = hand_.state();
  meas_.hand_closure = hand_.closure();
  w.fill_truth();
}

WorldFactory mujoco_world_factory(std::filesystem::path urdf, PhysicsParams params) {
  return [urdf = std::move(urdf), params](std::shared_ptr<const model::RobotModel> model,
                                          const Scenario& scenario) {
    return std::make_unique<MujocoWorld>(std::move(model), scenario, urdf, params);
  };
}

}  // namespace baton::sim
