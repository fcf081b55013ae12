#pragma once
// The simulated person, giver or receiver (DESIGN.md §5, defaults §5.1). The person's arm is a
// spring (stiffness K_h) pulling the hand towards a target that moves with minimum-jerk profiles,
// with tremor and slow drift while holding. The person is quasi-static (no mass): the World
// resolves where the rod is from who holds it, and reports back what the person feels.

#include <cstddef>
#include <cstdint>

#include "baton/sim/geometry.hpp"
#include "baton/sim/random.hpp"
#include "baton/sim/scenario.hpp"

namespace baton::sim {

enum class HumanPhase {
  waiting,      ///< before the reach (or after an intent break, until the re-offer)
  reaching,     ///< giver: bringing the rod to the offer pose; receiver: empty hand to the rod
  holding,      ///< giver: holding the rod at the offer pose (tremor, drift)
  releasing,    ///< giver: decided to let go, within the reaction delay
  breaking,     ///< giver: intent break, withdrawing with the rod
  grasping,     ///< receiver: hand at the rod, closing the fingers
  pulling,      ///< receiver: holding the rod with the robot, pulling with increasing force
  withdrawing,  ///< going back to the start pose (giver: empty; receiver: with the rod)
  done,         ///< at rest after withdrawing
};

const char* to_string(HumanPhase phase) noexcept;

/// What the person perceives at the start of a step (the World's previous state).
struct HumanPerception {
  Frame rod;  ///< the rod's {obj} in {w}
  Vector3 rod_velocity = Vector3::Zero();
  bool robot_holds = false;  ///< the robot's hand holds the rod
  double load = 0.0;         ///< vertical force the person exerts on the rod [N] (up > 0)
};

class Human {
 public:
  Human(const HumanParams& params, const RodParams& rod, std::uint64_t seed) noexcept;

  /// Advances the person to time t [s] (one step of dt).
  void step(double t, double dt, const HumanPerception& in) noexcept;

  HumanPhase phase() const noexcept { return phase_; }
  /// The person holds the rod.
  bool holds() const noexcept { return holds_; }
  /// The arm's target for the rod's {obj} frame in {w} (also the empty hand's, as if it held a
  /// rod), including tremor and drift.
  const Frame& target() const noexcept { return target_; }
  /// The person's grip point on a rod whose {obj} is `rod` (in {w}).
  Vector3 grip_point(const Frame& rod) const noexcept { return rod.p + rod.R * grip_; }
  /// Share of the rod's weight the person supports while holding (0..1).
  double weight_share() const noexcept { return weight_share_; }
  /// Force the person exerts on the rod whose {obj} is `rod`, in {w} [N], with rod mass m.
  Vector3 force_on_rod(const Frame& rod, double mass) const noexcept;
  /// The person's hand/forearm capsule in {w} given where the hand is.
  WorldCapsule capsule(const Vector3& hand) const noexcept;
  /// Where the hand is when it does not hold the rod (the target's grip point).
  Vector3 free_hand() const noexcept { return grip_point(target_); }
  /// Times of events (< 0: not yet) [s].
  double release_time() const noexcept { return release_time_; }
  double grasp_time() const noexcept { return grasp_time_; }
  double intent_break_time() const noexcept { return break_time_; }

  /// The receiver starts with the rod held by the robot; called by the World at setup.
  void set_rest(const Frame& rest) noexcept;

 private:
  void start_move(const Frame& from, const Frame& to, double t, double duration) noexcept;
  Frame move_pose(double t) const noexcept;
  bool move_done(double t) const noexcept { return t >= move_t0_ + move_T_; }
  Vector3 tremor_and_drift(double t) const noexcept;
  void step_giver(double t, double dt, const HumanPerception& in) noexcept;
  void step_receiver(double t, double dt, const HumanPerception& in) noexcept;

  HumanParams p_;
  RodParams rod_;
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
