#pragma once
// The seam between a trial and the world it runs in (docs/physics.md): what the controller sends
// (Command), what it measures (Measurements), and the ground truth the judge reads (Truth,
// WorldStatus, collisions). Two worlds implement it: the kinematic World (world.hpp) and the
// MuJoCo world (mujoco_world.hpp, built when MuJoCo is found). A Trial steps a WorldBackend and
// never asks which one runs.
//
// Setup (a world's constructor, continue_from) allocates and throws baton::Error; step() is
// noexcept and allocation-free and reports problems through the status.

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string_view>

#include "baton/handover/robot_state.hpp"
#include "baton/model/robot_model.hpp"
#include "baton/sim/collision.hpp"
#include "baton/sim/geometry.hpp"
#include "baton/sim/human.hpp"
#include "baton/sim/robot.hpp"
#include "baton/sim/scenario.hpp"
#include "baton/sim/soft_hand.hpp"
#include "baton/sim/tracker.hpp"
#include "baton/sim/wrench_sensor.hpp"

namespace baton::sim {

/// The controller's command for one step and what it measures after a step: the one robot
/// state/command type set of baton/handover/robot_state.hpp, shared by the skill, the worlds and
/// the robot layer's drivers. A world fills every field of the state: time, q, q̇ (the robot's
/// joint velocities), the tracked object, the wrist wrench (its bias fixed in {tf}, the model
/// error and noise included; not filtered), the hand and its closure.
using Command = handover::RobotCommand;
using Measurements = handover::RobotState;  ///< see Command

/// Who supports the rod.
enum class RodHolder {
  human,  ///< the person alone
  robot,  ///< the robot's hand alone
  both,   ///< the person and the robot
  none    ///< nobody: falling or lying on the table
};
/// "human", "robot", "both" or "none".
std::string_view to_string(RodHolder holder) noexcept;

/// Ground truth after a step.
struct Truth {
  Frame object;                         ///< true {obj} in {w}
  Frame tool;                           ///< true {tf} in {w}
  Wrench wrench;                        ///< true wrench the robot exerts (no bias, no noise)
  RodHolder holder = RodHolder::human;  ///< who supports the rod
  double hand_object_distance = 0.0;    ///< |p_tf − p_obj| [m]
  double axis_distance = 0.0;  ///< distance from the {tf} origin to the rod's axis segment [m]
  double axis_angle = 0.0;     ///< angle between the rod axis and z_tf, folded to [0, π/2] [rad]
  /// Force exchanged between robot and person through the rod, beyond the weight: the palm
  /// contact force while only the person holds, the person's spring force while both hold [N].
  double contact_force = 0.0;
  Vector3 human_force = Vector3::Zero();  ///< force the person exerts on the rod {w} [N]
  double human_load = 0.0;                ///< its vertical component [N]
  Vector3 human_hand = Vector3::Zero();   ///< the person's hand centre {w}
  /// Where the person's arm wants their grip point less where it is (Human::target()'s grip
  /// point − the held rod's), in {w} [m]; zero while they do not hold the rod. How far the
  /// robot has moved the person's hand from where they hold it: the spring of their arm pulls
  /// back with stiffness × this.
  Vector3 human_offset = Vector3::Zero();
  /// Distance between the person's body capsules and the closest robot capsule [m]: exact up to
  /// 10 cm, beyond that a lower bound (bounding spheres).
  double human_robot_distance = 0.0;
  /// The same for the person's hand and forearm only [m].
  double hand_robot_distance = 0.0;
  HumanPhase human_phase = HumanPhase::waiting;  ///< what the person is doing
  double human_grip = 0.0;   ///< the person's grip (1 holding … 0 open; 0 when not holding)
  bool rod_falling = false;  ///< nobody holds the rod and it has not landed
  bool rod_dropped = false;  ///< the rod fell and lies on the table
};

/// The world's limits on what a handover may do (docs/conventions.md §6).
struct WorldLimits {
  static constexpr double contact_force = 20.0;       ///< [N] (the Panda's default reflex)
  static constexpr double contact_force_time = 0.05;  ///< ... sustained longer than this [s]
  /// The robot's hand "reached" the rod: its axis in front of the palm, this close to {tf} [m].
  static constexpr double reach_distance = 0.05;
};

/// Outcome flags and counters of the trial so far.
struct WorldStatus {
  std::uint64_t steps = 0;   ///< steps taken
  bool time_up = false;      ///< time ≥ scenario duration
  bool failed = false;       ///< a collision happened (trial-ending)
  bool rod_dropped = false;  ///< the rod landed on the table
  double drop_time = -1.0;   ///< ... at this time [s]
  /// The person let go with the robot not holding the rod (the rod falls) [s] (< 0: never) ...
  double let_go_time = -1.0;
  /// ... and the robot's hand had not reached it then (WorldLimits::reach_distance).
  bool let_go_unreached = false;
  double force_limit_time = -1.0;   ///< the true contact force exceeded the limit (WorldLimits) [s]
  double force_limit_peak = 0.0;    ///< the largest contact force until then [N]
  double withdrew_time = -1.0;      ///< the person withdrew reacting to the robot [s]
  double diverged_time = -1.0;      ///< the physics diverged (NaN, runaway) [s]; trial-ending
  std::uint64_t grasps = 0;         ///< hand closings that captured the rod
  std::uint64_t failed_grasps = 0;  ///< hand closings that missed it
  double grasp_time = -1.0;         ///< first successful grasp [s]
  double robot_release_time = -1.0;  ///< robot let go of the rod [s]
  std::uint64_t events_dropped = 0;  ///< collision events beyond the capacity
  RobotStatus robot;                 ///< the robot's command problems
};

/// A simulated world a Trial steps: the kinematic World or the MuJoCo world. Setup allocates
/// and throws baton::Error; step() and the accessors are noexcept and allocation-free.
class WorldBackend {
 public:
  virtual ~WorldBackend() = default;  ///< a world is owned through a pointer to its backend

  /// One step of dt: applies the command, moves the person and the rod, resolves forces,
  /// detects collisions, updates the sensors. noexcept, allocation-free.
  virtual const Measurements& step(const Eigen::Ref<const Eigen::VectorXd>& qdot,
                                   HandCommand hand) noexcept = 0;
  /// The same with a Command.
  const Measurements& step(const Command& command) noexcept {
    return step(command.joint_velocity, command.hand);
  }

  /// What the controller measured after the last step.
  virtual const Measurements& measurements() const noexcept = 0;
  /// The ground truth after the last step (what the judge reads).
  virtual const Truth& truth() const noexcept = 0;
  /// Outcome flags and counters so far.
  virtual const WorldStatus& status() const noexcept = 0;
  /// Collision events so far (each ends the trial).
  virtual std::span<const CollisionEvent> collisions() const noexcept = 0;
  /// The world's time [s].
  double time() const noexcept { return measurements().time; }
  /// The step [s] (the scenario's dt).
  double dt() const noexcept { return scenario().dt; }
  /// The scenario the world was set up from.
  virtual const Scenario& scenario() const noexcept = 0;
  /// The robot's model.
  virtual const model::RobotModel& model() const noexcept = 0;
  /// The robot as measured: joint positions and velocities, link and capsule poses, the tool's
  /// velocity.
  virtual const Robot& robot() const noexcept = 0;
  /// The person (one model in every world).
  virtual const Human& human() const noexcept = 0;
  /// "kinematic" or "mujoco".
  virtual std::string_view name() const noexcept = 0;
  /// Continues from `previous` (a trial's next stage; setup): the robot keeps its motion and the
  /// wrench sensor its drifted bias. Throws baton::Error if `previous` is another kind of world.
  virtual void continue_from(const WorldBackend& previous) = 0;
  /// Whether restart() can start this world afresh (a trial then builds its later stages' worlds
  /// at setup, so that its stage switch does not allocate). False unless the backend says so.
  virtual bool restartable() const noexcept { return false; }
  /// A world built at setup and not stepped yet, started afresh as if it had been built with
  /// its scenario's q0 = `q0` [rad] and duration = `duration` [s]: the same state, the same random
  /// streams. noexcept, allocation-free. False (nothing changed) if the backend cannot, the world
  /// has stepped, or q0 is not of the scenario's q0 size and finite.
  virtual bool restart(const Eigen::VectorXd& /*q0*/, double /*duration*/) noexcept {
    return false;
  }

 protected:
  WorldBackend() = default;                                ///< for the worlds
  WorldBackend(const WorldBackend&) = default;             ///< for the worlds
  WorldBackend(WorldBackend&&) = default;                  ///< for the worlds
  WorldBackend& operator=(const WorldBackend&) = default;  ///< for the worlds
  WorldBackend& operator=(WorldBackend&&) = default;       ///< for the worlds
};

/// Builds a trial stage's world (setup; throws baton::Error).
using WorldFactory = std::function<std::unique_ptr<WorldBackend>(
    std::shared_ptr<const model::RobotModel> model, const Scenario& scenario)>;

/// The kinematic world's factory (the default of trials and campaigns).
WorldFactory kinematic_world_factory();

}  // namespace baton::sim
