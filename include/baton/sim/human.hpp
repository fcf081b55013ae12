#pragma once
// The simulated person, giver or receiver (docs/conventions.md §5, defaults §5.1). The person's arm
// is a spring (stiffness K_h) pulling the hand towards a target that moves with minimum-jerk
// profiles, with tremor and slow drift while holding; a giver supports the rod's weight, and that
// support may yield to a robot that takes some of it. The person is quasi-static (no mass): the
// World resolves where the rod is from who holds it, and reports back what the person feels.

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "baton/sim/geometry.hpp"
#include "baton/sim/random.hpp"
#include "baton/sim/scenario.hpp"

namespace baton::sim {

/// The person's phase (summary.json and trial.csv name it in timeouts).
enum class HumanPhase {
  waiting,      ///< before the reach (or after an intent break, until the re-offer)
  reaching,     ///< giver: bringing the rod to the offer pose; receiver: empty hand to the rod
  holding,      ///< giver: holding the rod at the offer pose (tremor, drift)
  releasing,    ///< giver: decided to let go, within the reaction delay
  opening,      ///< giver: the grip opens (release_duration), carrying a decreasing share
  breaking,     ///< giver: intent break, withdrawing with the rod
  grasping,     ///< receiver: hand at the rod, closing the fingers
  pulling,      ///< receiver: holding the rod with the robot, pulling with increasing force
  withdrawing,  ///< going back to the start pose (giver: empty; receiver: with the rod)
  done,         ///< at rest after withdrawing
};

/// Snake-case name ("waiting", "reaching", ...).
std::string_view to_string(HumanPhase phase) noexcept;

/// The person's body as capsules (BodyPart order).
enum class BodyPart {
  hand,       ///< the hand holding (or taking) the rod
  forearm,    ///< wrist to elbow
  upper_arm,  ///< elbow to shoulder
  torso,      ///< hips to neck
  head        ///< a sphere
};
constexpr std::size_t kBodyParts = 5;  ///< the number of BodyPart values
/// Name of a body part ("hand", "forearm", "upper_arm", "torso", "head").
std::string_view to_string(BodyPart part) noexcept;
/// The body's capsules in {w}, indexed by BodyPart.
using Body = std::array<WorldCapsule, kBodyParts>;

/// Body proportions of a 1.75 m adult standing on a floor `floor_below_table` under the table's
/// top (docs/sim.md, "The person's body") [m].
struct BodyDimensions {
  static constexpr double floor_below_table = 0.75;  ///< the floor under the table's top
  static constexpr double hip_height = 0.93;         ///< above the floor
  static constexpr double shoulder_height = 1.43;    ///< above the floor
  static constexpr double neck_height = 1.45;        ///< top of the torso capsule's axis
  static constexpr double head_height = 1.63;        ///< head centre above the floor
  static constexpr double shoulder_offset = 0.19;    ///< shoulder joint from the body's mid-plane
  static constexpr double torso_radius = 0.15;       ///< torso capsule
  static constexpr double head_radius = 0.10;        ///< head sphere
  static constexpr double upper_arm_radius = 0.045;  ///< upper arm capsule
  static constexpr double forearm_radius = 0.035;    ///< forearm capsule
  static constexpr double hand_length = 0.08;        ///< grip point to wrist
  static constexpr double max_stretch = 0.95;  ///< leans in beyond this share of the arm's reach
};

/// What the person perceives at the start of a step (the World's previous state): the rod, the
/// load they carry, and where the robot's hand is and how fast it moves (what they see). Nothing
/// of the controller.
struct HumanPerception {
  Frame rod;                               ///< the rod's {obj} in {w}
  Vector3 rod_velocity = Vector3::Zero();  ///< of {obj}'s origin, in {w} [m/s]
  bool robot_holds = false;                ///< the robot's hand holds the rod
  double load = 0.0;  ///< vertical force the person exerts on the rod [N] (up > 0)
  Vector3 robot_hand = Vector3::Zero();  ///< the robot's {tf} origin in {w} [m]
  double robot_hand_speed = 0.0;         ///< [m/s]
};

/// The simulated person (giver or receiver): a spring-held hand on a minimum-jerk target, their
/// own release rule, hesitation, withdrawal and a body of capsules (docs/sim.md). Per-step code:
/// no allocation.
class Human {
 public:
  /// `table_height`: the table's top in {w} (the person stands on the floor below it) [m].
  Human(const HumanParams& params, const RodParams& rod, double table_height,
        std::uint64_t seed) noexcept;

  /// Advances the person to time t [s] (one step of dt).
  void step(double t, double dt, const HumanPerception& in) noexcept;

  /// The person's phase.
  HumanPhase phase() const noexcept { return phase_; }
  /// The person holds the rod.
  bool holds() const noexcept { return holds_; }
  /// The arm's target for the rod's {obj} frame in {w} (also the empty hand's, as if it held a
  /// rod), including tremor and drift.
  const Frame& target() const noexcept { return target_; }
  /// The person's grip point on a rod whose {obj} is `rod` (in {w}).
  Vector3 grip_point(const Frame& rod) const noexcept { return rod.p + rod.R * grip_; }
  /// Share of the rod's weight the person supports while holding (0..1), times the grip.
  double weight_share() const noexcept { return grip_strength_ * weight_share_; }
  /// The grip: 1 holding, falling to 0 while the hand opens.
  double grip_strength() const noexcept { return grip_strength_; }
  /// Force the person exerts on the rod whose {obj} is `rod`, in {w} [N], with rod mass m.
  Vector3 force_on_rod(const Frame& rod, double mass) const noexcept;
  /// The person's body capsules in {w} given where the hand's grip point is.
  Body body(const Vector3& hand) const noexcept;
  /// The standing point (under the hips), {w}, z on the floor.
  const Vector3& stand() const noexcept { return stand_; }
  /// Where the hand is when it does not hold the rod (the target's grip point).
  Vector3 free_hand() const noexcept { return grip_point(target_); }
  /// When the giver decided to let go (< 0: not yet) [s].
  double release_time() const noexcept { return release_time_; }
  /// When the receiver's hand closed on the rod (< 0: not yet) [s].
  double grasp_time() const noexcept { return grasp_time_; }
  /// When the person broke off the offer (< 0: not yet) [s].
  double intent_break_time() const noexcept { return break_time_; }
  /// The person withdrew reacting to the robot's hand (withdraw_if_closer_than) [s].
  double withdrew_time() const noexcept { return withdrew_time_; }
  /// The person let go at let_go_time (before any release rule) [s].
  double let_go_time() const noexcept { return let_go_at_; }

  /// The receiver starts with the rod held by the robot; called by the World at setup.
  void set_rest(const Frame& rest) noexcept;

 private:
  void start_move(const Frame& from, const Frame& to, double t, double duration) noexcept;
  Frame move_pose(double t) const noexcept;
  bool move_done(double t) const noexcept { return t >= move_t0_ + move_T_; }
  Vector3 tremor_and_drift(double t) const noexcept;
  void step_giver(double t, double dt, const HumanPerception& in) noexcept;
  void step_receiver(double t, double dt, const HumanPerception& in) noexcept;

  void start_opening(double t) noexcept;

  HumanParams p_;
  RodParams rod_;
  // Body: standing point, facing direction, the shoulder's side, the floor.
  Vector3 stand_ = Vector3::Zero();
  Vector3 facing_ = Vector3::UnitX();
  Vector3 side_ = -Vector3::UnitY();
  double floor_ = -BodyDimensions::floor_below_table;
  double grip_strength_ = 1.0;
  double open_t0_ = -1.0;
  Vector3 grip_;  // grip point in {obj}
  Random rng_;
  HumanPhase phase_ = HumanPhase::waiting;
  bool holds_ = false;
  double weight_share_ = 0.0;
  Frame rest_, base_, target_;
  Frame move_from_, move_to_;
  double move_t0_ = 0.0, move_T_ = 1.0;
  double hold_t0_ = 0.0;
  // Tremor and drift (fixed random directions and phases).
  Vector3 tremor_dir_ = Vector3::UnitZ();
  double tremor_phase_ = 0.0;
  Vector3 drift_phase_ = Vector3::Zero(), drift_rate_ = Vector3::Ones();
  // Giver.
  double condition_since_ = -1.0;
  double release_at_ = -1.0;
  double release_time_ = -1.0;
  double break_time_ = -1.0;
  bool break_done_ = false, reoffer_done_ = false;
  double unloaded_first_ = -1.0;  // the load first dropped to the release share [s]
  double withdrew_time_ = -1.0;
  double let_go_at_ = -1.0;
  // Giver replaying a recorded motion (HumanParams::replay).
  bool replaying_ = false;
  double replay_t0_ = 0.0;
  std::size_t replay_cursor_ = 0;
  // Receiver.
  double still_since_ = -1.0;
  double grasp_start_ = -1.0;
  double grasp_time_ = -1.0;
  Vector3 pull_dir_ = Vector3::UnitX();
  double pull_ = 0.0;
};

}  // namespace baton::sim
