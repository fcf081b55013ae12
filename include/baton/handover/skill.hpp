#pragma once
// The handover skill: the state machine of docs/conventions.md §4 (paper Fig. 2) over one compiled
// controller whose groups are the phases. It sees only what a real robot driver offers — joint
// positions, the tracked object pose, the wrist wrench, the hand's state — and returns joint
// velocities and a hand command. A driver for a real Panda calls step() at 1 kHz
// (docs/handover.md).
//
//   HandoverSkill skill(panda, parameters);                 // setup: compiles, allocates
//   skill.reset(q0, t0);
//   every cycle (noexcept, no allocation):
//     const SkillOutput& out = skill.step(state);           // out.joint_velocity, out.hand
//     for (const Transition& tr : skill.transitions()) ...  // what happened, when and why

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string_view>
#include <vector>

#include "baton/control/controller.hpp"
#include "baton/handover/hand.hpp"
#include "baton/handover/parameters.hpp"
#include "baton/handover/robot_state.hpp"
#include "baton/model/robot_model.hpp"

namespace baton::handover {

/// The skill's state (the paper's Fig. 2: the phases and transitions of a bidirectional handover).
enum class State : std::uint8_t {
  idle,              ///< waiting for an offer (holding the rest pose)
  reaching,          ///< approaching the offered object (eq. 5–8)
  passing_receive,   ///< in contact, taking the object: impedance (eq. 9–12), hand closing
  retracting_full,   ///< back to the retract configuration with the object
  presenting,        ///< bringing the object to the person
  passing_give,      ///< the person holds it too: impedance, open when they take the load
  retracting_empty,  ///< back to the rest configuration without the object
};
/// Readable name ("idle", "passing (receive)", "retracting (with object)", ...).
std::string_view to_string(State state) noexcept;

/// Why a transition happened.
enum class Reason : std::uint8_t {
  object_entered_workspace,
  object_left_workspace,
  object_lost,
  contact,
  released,
  retracted,
  taken,
  timeout,
  resisted,          ///< the force rose as the retraction started: the person still holds
  object_withdrawn,  ///< in passing, the object went away from the hand
  object_dropped,    ///< the object fell before the hand held it
  missed_grasp,      ///< the hand closed beside the object: open it where it is, reach again
  grasped,           ///< the hand, closing ahead of the contact, closed with the object in the palm
  pushed,            ///< reaching, the hand pushed the object beside the grasp: back off
  backed_off,        ///< backed off a push or a missed grasp: idle, then reach again
};
/// Readable message ("contact force above threshold", "the object fell", ...).
std::string_view to_string(Reason reason) noexcept;

/// One transition of the state machine.
struct Transition {
  double t = 0.0;                   ///< [s]
  State from = State::idle;         ///< the state left
  State to = State::idle;           ///< the state entered
  Reason reason = Reason::contact;  ///< why
};

/// What it commands (the RobotCommand: joint_velocity always within the Panda's limits, and the
/// hand) and why.
struct SkillOutput : RobotCommand {
  State state = State::idle;                             ///< the state after this cycle
  control::Status control_status = control::Status::ok;  ///< the controller's status
  expr::Vector3 contact_force = expr::Vector3::Zero();   ///< filtered, expected wrench removed [N]
  expr::Vector3 contact_moment = expr::Vector3::Zero();  ///< [N·m]
  /// The F_des the passing admittance aims the contact force at this cycle, s·F_des with s the
  /// lift's share (0 outside passing(receive), ramped in once closed, less while probing) [N].
  expr::Vector3 desired_force = expr::Vector3::Zero();
  /// The reach's aim ahead of the tracked object, towards where the person's reach brings it
  /// (TransferPointPredictor::lead()), in {w} [m]: zero without a prediction.
  expr::Vector3 aim_lead = expr::Vector3::Zero();
};

/// The handover skill (§3): the phases as task specifications compiled into one controller, the
/// state machine switching their groups, and the perception (filters, tare, release and drop
/// detection) that drives it. Construction allocates; reset() and step() never allocate or throw.
class HandoverSkill {
 public:
  /// Builds the phase specs (one group each) and compiles them; `robot` must outlive the skill.
  /// `tool_link`: the link whose frame is {tf}; empty: the robot description's tool.
  /// `dt` [s] is the period at which step() is called (the controller's limit box uses it).
  HandoverSkill(const model::RobotModel& robot, const Parameters& parameters,
                std::string_view tool_link = {}, double dt = 1e-3);
  ~HandoverSkill();

  /// Starts in idle at q (at rest) and time t.
  void reset(const Eigen::Ref<const Eigen::VectorXd>& q, double t) noexcept;
  /// One cycle from the robot's measurements (robot_state.hpp; the skill reads the time, q, the
  /// object, the wrench and the hand). Allocation-free; never throws.
  const SkillOutput& step(const RobotState& input) noexcept;

  /// The last step()'s output (default-constructed before the first).
  const SkillOutput& output() const noexcept;
  /// The current state.
  State state() const noexcept;
  /// All transitions since reset (capacity is fixed at construction; see dropped_transitions()).
  std::span<const Transition> transitions() const noexcept;
  /// Transitions since reset beyond the log's capacity (not in transitions()).
  std::size_t dropped_transitions() const noexcept;
  /// Whether the robot believes it holds the object.
  bool holding() const noexcept;
  /// The object's mass [kg]: the estimate once the load has transferred in passing(receive), else
  /// the configured prior.
  double object_mass() const noexcept;
  /// Whether the skill saw the object drop (cleared when it is lifted again).
  bool object_dropped() const noexcept;
  /// The controller of the phase specs.
  const control::Controller& controller() const noexcept;
  /// The parameters it was built with.
  const Parameters& parameters() const noexcept;

  class Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace baton::handover
