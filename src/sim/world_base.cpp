#include "baton/sim/world_base.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "baton/error.hpp"

namespace baton::sim {

namespace {
constexpr std::size_t kEventCapacity = 256;
}  // namespace

std::uint64_t sub_seed(std::uint64_t seed, std::uint64_t stream) noexcept {
  return seed * 0x9e3779b97f4a7c15ULL + stream * 0xd1b54a32d192ed03ULL + 1;
}

WorldBase::WorldBase(std::shared_ptr<const model::RobotModel> model, const Scenario& scenario,
                     const char* who)
    : model_(model ? std::move(model) : throw Error(std::string(who) + ": no robot model")),
      scenario_((validate(scenario, "scenario '" + scenario.name + "'"), scenario)),
      hand_(scenario_.hand),
      human_(scenario_.human, scenario_.rod, scenario_.world.table_height,
             sub_seed(scenario_.seed, 1)),
      tracker_(scenario_.tracker, scenario_.dt, sub_seed(scenario_.seed, 2)),
      arm_trackers_{Tracker(scenario_.tracker, scenario_.dt, sub_seed(scenario_.seed, 4)),
                    Tracker(scenario_.tracker, scenario_.dt, sub_seed(scenario_.seed, 5)),
                    Tracker(scenario_.tracker, scenario_.dt, sub_seed(scenario_.seed, 6)),
                    Tracker(scenario_.tracker, scenario_.dt, sub_seed(scenario_.seed, 7)),
                    Tracker(scenario_.tracker, scenario_.dt, sub_seed(scenario_.seed, 8)),
                    Tracker(scenario_.tracker, scenario_.dt, sub_seed(scenario_.seed, 9))},
      wrench_(scenario_.wrench, scenario_.dt, sub_seed(scenario_.seed, 3)) {
  events_.resize(kEventCapacity);
}

void WorldBase::rod_axis(const Frame& rod, Vector3& bottom, Vector3& top) const noexcept {
  const RodParams& r = scenario_.rod;
  bottom = rod.p - r.grasp_height * rod.R.col(2);
  top = rod.p + (r.length - r.grasp_height) * rod.R.col(2);
}

std::uint64_t WorldBase::begin_step() noexcept {
  const std::uint64_t k = ++status_.steps;
  meas_.time = static_cast<double>(k) * scenario_.dt;
  return k;
}

HumanPerception WorldBase::perception(const Frame& rod, const Vector3& rod_velocity,
                                      bool robot_holds) const noexcept {
  HumanPerception in;
  in.rod = rod;
  in.rod_velocity = rod_velocity;
  in.robot_holds = robot_holds;
  in.load = truth_.human_load;
  in.robot_hand = robot().tool().p;
  in.robot_hand_speed = robot().tool_velocity().norm();
  return in;
}

// The person's hand centre (0), wrist (1), elbow (2), shoulder (3), pelvis (4) and head (5) in
// {w}: the ends of the body's hand, forearm and upper-arm capsules, the hip end of the torso's and
// the head's centre.
Vector3 WorldBase::arm_point(std::size_t i) const noexcept {
  const auto part = [&](BodyPart p) -> const WorldCapsule& {
    return body_[static_cast<std::size_t>(p)];
  };
  switch (i) {
    case 0:
      return part(BodyPart::hand).a;
    case 1:
      return part(BodyPart::hand).b;
    case 2:
      return part(BodyPart::forearm).b;
    case 3:
      return part(BodyPart::upper_arm).b;
    case 4:
      return part(BodyPart::torso).a;
    default:
      return part(BodyPart::head).a;
  }
}

void WorldBase::track_arm() noexcept {
  meas_.person_hand = arm_trackers_[0].output();
  meas_.person_wrist = arm_trackers_[1].output();
  meas_.person_elbow = arm_trackers_[2].output();
  meas_.person_shoulder = arm_trackers_[3].output();
  meas_.person_pelvis = arm_trackers_[4].output();
  meas_.person_head = arm_trackers_[5].output();
}

void WorldBase::prime_sensors(const Frame& rod, bool visible, bool again) noexcept {
  if (again) {
    tracker_.reprime(rod, visible);
  } else {
    tracker_.prime(rod, visible);
  }
  for (std::size_t i = 0; i < arm_trackers_.size(); ++i) {
    const Frame arm{Matrix3::Identity(), arm_point(i)};
    if (again) {
      arm_trackers_[i].reprime(arm);
    } else {
      arm_trackers_[i].prime(arm);
    }
  }
  track_arm();
  human_held_ = human_.holds();
  meas_.q = robot().q();
  meas_.qdot = robot().qdot();
  meas_.object = tracker_.output();
  meas_.wrench = wrench_.noiseless(truth_.wrench, hand_motion_.motion());
  meas_.hand = hand_.state();
  meas_.hand_closure = hand_.closure();
}

void WorldBase::check_limits(bool robot_holds, bool reached) noexcept {
  // The true contact force above the limit for longer than the limit's time.
  const double f = truth_.contact_force;
  if (status_.force_limit_time < 0.0) {
    status_.force_limit_peak = std::max(status_.force_limit_peak, f);
    if (f > WorldLimits::contact_force) {
      if (force_over_since_ < 0.0) force_over_since_ = meas_.time;
      if (meas_.time - force_over_since_ > WorldLimits::contact_force_time + 1e-12) {
        status_.force_limit_time = meas_.time;
      }
    } else {
      force_over_since_ = -1.0;
    }
  }
  // The person let go while the robot did not hold the rod: had the robot's hand reached it?
  if (human_held_ && !human_.holds() && !robot_holds && status_.let_go_time < 0.0) {
    status_.let_go_time = meas_.time;
    status_.let_go_unreached = !reached;
  }
  human_held_ = human_.holds();
  if (status_.withdrew_time < 0.0 && human_.withdrew_time() >= 0.0) {
    status_.withdrew_time = human_.withdrew_time();
  }
}

bool WorldBase::rod_occluded(const Frame& rod,
                             std::span<const WorldCapsule> capsules) const noexcept {
  if (!scenario_.tracker.occlusion) return false;
  Vector3 bottom, top;
  rod_axis(rod, bottom, top);
  return line_of_sight_blocked(scenario_.tracker.position, top, capsules, 0.01);
}

void WorldBase::sense(std::uint64_t k, const Frame& rod, bool robot_holds, bool reached,
                      const Robot& robot, const Robot& commanded) noexcept {
  check_limits(robot_holds, reached);
  tracker_.step(k, rod, !(tracker_.captures_at(k) && rod_occluded(rod, robot.capsules())));
  for (std::size_t i = 0; i < arm_trackers_.size(); ++i)
    arm_trackers_[i].step(k, Frame{Matrix3::Identity(), arm_point(i)});
  track_arm();
  wrench_.step(truth_.wrench, hand_motion_.motion());
  meas_.q = robot.q();
  meas_.qdot = robot.qdot();
  meas_.object = tracker_.output();
  meas_.wrench = wrench_.output();
  meas_.hand = hand_.state();
  meas_.hand_closure = hand_.closure();
  status_.robot = commanded.status();
  status_.time_up = meas_.time >= scenario_.duration - 0.5 * scenario_.dt;
}

void WorldBase::fill_truth(const Frame& rod, const Frame& tool, bool robot_holds) noexcept {
  Vector3 bottom, top;
  rod_axis(rod, bottom, top);
  const double s = closest_on_segment(bottom, top, tool.p);
  truth_.object = rod;
  truth_.tool = tool;
  truth_.holder = robot_holds ? (human_.holds() ? RodHolder::both : RodHolder::robot)
                              : (human_.holds() ? RodHolder::human : RodHolder::none);
  truth_.hand_object_distance = (tool.p - rod.p).norm();
  truth_.axis_distance = (bottom + s * (top - bottom) - tool.p).norm();
  truth_.axis_angle = std::acos(std::min(1.0, std::abs(rod.R.col(2).dot(tool.R.col(2)))));
  truth_.human_hand = human_.holds() ? human_.grip_point(rod) : human_.free_hand();
  truth_.human_offset =
      human_.holds() ? Vector3(human_.free_hand() - human_.grip_point(rod)) : Vector3::Zero();
  truth_.human_phase = human_.phase();
  truth_.human_grip = human_.holds() ? human_.grip_strength() : 0.0;
  truth_.rod_falling = !robot_holds && !human_.holds() && !status_.rod_dropped;
  truth_.rod_dropped = status_.rod_dropped;
}

void WorldBase::record(CollisionKind kind, int capsule, std::string_view other,
                       double depth) noexcept {
  status_.failed = true;
  if (event_count_ >= events_.size()) {
    ++status_.events_dropped;
    return;
  }
  CollisionEvent& e = events_[event_count_++];
  e.time = meas_.time;
  e.kind = kind;
  e.capsule = capsule;
  e.link = model_->collision_capsules()[static_cast<std::size_t>(capsule)].link;
  e.other = other;
  e.depth = depth;
}

}  // namespace baton::sim
