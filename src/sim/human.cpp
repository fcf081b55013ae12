#include "baton/sim/human.hpp"

#include "baton/sim/replay.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace baton::sim {

namespace {
constexpr double kWeightRamp = 0.3;  // receiver: takes the weight over this time [s]

// Minimum-jerk profile s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ on τ ∈ [0, 1].
double minimum_jerk(double tau) noexcept {
  tau = std::clamp(tau, 0.0, 1.0);
  return tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau));
}

Frame interpolate(const Frame& a, const Frame& b, double s) noexcept {
  Frame f;
  f.p = a.p + s * (b.p - a.p);
  const Eigen::Quaterniond qa(a.R), qb(b.R);
  f.R = qa.slerp(s, qb).toRotationMatrix();
  return f;
}
}  // namespace

std::string_view to_string(HumanPhase phase) noexcept {
  switch (phase) {
    case HumanPhase::waiting:
      return "waiting";
    case HumanPhase::reaching:
      return "reaching";
    case HumanPhase::holding:
      return "holding";
    case HumanPhase::releasing:
      return "releasing";
    case HumanPhase::opening:
      return "opening";
    case HumanPhase::breaking:
      return "breaking";
    case HumanPhase::grasping:
      return "grasping";
    case HumanPhase::pulling:
      return "pulling";
    case HumanPhase::withdrawing:
      return "withdrawing";
    case HumanPhase::done:
      return "done";
  }
  return "?";
}

std::string_view to_string(BodyPart part) noexcept {
  switch (part) {
    case BodyPart::hand:
      return "hand";
    case BodyPart::forearm:
      return "forearm";
    case BodyPart::upper_arm:
      return "upper_arm";
    case BodyPart::torso:
      return "torso";
    case BodyPart::head:
      return "head";
  }
  return "?";
}

Human::Human(const HumanParams& params, const RodParams& rod, double table_height,
             std::uint64_t seed) noexcept
    : p_(params), rod_(rod), grip_(0.0, 0.0, rod.grip_height - rod.grasp_height), rng_(seed) {
  // Where the person stands and which way they face: the giver faces the offer, the receiver the
  // robot's base axis; without a standing point, on the ray from the base's axis through the
  // offer (giver) or the hand's rest (receiver), stand_distance beyond it.
  floor_ = table_height - BodyDimensions::floor_below_table;
  const Vector3 anchor = p_.role == HumanRole::giver ? p_.offer_position : p_.start_position;
  Vector3 radial(anchor.x(), anchor.y(), 0.0);
  radial = radial.norm() > 1e-9 ? Vector3(radial.normalized()) : Vector3(Vector3::UnitX());
  stand_ = p_.has_stand_position
               ? Vector3(p_.stand_position.x(), p_.stand_position.y(), 0.0)
               : Vector3(Vector3(anchor.x(), anchor.y(), 0.0) +
                         (p_.role == HumanRole::giver ? p_.stand_distance : 0.2) * radial);
  stand_.z() = floor_;
  Vector3 f = p_.role == HumanRole::giver ? Vector3(anchor - stand_) : Vector3(-stand_);
  f.z() = 0.0;
  facing_ = f.norm() > 1e-9 ? Vector3(f.normalized()) : Vector3(-radial);
  // A person facing f has their right side at f × z.
  const Vector3 right = facing_.cross(Vector3::UnitZ());
  side_ = p_.handedness == Handedness::right ? right : Vector3(-right);
  rest_.p = p_.start_position;
  rest_.R = p_.role == HumanRole::giver ? p_.offer_orientation : Matrix3::Identity();
  if (p_.role == HumanRole::giver && p_.replay) rest_ = p_.replay->front();
  base_ = rest_;
  target_ = rest_;
  holds_ = p_.role == HumanRole::giver;
  weight_share_ = holds_ ? 1.0 : 0.0;
  // Tremor along a random direction with a random phase; drift per axis with random phases and
  // rates around 1/drift_period.
  Vector3 d(rng_.gaussian(), rng_.gaussian(), rng_.gaussian());
  if (d.norm() > 1e-9) tremor_dir_ = d.normalized();
  tremor_phase_ = rng_.uniform(0.0, 2.0 * std::numbers::pi);
  for (int i = 0; i < 3; ++i) {
    drift_phase_[i] = rng_.uniform(0.0, 2.0 * std::numbers::pi);
    drift_rate_[i] = 2.0 * std::numbers::pi / p_.drift_period * rng_.uniform(0.7, 1.3);
  }
}

void Human::set_rest(const Frame& rest) noexcept {
  rest_ = rest;
  base_ = rest;
  target_ = rest;
}

void Human::start_move(const Frame& from, const Frame& to, double t, double duration) noexcept {
  move_from_ = from;
  move_to_ = to;
  move_t0_ = t;
  move_T_ = duration;
}

Frame Human::move_pose(double t) const noexcept {
  return interpolate(move_from_, move_to_, minimum_jerk((t - move_t0_) / move_T_));
}

Vector3 Human::tremor_and_drift(double t) const noexcept {
  const double th = t - hold_t0_;
  Vector3 v = p_.tremor_amplitude *
              std::sin(2.0 * std::numbers::pi * p_.tremor_frequency * th + tremor_phase_) *
              tremor_dir_;
  // Drift starts at zero when holding begins: sin(ωt + φ) − sin(φ), scaled to the amplitude.
  for (int i = 0; i < 3; ++i) {
    v[i] += p_.drift_amplitude *
            (std::sin(drift_rate_[i] * th + drift_phase_[i]) - std::sin(drift_phase_[i])) * 0.5;
  }
  return v;
}

Vector3 Human::force_on_rod(const Frame& rod, double mass) const noexcept {
  if (!holds_) return Vector3::Zero();
  return grip_strength_ * (weight_share_ * mass * kGravity * Vector3::UnitZ() +
                           p_.stiffness * (grip_point(target_) - grip_point(rod)));
}

Body Human::body(const Vector3& hand) const noexcept {
  using D = BodyDimensions;
  const Vector3 up = Vector3::UnitZ();
  // Torso and shoulder upright over the standing point; the person leans in (the whole upper
  // body shifted towards the hand) when the hand is beyond max_stretch of the arm's reach.
  const Vector3 hip = stand_ + D::hip_height * up;
  Vector3 neck = stand_ + D::neck_height * up;
  Vector3 shoulder = stand_ + D::shoulder_height * up + D::shoulder_offset * side_;
  const double a = p_.upper_arm_length, b = p_.forearm_length;
  Vector3 reach = hand - shoulder;
  const double excess = reach.norm() - D::max_stretch * (a + b);
  if (excess > 0.0) {
    const Vector3 shift = excess * reach.normalized();
    shoulder += shift;
    neck += shift;
    reach = hand - shoulder;
  }
  // Two-link arm, elbow down and out.
  const double d = std::clamp(reach.norm(), std::abs(a - b) + 1e-6, a + b);
  const Vector3 u = reach.norm() > 1e-9 ? Vector3(reach.normalized()) : Vector3(-up);
  const double x = (a * a - b * b + d * d) / (2.0 * d);
  const double r = std::sqrt(std::max(0.0, a * a - x * x));
  Vector3 n = -up + 0.5 * side_;
  n -= n.dot(u) * u;
  n = n.norm() > 1e-9 ? Vector3(n.normalized()) : Vector3(side_);
  const Vector3 elbow = shoulder + x * u + r * n;
  Vector3 w = elbow - hand;
  w = w.norm() > 1e-9 ? Vector3(w.normalized()) : Vector3(-u);
  const Vector3 wrist = hand + D::hand_length * w;
  Body body;
  body[static_cast<std::size_t>(BodyPart::hand)] = {hand, wrist, p_.hand_radius};
  body[static_cast<std::size_t>(BodyPart::forearm)] = {wrist, elbow, D::forearm_radius};
  body[static_cast<std::size_t>(BodyPart::upper_arm)] = {elbow, shoulder, D::upper_arm_radius};
  body[static_cast<std::size_t>(BodyPart::torso)] = {hip, neck, D::torso_radius};
  const Vector3 head = neck + (D::head_height - D::neck_height) * up;
  body[static_cast<std::size_t>(BodyPart::head)] = {head, head, D::head_radius};
  return body;
}

void Human::start_opening(double t) noexcept {
  phase_ = HumanPhase::opening;
  open_t0_ = t;
}

void Human::step(double t, double dt, const HumanPerception& in) noexcept {
  if (p_.role == HumanRole::giver) {
    step_giver(t, dt, in);
  } else {
    step_receiver(t, dt, in);
  }
}

void Human::step_giver(double t, double dt, const HumanPerception& in) noexcept {
  const Frame offer{p_.offer_orientation, p_.offer_position};
  const bool before_robot = holds_ && !in.robot_holds &&
                            (phase_ == HumanPhase::reaching || phase_ == HumanPhase::holding ||
                             phase_ == HumanPhase::waiting);
  // Intent break: withdraw with the rod at the scheduled time unless the robot holds it.
  if (!break_done_ && p_.intent_break_time >= 0.0 && t >= p_.intent_break_time) {
    break_done_ = true;
    if (before_robot) {
      start_move(base_, rest_, t, p_.withdraw_duration);
      phase_ = HumanPhase::breaking;
      break_time_ = t;
      replaying_ = false;
    }
  }
  // Withdrawal in reaction to the robot: its hand comes close to the person's, fast.
  if (p_.withdraw_if_closer_than > 0.0 && withdrew_time_ < 0.0 && before_robot &&
      phase_ != HumanPhase::waiting &&
      (in.robot_hand - grip_point(in.rod)).norm() < p_.withdraw_if_closer_than &&
      in.robot_hand_speed > p_.withdraw_if_faster_than) {
    break_done_ = true;
    start_move(base_, rest_, t, p_.withdraw_duration);
    phase_ = HumanPhase::breaking;
    break_time_ = withdrew_time_ = t;
    replaying_ = false;
  }
  // Early release: the person lets go at let_go_time whatever the robot does.
  if (holds_ && p_.let_go_time >= 0.0 && t >= p_.let_go_time && let_go_at_ < 0.0 &&
      phase_ != HumanPhase::opening) {
    let_go_at_ = t;
    start_opening(t);
  }
  // Release rule: the robot's hand holds the rod and the load the person carries has dropped to
  // a share of the weight, sustained for the confirm time and at least hold_time after it first
  // did; the grip starts opening after the reaction delay.
  if (holds_ && !p_.hold_forever && phase_ != HumanPhase::releasing &&
      phase_ != HumanPhase::opening) {
    const bool unloaded =
        in.robot_holds && in.load <= p_.release_load_fraction * rod_.mass * kGravity;
    if (!unloaded) {
      condition_since_ = -1.0;
    } else if (condition_since_ < 0.0) {
      condition_since_ = t;
      if (unloaded_first_ < 0.0) unloaded_first_ = t;
    }
    if (unloaded && t - condition_since_ >= p_.release_confirm_time - 1e-12 &&
        t - unloaded_first_ >= p_.hold_time - 1e-12) {
      phase_ = HumanPhase::releasing;
      release_at_ = t + p_.reaction_delay;
    }
  }
  // A support that yields: holding the rod with the robot, the person lets the robot have the
  // share of the weight it took (the load they feel is below what they support), over
  // support_yield_time; what they gave they do not take back. Yielding is not letting go: the
  // grip stays closed until the release rule (or never, hold_forever).
  if (holds_ && p_.support_yield_time > 0.0 && rod_.mass > 0.0 && in.robot_holds &&
      (phase_ == HumanPhase::holding || phase_ == HumanPhase::releasing)) {
    const double felt = in.load / (grip_strength_ * rod_.mass * kGravity);
    if (felt < weight_share_) {
      const double rate = std::min(1.0, dt / p_.support_yield_time);
      weight_share_ = std::max(0.0, weight_share_ - rate * (weight_share_ - felt));
    }
  }
  switch (phase_) {
    case HumanPhase::waiting:
      if (!break_done_ && t >= p_.start_time) {
        if (p_.replay) {
          replaying_ = true;
          replay_t0_ = t;
        } else {
          start_move(rest_, offer, t, p_.reach_duration);
        }
        phase_ = HumanPhase::reaching;
      } else if (break_done_ && !reoffer_done_ && p_.reoffer_time >= 0.0 && t >= p_.reoffer_time) {
        reoffer_done_ = true;
        start_move(base_, Frame{p_.reoffer_orientation, p_.reoffer_position}, t, p_.reach_duration);
        phase_ = HumanPhase::reaching;
      }
      break;
    case HumanPhase::reaching:
      if (replaying_) {
        // The recording replaces the reach; the person holds where it ends.
        const double tr = t - replay_t0_;
        base_ = p_.replay->at(p_.replay->start_time() + tr, replay_cursor_);
        if (tr >= p_.replay->duration()) {
          replaying_ = false;
          phase_ = HumanPhase::holding;
          hold_t0_ = t;
        }
        break;
      }
      if (p_.hesitation_time >= 0.0 && t >= p_.hesitation_time &&
          t < p_.hesitation_time + p_.hesitation_duration) {
        // Hesitating: the reach pauses where it is (its clock stops).
        move_t0_ += dt;
      }
      base_ = move_pose(t);
      if (move_done(t)) {
        phase_ = HumanPhase::holding;
        hold_t0_ = t;
      }
      break;
    case HumanPhase::holding:
      break;
    case HumanPhase::releasing:
      if (t < release_at_) break;
      start_opening(t);
      [[fallthrough]];
    case HumanPhase::opening: {
      // The grip opens linearly over release_duration; when it is open the person lets go and
      // the hand withdraws from where it is (on the rod).
      const double s = p_.release_duration > 0.0 ? (t - open_t0_) / p_.release_duration : 1.0;
      grip_strength_ = std::clamp(1.0 - s, 0.0, 1.0);
      if (s >= 1.0 - 1e-12) {
        holds_ = false;
        grip_strength_ = 0.0;
        weight_share_ = 0.0;
        release_time_ = t;
        const Frame from = in.rod;
        start_move(from, rest_, t, p_.withdraw_duration);
        base_ = from;
        phase_ = HumanPhase::withdrawing;
      }
      break;
    }
    case HumanPhase::breaking:
      base_ = move_pose(t);
      if (move_done(t)) phase_ = HumanPhase::waiting;
      break;
    case HumanPhase::withdrawing:
      base_ = move_pose(t);
      if (move_done(t)) phase_ = HumanPhase::done;
      break;
    default:
      break;
  }
  target_ = base_;
  if (phase_ == HumanPhase::holding || phase_ == HumanPhase::releasing ||
      phase_ == HumanPhase::opening) {
    target_.p += tremor_and_drift(t);
  }
}

void Human::step_receiver(double t, double dt, const HumanPerception& in) noexcept {
  switch (phase_) {
    case HumanPhase::waiting: {
      // The rod counts as presented when the robot holds it still.
      const bool still = in.robot_holds && in.rod_velocity.norm() <= p_.still_speed;
      if (!still) {
        still_since_ = -1.0;
      } else if (still_since_ < 0.0) {
        still_since_ = t;
      }
      if (t >= p_.start_time && still && t - still_since_ >= p_.still_time - 1e-12) {
        start_move(base_, in.rod, t, p_.reach_duration);
        phase_ = HumanPhase::reaching;
      }
      break;
    }
    case HumanPhase::reaching: {
      // A reach towards a possibly moving rod: blend from the start to the rod's current pose.
      move_to_ = in.rod;
      base_ = move_pose(t);
      if (move_done(t) && (grip_point(base_) - grip_point(in.rod)).norm() <= p_.grasp_tolerance) {
        phase_ = HumanPhase::grasping;
        grasp_start_ = t;
      }
      break;
    }
    case HumanPhase::grasping:
      base_ = in.rod;
      if (t - grasp_start_ >= p_.grasp_time - 1e-12) {
        holds_ = true;
        grasp_time_ = t;
        hold_t0_ = t;
        Vector3 u = rest_.p - in.rod.p;
        pull_dir_ = u.norm() > 1e-9 ? Vector3(u.normalized()) : Vector3(Vector3::UnitX());
        phase_ = HumanPhase::pulling;
        pull_ = 0.0;
      }
      break;
    case HumanPhase::pulling:
      if (!in.robot_holds) {
        // The robot let go: the hand stops where the rod is and withdraws with it.
        base_ = in.rod;
        start_move(in.rod, rest_, t, p_.withdraw_duration);
        phase_ = HumanPhase::withdrawing;
        weight_share_ = 1.0;
        pull_ = 0.0;
        release_time_ = t;
        break;
      }
      weight_share_ = std::min(1.0, (t - grasp_time_) / kWeightRamp);
      pull_ = std::min(p_.pull_max, pull_ + p_.pull_rate * dt);
      break;
    case HumanPhase::withdrawing:
      base_ = move_pose(t);
      if (move_done(t)) phase_ = HumanPhase::done;
      break;
    default:
      break;
  }
  target_ = base_;
  if (phase_ == HumanPhase::pulling) target_.p += (pull_ / p_.stiffness) * pull_dir_;
}

}  // namespace baton::sim
