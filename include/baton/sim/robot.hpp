#pragma once
// The kinematic robot: ideal velocity tracking, q += q̇·dt, with the checks a Panda makes on a
// command stream counted (never thrown), and the poses of its links and collision capsules.

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "baton/model/robot_model.hpp"
#include "baton/sim/geometry.hpp"

namespace baton::sim {

/// Counters of command problems (the limit checks count joint·steps, the others steps).
struct RobotStatus {
  std::uint64_t rejected_commands = 0;        ///< NaN/Inf or wrong size: treated as q̇ = 0
  std::uint64_t velocity_violations = 0;      ///< |q̇| above the velocity limit (applied anyway)
  std::uint64_t acceleration_violations = 0;  ///< |Δq̇/dt| above the limit (from rest at start)
  std::uint64_t jerk_violations = 0;          ///< |Δq̈/dt| above the limit
  std::uint64_t position_violations = 0;      ///< q clamped at a position limit
};

/// The kinematic robot of the simulated world: integrates the commanded joint velocities, checks
/// them against the model's limits (RobotStatus) and keeps the link poses and capsules in {w}.
class Robot {
 public:
  /// `tool_link`: the link whose frame is {tf}; empty: the model's description's tool (which
  /// the model must then have). Allocates.
  Robot(std::shared_ptr<const model::RobotModel> model, const Eigen::VectorXd& q0,
        std::string_view tool_link = {});

  /// At rest at q0 (dim n) with the counters zeroed, as constructed there. Ignored unless q0 has
  /// the model's dimension. noexcept, allocation-free.
  void reset(const Eigen::VectorXd& q0) noexcept;
  /// Integrates q̇ over dt and updates all poses. noexcept, allocation-free.
  void step(const Eigen::Ref<const Eigen::VectorXd>& qdot, double dt) noexcept;

  /// The robot's model.
  const model::RobotModel& model() const noexcept { return *model_; }
  /// Joint positions [rad].
  const Eigen::VectorXd& q() const noexcept { return q_; }
  /// Joint velocities, the last step's applied command [rad/s].
  const Eigen::VectorXd& qdot() const noexcept { return qdot_; }
  /// The last step's joint acceleration (backward difference) [rad/s²].
  const Eigen::VectorXd& qddot() const noexcept { return qddot_; }
  /// Sets the joint velocity and acceleration the limit checks of the next step difference
  /// against (a robot already moving, e.g. continuing from another world) [rad/s, rad/s²].
  /// Ignored unless both have the model's dimension and are finite.
  void set_motion(const Eigen::VectorXd& qdot, const Eigen::VectorXd& qddot) noexcept;
  /// Sets the measured state of a robot simulated elsewhere (a physics world): q, q̇ [rad,
  /// rad/s], q̈ the backward difference over dt [s]; updates the poses and the tool velocity. No
  /// command checks. Ignored unless the sizes match.
  void set_state(const Eigen::Ref<const Eigen::VectorXd>& q,
                 const Eigen::Ref<const Eigen::VectorXd>& qdot, double dt) noexcept;
  /// Index of the tool link in the model.
  int tool_link() const noexcept { return tool_index_; }
  /// {tf} in {w}.
  const Frame& tool() const noexcept { return poses_[static_cast<std::size_t>(tool_index_)]; }
  /// Tool velocity in {w} [m/s] (finite difference of the last step).
  const Vector3& tool_velocity() const noexcept { return tool_velocity_; }
  /// Every link's pose in {w}, indexed like RobotModel::link_index().
  std::span<const Frame> link_poses() const noexcept { return poses_; }
  /// The model's collision capsules posed in {w} (same order as model().collision_capsules()).
  std::span<const WorldCapsule> capsules() const noexcept { return capsules_; }
  /// Index into capsules() → link index.
  int capsule_link(std::size_t i) const noexcept { return capsule_links_[i]; }
  /// The command problems counted so far.
  const RobotStatus& status() const noexcept { return status_; }
  /// Zeroes the counters (a copy continuing in the next stage of a trial).
  void clear_status() noexcept { status_ = RobotStatus{}; }

 private:
  void update_poses() noexcept;

  std::shared_ptr<const model::RobotModel> model_;
  int tool_index_;
  Eigen::VectorXd q_, qdot_, qddot_, lower_, upper_, vmax_, amax_, jmax_;
  std::vector<Frame> poses_;
  std::vector<WorldCapsule> capsules_;
  std::vector<int> capsule_links_;
  Vector3 tool_velocity_ = Vector3::Zero();
  RobotStatus status_;
};

}  // namespace baton::sim
