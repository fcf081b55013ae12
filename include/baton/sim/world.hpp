#pragma once
// The simulated world for a handover controller (kinematic backend). Per step of dt = 1 ms the
// controller sends a joint velocity command and a hand command, and reads joint positions, the
// tracked object pose, the measured wrist wrench and the hand state — as on the real robot.
//
// Setup (the constructor) allocates; step() is noexcept and allocation-free and reports problems
// through counters and statuses. Ground truth for recorders and metrics is available per step.

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <string_view>
#include <utility>
#include <vector>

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

/// The controller's command for one step.
struct Command {
  Eigen::VectorXd qdot;  ///< joint velocities [rad/s], dim q
  HandCommand hand = HandCommand::open;
};

/// What the controller measures after a step.
struct Measurements {
  double time = 0.0;   ///< [s]
  Eigen::VectorXd q;   ///< measured joint positions [rad], dim q
  TrackedPose object;  ///< tracked {obj} in {w}, with validity and capture time
  /// The wrench the robot exerts on its environment at the wrist (the negative of the external
  /// wrench on the robot, like −O_F_ext_hat_K on a Panda), in {w}; the moment is about the {tf}
  /// origin. Includes the hand's and the held rod's weight and inertial force, contact and the
  /// person's pull, plus a bias fixed in {tf} (it turns with the hand), the model error and noise;
  /// not filtered.
  Wrench wrench;
  HandState hand = HandState::open;
  double hand_closure = 0.0;  ///< 0 open … 1 closed
};

/// Who supports the rod.
enum class RodHolder { human, robot, both, none };
std::string_view to_string(RodHolder holder) noexcept;

/// Ground truth after a step.
struct Truth {
  Frame object;   ///< true {obj} in {w}
  Frame tool;     ///< true {tf} in {w}
  Wrench wrench;  ///< true wrench the robot exerts (no bias, no noise)
  RodHolder holder = RodHolder::human;
  double hand_object_distance = 0.0;  ///< |p_tf − p_obj| [m]
  double axis_distance = 0.0;  ///< distance from the {tf} origin to the rod's axis segment [m]
  double axis_angle = 0.0;     ///< angle between the rod axis and z_tf, folded to [0, π/2] [rad]
  /// Force exchanged between robot and person through the rod, beyond the weight: the palm
  /// contact force while only the person holds, the person's spring force while both hold [N].
  double contact_force = 0.0;
  Vector3 human_force = Vector3::Zero();  ///< force the person exerts on the rod {w} [N]
  double human_load = 0.0;                ///< its vertical component [N]
  Vector3 human_hand = Vector3::Zero();   ///< the person's hand centre {w}
  /// Distance between the person's body capsules and the closest robot capsule [m]: exact up to
  /// 5 cm, beyond that a lower bound (bounding spheres).
  double human_robot_distance = 0.0;
  /// The same for the person's hand and forearm only [m].
  double hand_robot_distance = 0.0;
  HumanPhase human_phase = HumanPhase::waiting;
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
  std::uint64_t steps = 0;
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
  std::uint64_t grasps = 0;         ///< hand closings that captured the rod
  std::uint64_t failed_grasps = 0;  ///< hand closings that missed it
  double grasp_time = -1.0;         ///< first successful grasp [s]
  double robot_release_time = -1.0;  ///< robot let go of the rod [s]
  std::uint64_t events_dropped = 0;  ///< collision events beyond the capacity
  RobotStatus robot;
};

class World {
 public:
  /// Sets up the world: the robot at scenario.q0 (the Panda's ready pose if empty), the person
  /// and the rod per the scenario. Keeps a copy of the model. Throws baton::Error on bad input.
  World(const model::RobotModel& model, const Scenario& scenario);
  /// Not copyable or movable (the robot refers to the world's copy of the model); hold worlds
  /// by std::unique_ptr to keep several.
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  /// One step of dt: applies the command, moves the person and the rod, resolves forces,
  /// detects collisions, updates the sensors. noexcept, allocation-free.
  const Measurements& step(const Eigen::Ref<const Eigen::VectorXd>& qdot,
                           HandCommand hand) noexcept;
  const Measurements& step(const Command& command) noexcept {
    return step(command.qdot, command.hand);
  }

  const Measurements& measurements() const noexcept { return meas_; }
  const Truth& truth() const noexcept { return truth_; }
  const WorldStatus& status() const noexcept { return status_; }
  std::span<const CollisionEvent> collisions() const noexcept {
    return {events_.data(), event_count_};
  }
  double time() const noexcept { return meas_.time; }
  double dt() const noexcept { return scenario_.dt; }
  const Scenario& scenario() const noexcept { return scenario_; }
  const model::RobotModel& model() const noexcept { return model_; }
  const Robot& robot() const noexcept { return robot_; }
  /// Continues from `previous` (a trial's next stage, setup): the robot keeps its joint velocity
  /// and acceleration, so the limit checks of the first step see no jump, and the wrench sensor
  /// its drifted bias and noise stream, so the measured wrench does not jump back to the initial
  /// bias.
  void continue_from(const World& previous) noexcept {
    robot_.set_motion(previous.robot_.qdot(), previous.robot_.qddot());
    wrench_ = previous.wrench_;
    hand_motion_ = previous.hand_motion_;
  }
  const Human& human() const noexcept { return human_; }
  const SoftHand& hand() const noexcept { return hand_; }
  const Tracker& tracker() const noexcept { return tracker_; }
  const WrenchSensor& wrench_sensor() const noexcept { return wrench_; }
  /// The hand's motion the wrench includes (backward differences of {tf}).
  const HandMotion& hand_motion() const noexcept { return hand_motion_.motion(); }
  /// The rod's cylinder axis end points (bottom, top) in {w}.
  void rod_axis(Vector3& bottom, Vector3& top) const noexcept;
  /// The person's body capsules in {w} (BodyPart order).
  const Body& human_body() const noexcept { return body_; }

 private:
  struct PalmContact {
    bool in_region = false;           // the rod's axis is in front of / at the palm
    Vector3 point = Vector3::Zero();  // closest point of the axis to the {tf} origin, {w}
    Vector3 local = Vector3::Zero();  // the same in {tf}
  };
  PalmContact palm_contact(const Frame& rod) const noexcept;
  void resolve_rod() noexcept;
  void compute_wrench() noexcept;
  bool rod_occluded() const noexcept;  // a robot capsule blocks the tracker's line of sight
  void detect_collisions() noexcept;
  void fill_truth() noexcept;
  void record(CollisionKind kind, int capsule, std::string_view other, double depth) noexcept;
  void hand_side_contact(Frame& rod) noexcept;
  void check_limits() noexcept;

  model::RobotModel model_;
  Scenario scenario_;
  Robot robot_;
  SoftHand hand_;
  Human human_;
  Tracker tracker_;
  WrenchSensor wrench_;
  HandMotionEstimator hand_motion_;
  Measurements meas_;
  Truth truth_;
  WorldStatus status_;
  std::vector<CollisionEvent> events_;
  std::size_t event_count_ = 0;
  // Currently in contact, per pair: (capsule, body part), (rod kind, capsule), capsule (table),
  // self pair.
  std::vector<char> touching_person_, touching_rod_, touching_table_, touching_self_;
  std::vector<std::pair<int, int>> self_pairs_;  // non-adjacent capsule pairs
  std::vector<char> on_table_;                   // capsules of the links standing on the table
  std::vector<Vector3> cap_centre_;              // per step: the capsules' bounding spheres
  std::vector<double> cap_bound_;
  Body body_{};
  int hand_link_ = -1;
  int hand_capsule_ = -1;
  double force_over_since_ = -1.0;
  // Rod state.
  Frame rod_;
  Frame rod_in_tool_;  // while the robot holds it
  bool robot_holds_ = false;
  Vector3 rod_velocity_ = Vector3::Zero();
  Vector3 palm_force_ = Vector3::Zero();  // hand contact force the robot exerts on the rod
  Vector3 palm_point_ = Vector3::Zero();
  bool human_held_ = false;  // the person held the rod after the previous step
};

}  // namespace baton::sim
