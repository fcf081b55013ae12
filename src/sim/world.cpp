#include "baton/sim/world.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "baton/error.hpp"
#include "fingers.hpp"

namespace baton::sim {

namespace {

Eigen::VectorXd initial_q(const model::RobotModel& model, const Scenario& s) {
  return s.q0.size() > 0 ? s.q0 : model.description().ready;
}

// How a rod's axis (b–t now, bp–tp at the step before) must move to clear capsule c by
// `clearance` (the capsule's and the rod's radii).
struct Push {
  double penetration = 0.0;          // [m] (≤ 0: no contact)
  Vector3 n = Vector3::Zero();       // out of the capsule, in {w}
  Vector3 on_rod = Vector3::Zero();  // the axis point nearest the capsule now, in {w}
  Vector3 before = Vector3::Zero();  // ... at the step before
};
// Out along the side the rod was on at the step before: the quasi-static person has no inertia,
// and a capsule that crossed the rod's axis within a step would otherwise push it out on the
// other side, the person's hand with it, in one step (`workspace-0343`: a finger sweeping across
// a pushed rod moved it 6 cm, into the back of the hand). Past the axis the push keeps growing.
Push push_out(const WorldCapsule& c, double clearance, const Vector3& b, const Vector3& t,
              const Vector3& bp, const Vector3& tp) noexcept {
  const SegmentClosest now = closest_segments(c.a, c.b, b, t);
  const SegmentClosest was = closest_segments(c.a, c.b, bp, tp);
  Push p;
  p.on_rod = b + now.t * (t - b);
  p.before = bp + was.t * (tp - bp);
  const Vector3 d = p.on_rod - (c.a + now.s * (c.b - c.a));
  if (was.distance > 1e-9) {
    const Vector3 n = (p.before - (c.a + was.s * (c.b - c.a))) / was.distance;
    if (d.dot(n) < 0.0) {
      p.n = n;
      p.penetration = clearance - d.dot(n);
      return p;
    }
  }
  if (now.distance < 1e-9) return p;
  p.n = d / now.distance;
  p.penetration = clearance - now.distance;
  return p;
}
}  // namespace

std::string_view to_string(RodHolder holder) noexcept {
  switch (holder) {
    case RodHolder::human:
      return "human";
    case RodHolder::robot:
      return "robot";
    case RodHolder::both:
      return "both";
    case RodHolder::none:
      return "none";
  }
  return "?";
}

std::string_view to_string(CollisionKind kind) noexcept {
  switch (kind) {
    case CollisionKind::robot_person:
      return "robot_person";
    case CollisionKind::rod_hand_back:
      return "rod_hand_back";
    case CollisionKind::rod_link:
      return "rod_link";
    case CollisionKind::robot_table:
      return "robot_table";
    case CollisionKind::self:
      return "self";
  }
  return "?";
}

World::World(const model::RobotModel& model, const Scenario& scenario)
    : World(std::make_shared<const model::RobotModel>(model), scenario) {}

World::World(std::shared_ptr<const model::RobotModel> model, const Scenario& scenario)
    : WorldBase(std::move(model), scenario, "sim::World"),
      robot_(model_, initial_q(*model_, scenario_)) {
  // The robot description (docs/model.md) names the hand (its first capsule is the palm), the
  // fingers' link (never checked against the rod: the fingers wrap it), the links standing on the
  // table, and the link pairs the self-collision check leaves out.
  const model::RobotDescription& description = model_->description();
  hand_link_ = model_->link_index(description.hand);
  const std::vector<model::Capsule>& capsules = model_->collision_capsules();
  const std::size_t n = capsules.size();
  on_table_.assign(n, 0);
  fingers_.assign(n, 0);
  bool first_finger = true;
  for (std::size_t i = 0; i < n; ++i) {
    if (robot_.capsule_link(i) == hand_link_ && hand_capsule_ < 0) {
      hand_capsule_ = static_cast<int>(i);
    }
    const auto& table = description.on_table;
    on_table_[i] = std::find(table.begin(), table.end(), capsules[i].link) != table.end();
    // 1: the fingers' envelope's first capsule, which stands for the two fingers; 2: its others.
    if (!description.fingers.empty() && capsules[i].link == description.fingers) {
      fingers_[i] = first_finger ? 1 : 2;
      first_finger = false;
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      if (capsules[i].link != capsules[j].link && fingers_[i] != 2 && fingers_[j] != 2 &&
          !description.never_collides(capsules[i].link, capsules[j].link)) {
        self_pairs_.emplace_back(static_cast<int>(i), static_cast<int>(j));
      }
    }
  }
  finger_x_ = finger_x(*model_, scenario_.rod.radius);
  touching_person_.assign(n * kBodyParts, 0);
  touching_rod_.assign(2 * n, 0);
  touching_table_.assign(n, 0);
  touching_self_.assign(self_pairs_.size(), 0);
  cap_centre_.assign(n, Vector3::Zero());
  cap_bound_.assign(n, 0.0);
  place(false);
}

// Everything of the initial state that depends on where the robot starts (the constructor's
// last part, and restart()'s).
void World::place(bool again) noexcept {
  if (scenario_.human.role == HumanRole::receiver) {
    hand_.set_closed();
    robot_holds_ = true;
    rod_in_tool_ = Frame{};
    rod_ = robot_.tool();
  } else {
    rod_ = human_.target();
  }
  resolve_rod();
  rod_velocity_ = Vector3::Zero();
  hand_motion_.reset(robot_.tool());
  compute_wrench();
  detect_collisions();
  prime_sensors(rod_, !rod_occluded(rod_, robot_.capsules()), again);
  fill_truth(rod_, robot_.tool(), robot_holds_);
}

bool World::restart(const Eigen::VectorXd& q0, double duration) noexcept {
  if (status_.steps != 0 || q0.size() != scenario_.q0.size() || q0.size() != robot_.q().size() ||
      !q0.allFinite() || !(duration > 0.0)) {
    return false;
  }
  // What place() and the constructor before it left that place() does not set again: the
  // collision state (events, contacts), the status, the truth, the rod's palm contact.
  scenario_.q0 = q0;  // the same size: no allocation
  scenario_.duration = duration;
  robot_.reset(q0);
  status_ = WorldStatus{};
  event_count_ = 0;
  for (auto* touching : {&touching_person_, &touching_rod_, &touching_table_, &touching_self_})
    std::fill(touching->begin(), touching->end(), 0);
  truth_ = Truth{};
  robot_holds_ = false;
  rod_in_tool_ = Frame{};
  palm_force_.setZero();
  palm_point_.setZero();
  place(true);
  return true;
}

void World::continue_from(const WorldBackend& previous) {
  const auto* p = dynamic_cast<const World*>(&previous);
  if (!p) {
    throw Error("sim::World: cannot continue from a '" + std::string(previous.name()) +
                "' world (a trial's stages run in one kind of world)");
  }
  robot_.set_motion(p->robot_.qdot(), p->robot_.qddot());
  meas_.qdot = robot_.qdot();
  wrench_ = p->wrench_;
  hand_motion_ = p->hand_motion_;
}

WorldFactory kinematic_world_factory() {
  return [](std::shared_ptr<const model::RobotModel> model, const Scenario& scenario) {
    return std::make_unique<World>(std::move(model), scenario);
  };
}

void World::rod_axis(Vector3& bottom, Vector3& top) const noexcept {
  WorldBase::rod_axis(rod_, bottom, top);
}

World::PalmContact World::palm_contact(const Frame& rod) const noexcept {
  const RodParams& r = scenario_.rod;
  const ContactParams& c = scenario_.contact;
  const Frame& tf = robot_.tool();
  const Vector3 bottom = rod.p - r.grasp_height * rod.R.col(2);
  const Vector3 top = rod.p + (r.length - r.grasp_height) * rod.R.col(2);
  const double s = closest_on_segment(bottom, top, tf.p);
  PalmContact pc;
  pc.point = bottom + s * (top - bottom);
  pc.local = tf.R.transpose() * (pc.point - tf.p);
  pc.in_region = pc.local.x() >= -c.palm_depth && std::abs(pc.local.y()) <= c.palm_half_width &&
                 std::abs(pc.local.z()) <= c.palm_half_length;
  return pc;
}

void World::hand_side_contact(Frame& rod, const Vector3& previous) noexcept {
  // The rod (its capsule) pressing on the hand's capsule outside the palm region: pushed out along
  // the separating direction, the hand and arm springs in series (as the palm contact).
  if (hand_capsule_ < 0) return;
  const WorldCapsule& hc = robot_.capsules()[static_cast<std::size_t>(hand_capsule_)];
  Vector3 bottom, top, bottom_before, top_before;
  WorldBase::rod_axis(rod, bottom, top);
  WorldBase::rod_axis(Frame{rod.R, previous}, bottom_before, top_before);
  const Push push =
      push_out(hc, hc.radius + scenario_.rod.radius, bottom, top, bottom_before, top_before);
  if (push.penetration <= 0.0) return;
  const double kc = scenario_.contact.stiffness;
  const double kh = scenario_.human.stiffness * std::max(human_.grip_strength(), 1e-3);
  const double shift = kc * push.penetration / (kc + kh);
  rod.p += shift * push.n;
  palm_force_ = kh * shift * push.n;
  palm_point_ = push.on_rod + shift * push.n;
}

void World::finger_contact(Frame& rod, const Vector3& previous) noexcept {
  // A rod pressed by a finger: pushed out along the separating direction, as by the back of the
  // hand (the MuJoCo world's finger geoms block it so too) — in front of the fingers' line by a
  // finger the closure has brought in (the gap between them narrower than the rod), or anywhere
  // by an open finger. A rod whose axis was behind the line and between the open fingers at the
  // step before is wrapped by the closing fingers, and captured when the closing ends.
  const RodParams& r = scenario_.rod;
  const Frame& tf = robot_.tool();
  const double kc = scenario_.contact.stiffness;
  const double kh = scenario_.human.stiffness * std::max(human_.grip_strength(), 1e-3);
  const std::array<WorldCapsule, 2> fingers =
      finger_capsules(tf, finger_x_, FingerGeometry::travel * (1.0 - hand_.closure()));
  Vector3 bottom_before, top_before;
  WorldBase::rod_axis(Frame{rod.R, previous}, bottom_before, top_before);
  for (const WorldCapsule& finger : fingers) {
    // The rod's axis as the first finger's push left it.
    Vector3 bottom, top;
    WorldBase::rod_axis(rod, bottom, top);
    const Push push =
        push_out(finger, finger.radius + r.radius, bottom, top, bottom_before, top_before);
    if (push.penetration <= 0.0) continue;
    const Vector3 before = tf.R.transpose() * (push.before - tf.p);
    if (hand_.closure() > 0.0 && before.x() <= finger_x_ &&
        std::abs(before.y()) < FingerGeometry::travel) {
      continue;
    }
    const double shift = kc * push.penetration / (kc + kh);
    rod.p += shift * push.n;
    palm_force_ += kh * shift * push.n;
    palm_point_ = push.on_rod + shift * push.n;
  }
}

void World::resolve_rod() noexcept {
  const Vector3 previous = rod_.p;
  const double dt = scenario_.dt;
  palm_force_.setZero();
  if (robot_holds_) {
    // The robot's hand is kinematic (infinitely stiff): the rod is where the hand holds it.
    rod_ = compose(robot_.tool(), rod_in_tool_);
  } else if (human_.holds()) {
    // Quasi-static: the rod sits at the person's target, pushed back along the approach axis
    // x_tf by the palm contact, or out of the hand's capsule by its back or sides, and out of the
    // fingers closing in front of it; person (K_h, weakening while the grip opens) and palm (K_c)
    // springs in series.
    rod_ = human_.target();
    const PalmContact pc = palm_contact(rod_);
    if (pc.in_region) {
      if (pc.local.x() < 0.0) {
        const double kc = scenario_.contact.stiffness;
        const double kh = scenario_.human.stiffness * std::max(human_.grip_strength(), 1e-3);
        const double penetration = -pc.local.x();
        const double shift = kc * penetration / (kc + kh);
        const Vector3 n = robot_.tool().R.col(0);
        rod_.p += shift * n;
        palm_force_ = kh * shift * n;
        palm_point_ = pc.point + shift * n;
      }
    } else {
      hand_side_contact(rod_, previous);
    }
    finger_contact(rod_, previous);
  } else if (!status_.rod_dropped) {
    // Nobody holds it: it falls (translation under gravity) until it lies on the table.
    rod_velocity_.z() -= kGravity * dt;
    rod_.p += rod_velocity_ * dt;
    Vector3 bottom, top;
    rod_axis(bottom, top);
    const double lowest = std::min(bottom.z(), top.z()) - scenario_.rod.radius;
    if (lowest < scenario_.world.table_height) {
      rod_.p.z() += scenario_.world.table_height - lowest;
      rod_velocity_.setZero();
      status_.rod_dropped = true;
      status_.drop_time = meas_.time;
    }
    return;
  } else {
    return;  // lying on the table
  }
  rod_velocity_ = (rod_.p - previous) / dt;
}

void World::compute_wrench() noexcept {
  const Frame& tf = robot_.tool();
  const HandParams& hp = scenario_.hand;
  const double m = scenario_.rod.mass;
  const Vector3 up = Vector3::UnitZ();
  // Without inertia (wrench.inertia false): the weights only, as if at rest.
  HandMotion motion;
  motion.frame = tf;
  if (scenario_.wrench.inertia) motion = hand_motion_.motion();
  // The robot carries its own hand: it exerts m_h (a + g ẑ) on it at the hand's centre of mass
  // (F_meas is what the robot exerts).
  const Wrench hand = carried_load_wrench(hp.mass, tf.p + tf.R * hp.com, motion);
  Vector3 F = hand.force;
  Vector3 M = hand.moment;
  const Vector3 Fh = human_.force_on_rod(rod_, m);
  double contact = 0.0;
  if (robot_holds_) {
    // The rod moves with the hand: robot force + person's force + weight = m a at its centre of
    // mass; the person's force acts at their grip.
    const Vector3 com = rod_.p + (scenario_.rod.com() - scenario_.rod.grasp_height) * rod_.R.col(2);
    const Wrench load = carried_load_wrench(m, com, motion);
    F += load.force - Fh;
    M += load.moment - (human_.grip_point(rod_) - tf.p).cross(Fh);
    if (human_.holds()) contact = (Fh - human_.weight_share() * m * kGravity * up).norm();
  } else if (palm_force_.squaredNorm() > 0.0) {
    F += palm_force_;
    M += (palm_point_ - tf.p).cross(palm_force_);
    contact = palm_force_.norm();
  }
  truth_.wrench.force = F;
  truth_.wrench.moment = M;
  truth_.contact_force = contact;
  truth_.human_force = Fh;
  truth_.human_load = Fh.z();
}

void World::detect_collisions() noexcept {
  const auto caps = robot_.capsules();
  const std::size_t n = caps.size();
  body_ = human_.body(human_.holds() ? human_.grip_point(rod_) : human_.free_hand());
  WorldCapsule rod;
  rod_axis(rod.a, rod.b);
  rod.radius = scenario_.rod.radius;
  const bool in_palm = palm_contact(rod_).in_region;
  const bool rod_held = robot_holds_ || human_.holds();
  // Broad phase: bounding spheres (centre, radius) give a lower bound on a capsule distance.
  const auto centre = [](const WorldCapsule& c) { return Vector3(0.5 * (c.a + c.b)); };
  const auto bound = [](const WorldCapsule& c) { return 0.5 * (c.b - c.a).norm() + c.radius; };
  const Vector3 rod_c = centre(rod);
  const double rod_r = bound(rod);
  // Exact distances within this range (truth's closest distances; 10 cm: the tool speed "within
  // 10 cm of the person's hand" is measured on it), a lower bound beyond.
  const double margin = 0.10;
  const double table = scenario_.world.table_height;
  double closest = std::numeric_limits<double>::infinity(), closest_hand = closest;
  std::array<Vector3, kBodyParts> part_c;
  std::array<double, kBodyParts> part_r;
  for (std::size_t b = 0; b < kBodyParts; ++b) {
    part_c[b] = centre(body_[b]);
    part_r[b] = bound(body_[b]);
  }
  // Two groups of parts, each in one sphere around its parts' spheres: the arm (hand, forearm:
  // closest_hand's) and the rest; a robot capsule beyond a group's sphere by the margin is
  // beyond each of its parts.
  constexpr std::size_t kArm = static_cast<std::size_t>(BodyPart::forearm) + 1;
  const auto group_sphere = [&](std::size_t first, std::size_t last, Vector3& c, double& r) {
    c.setZero();
    for (std::size_t b = first; b < last; ++b)
      c += part_c[b];
    c /= static_cast<double>(last - first);
    r = 0.0;
    for (std::size_t b = first; b < last; ++b)
      r = std::max(r, (part_c[b] - c).norm() + part_r[b]);
  };
  std::array<Vector3, 2> group_c;
  std::array<double, 2> group_r;
  group_sphere(0, kArm, group_c[0], group_r[0]);
  group_sphere(kArm, kBodyParts, group_c[1], group_r[1]);
  // The fingers' envelope is checked as the two fingers it encloses, where the hand's closure
  // puts them (stopped by a rod between them), as the MuJoCo world's finger geoms.
  double finger_y = FingerGeometry::travel * (1.0 - hand_.closure());
  if (robot_holds_ || in_palm) {
    finger_y = std::max(finger_y, scenario_.rod.radius + FingerGeometry::radius);
  }
  const std::array<WorldCapsule, 2> fingers = finger_capsules(robot_.tool(), finger_x_, finger_y);
  const auto distance = [&](std::size_t i, const WorldCapsule& other) {
    if (!fingers_[i]) return capsule_distance(caps[i], other);
    return std::min(capsule_distance(fingers[0], other), capsule_distance(fingers[1], other));
  };
  for (std::size_t i = 0; i < n; ++i) {
    if (fingers_[i]) {
      cap_centre_[i] = 0.5 * (centre(fingers[0]) + centre(fingers[1]));
      cap_bound_[i] = finger_y + bound(fingers[0]);
    } else {
      cap_centre_[i] = centre(caps[i]);
      cap_bound_[i] = bound(caps[i]);
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (fingers_[i] == 2) continue;  // the fingers are checked once, with the first
    const int ci = static_cast<int>(i);
    const Vector3& cap_c = cap_centre_[i];
    const double cap_r = cap_bound_[i];
    // (a) robot vs the person's body.
    const std::array<double, 2> group_lower{(cap_c - group_c[0]).norm() - cap_r - group_r[0],
                                            (cap_c - group_c[1]).norm() - cap_r - group_r[1]};
    for (std::size_t b = 0; b < kBodyParts; ++b) {
      const WorldCapsule& part = body_[b];
      const double far = group_lower[b < kArm ? 0 : 1];
      const double lower = far > margin ? far : (cap_c - part_c[b]).norm() - cap_r - part_r[b];
      const double d = lower > margin ? lower : distance(i, part);
      closest = std::min(closest, d);
      if (b <= static_cast<std::size_t>(BodyPart::forearm))
        closest_hand = std::min(closest_hand, d);
      char& t = touching_person_[i * kBodyParts + b];
      if (d < 0.0 && !t) {
        record(CollisionKind::robot_person, ci, to_string(static_cast<BodyPart>(b)), -d);
      }
      t = d < 0.0;
    }
    // (b) the rod vs the robot outside the palm region (not a falling or dropped rod: that trial
    // has failed already).
    const bool is_hand = robot_.capsule_link(i) == hand_link_;
    const CollisionKind kind = is_hand ? CollisionKind::rod_hand_back : CollisionKind::rod_link;
    char& tr = touching_rod_[(is_hand ? 0 : n) + i];
    bool touch = false;
    double dr = 0.0;
    if (rod_held && !fingers_[i] && !(is_hand && robot_holds_) &&
        (cap_c - rod_c).norm() - cap_r - rod_r <= 0.0) {
      dr = capsule_distance(caps[i], rod);
      touch = dr < 0.0 && !(is_hand && in_palm);
    }
    if (touch && !tr) record(kind, ci, {}, -dr);
    tr = touch;
    // (c) the table.
    if (!on_table_[i]) {
      const auto lowest = [](const WorldCapsule& c) {
        return std::min(c.a.z(), c.b.z()) - c.radius;
      };
      const double depth = table - (fingers_[i] ? std::min(lowest(fingers[0]), lowest(fingers[1]))
                                                : lowest(caps[i]));
      char& tt = touching_table_[i];
      if (depth > 0.0 && !tt) record(CollisionKind::robot_table, ci, {}, depth);
      tt = depth > 0.0;
    }
  }
  // (d) self-collision of non-adjacent links.
  for (std::size_t k = 0; k < self_pairs_.size(); ++k) {
    const auto [i, j] = self_pairs_[k];
    const WorldCapsule& ca = caps[static_cast<std::size_t>(i)];
    const WorldCapsule& cb = caps[static_cast<std::size_t>(j)];
    bool touch = false;
    double d = 0.0;
    const auto ui = static_cast<std::size_t>(i), uj = static_cast<std::size_t>(j);
    if ((cap_centre_[ui] - cap_centre_[uj]).norm() - cap_bound_[ui] - cap_bound_[uj] <= 0.0) {
      d = fingers_[ui] ? distance(ui, cb) : distance(uj, ca);
      touch = d < 0.0;
    }
    char& ts = touching_self_[k];
    if (touch && !ts) {
      record(CollisionKind::self, i, model_->collision_capsules()[static_cast<std::size_t>(j)].link,
             -d);
    }
    ts = touch;
  }
  truth_.human_robot_distance = closest;
  truth_.hand_robot_distance = closest_hand;
}

const Measurements& World::step(const Eigen::Ref<const Eigen::VectorXd>& qdot,
                                HandCommand hand) noexcept {
  const double dt = scenario_.dt;
  const std::uint64_t k = begin_step();
  const double t = meas_.time;
  // What the person feels comes from the previous step.
  const HumanPerception in = perception(rod_, rod_velocity_, robot_holds_);

  robot_.step(qdot, dt);
  hand_motion_.update(robot_.tool(), dt);
  const bool finished_closing = hand_.step(hand, dt);
  human_.step(t, dt, in);
  // The opening hand lets go of the rod below the release closure.
  if (robot_holds_ && hand_.state() == HandState::opening &&
      hand_.closure() < scenario_.hand.release_progress) {
    robot_holds_ = false;
    status_.robot_release_time = t;
    if (!human_.holds()) rod_velocity_.setZero();
  }
  resolve_rod();
  // The grasp is decided when the hand finishes closing: the rod's axis must be in the palm's
  // capture region (near the {tf} origin, aligned with z_tf) — a falling rod is caught so too.
  if (finished_closing && !robot_holds_ && !status_.rod_dropped) {
    const PalmContact pc = palm_contact(rod_);
    const double cosang = std::abs(rod_.R.col(2).dot(robot_.tool().R.col(2)));
    if (pc.local.norm() <= scenario_.hand.capture_radius &&
        cosang >= std::cos(scenario_.hand.capture_angle)) {
      robot_holds_ = true;
      rod_in_tool_ = compose(inverse(robot_.tool()), rod_);
      rod_velocity_.setZero();
      ++status_.grasps;
      if (status_.grasp_time < 0.0) status_.grasp_time = t;
      palm_force_.setZero();
    } else {
      ++status_.failed_grasps;
    }
  }
  compute_wrench();
  detect_collisions();
  // Had the robot's hand reached the rod (if the person lets go now)?
  const PalmContact pc = palm_contact(rod_);
  const bool reached = pc.in_region && pc.local.norm() <= WorldLimits::reach_distance;
  sense(k, rod_, robot_holds_, reached, robot_, robot_);
  fill_truth(rod_, robot_.tool(), robot_holds_);
  return meas_;
}

}  // namespace baton::sim
