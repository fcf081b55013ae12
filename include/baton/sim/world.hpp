#pragma once
// The simulated world for a handover controller (kinematic backend, one WorldBackend). Per step of
// dt = 1 ms the controller sends a joint velocity command and a hand command, and reads joint
// positions, the tracked object pose, the measured wrist wrench and the hand state — as on the real
// robot.
//
// Setup (the constructor) allocates; step() is noexcept and allocation-free and reports problems
// through counters and statuses. Ground truth for recorders and metrics is available per step.

#include <Eigen/Core>
#include <array>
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
#include "baton/sim/world_backend.hpp"
#include "baton/sim/world_base.hpp"
#include "baton/sim/wrench_sensor.hpp"

namespace baton::sim {

/// The kinematic world (docs/sim.md): the robot integrates its commands exactly, the soft hand,
/// the rod and its palm contact, the person, the tracker and the wrench sensor, collisions.
class World final : public WorldBase {
 public:
  /// Sets up the world: the robot at scenario.q0 (the Panda's ready pose if empty), the person
  /// and the rod per the scenario. Shares the model. Throws baton::Error on bad input.
  World(std::shared_ptr<const model::RobotModel> model, const Scenario& scenario);
  /// The same with a copy of `model`.
  World(const model::RobotModel& model, const Scenario& scenario);
  /// Movable (the model is shared, nothing points into the world); not copyable.
  World(World&&) noexcept = default;
  World& operator=(World&&) noexcept = default;  ///< see the move constructor
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  using WorldBackend::step;
  const Measurements& step(const Eigen::Ref<const Eigen::VectorXd>& qdot,
                           HandCommand hand) noexcept override;

  const Robot& robot() const noexcept override { return robot_; }
  std::string_view name() const noexcept override { return "kinematic"; }
  /// The robot keeps its joint velocity and acceleration, so the limit checks of the first step
  /// see no jump, and the wrench sensor its drifted bias and noise stream, so the measured wrench
  /// does not jump back to the initial bias.
  void continue_from(const WorldBackend& previous) override;
  bool restartable() const noexcept override { return true; }
  /// Before its first step: the world as built at q0 with the time limit `duration` [s] (see
  /// WorldBackend::restart).
  bool restart(const Eigen::VectorXd& q0, double duration) noexcept override;
  /// The rod's cylinder axis end points (bottom, top) in {w}.
  void rod_axis(Vector3& bottom, Vector3& top) const noexcept;

 private:
  struct PalmContact {
    bool in_region = false;           // the rod's axis is in front of / at the palm
    Vector3 point = Vector3::Zero();  // closest point of the axis to the {tf} origin, {w}
    Vector3 local = Vector3::Zero();  // the same in {tf}
  };
  PalmContact palm_contact(const Frame& rod) const noexcept;
  void place(bool again) noexcept;
  void resolve_rod() noexcept;
  void compute_wrench() noexcept;
  void detect_collisions() noexcept;
  // The rod pushed out of the hand's capsule, and of the fingers, on the side it was on at the
  // step before (its origin then: previous, in {w}).
  void hand_side_contact(Frame& rod, const Vector3& previous) noexcept;
  void finger_contact(Frame& rod, const Vector3& previous) noexcept;

  Robot robot_;
  // Currently in contact, per pair: (capsule, body part), (rod kind, capsule), capsule (table),
  // self pair.
  std::vector<char> touching_person_, touching_rod_, touching_table_, touching_self_;
  std::vector<std::pair<int, int>> self_pairs_;  // non-adjacent capsule pairs
  std::vector<char> on_table_;                   // capsules of the links standing on the table
  // Per capsule: 1 the fingers' envelope's first (checked as the two fingers), 2 its others
  // (not checked), 0 a link's. None is checked against the rod.
  std::vector<char> fingers_;
  double finger_x_ = 0.0;            // the fingers' line in {tf} [m] (fingers.hpp)
  std::vector<Vector3> cap_centre_;  // per step: the capsules' bounding spheres
  std::vector<double> cap_bound_;
  int hand_link_ = -1;
  int hand_capsule_ = -1;
  // Rod state.
  Frame rod_;
  Frame rod_in_tool_;  // while the robot holds it
  bool robot_holds_ = false;
  Vector3 rod_velocity_ = Vector3::Zero();
  Vector3 palm_force_ = Vector3::Zero();  // hand contact force the robot exerts on the rod
  Vector3 palm_point_ = Vector3::Zero();
};

}  // namespace baton::sim
