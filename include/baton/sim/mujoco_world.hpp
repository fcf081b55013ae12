#pragma once
// The physics world (docs/physics.md): the handover on MuJoCo 2.2.2. The Panda with inertia,
// joint damping and friction under gravity, driven by a joint-impedance tracking loop with gravity
// compensation and the Panda's torque and torque-rate limits; a two-finger hand holding the rod by
// friction; the rod a free body; the person (the same Human as in the kinematic world) holding it
// through a spring-damper and standing as mocap capsules that collide with the robot.
//
// Built only when MuJoCo is found (BATON_HAVE_MUJOCO). Setup allocates and throws baton::Error;
// step() is noexcept and allocation-free.

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <limits>
#include <memory>
#include <string>

#include "baton/sim/world_backend.hpp"
#include "baton/sim/world_base.hpp"

struct mjModel_;
struct mjData_;

namespace baton::sim {

/// The physics world's own parameters (docs/physics.md, "The joint-level tracking loop").
struct PhysicsParams {
  int substeps = 2;  ///< physics steps per control step (timestep = dt / substeps)
  /// Joint stiffness [N·m/rad] and damping [N·m·s/rad] of the tracking loop: the joint
  /// impedance of the Panda's internal controller that tracks a joint-velocity command (the
  /// default libfranka's examples set, setJointImpedance), damping near critical at the ready
  /// pose (docs/physics.md).
  std::array<double, 7> kp{3000, 3000, 3000, 2500, 2500, 2000, 2000};  ///< stiffness [N·m/rad]
  std::array<double, 7> kd{100, 100, 100, 80, 30, 25, 15};             ///< damping [N·m·s/rad]
  std::array<double, 7> torque_limit{87, 87, 87, 87, 12, 12, 12};      ///< [N·m]
  /// A rate limit on the tracking loop's torque [N·m/s]; none by default. The Panda's 1000 N·m/s
  /// is a condition on a commanded torque (libfranka's torque interface; for a joint motion
  /// command a "recommended" one its trajectory processing fulfils), not a clamp inside its joint
  /// controller: a clamp there lags the stiff loop until it oscillates up (docs/physics.md).
  double torque_rate_limit = std::numeric_limits<double>::infinity();
  double joint_damping = 0.5;    ///< viscous joint damping in the model [N·m·s/rad]
  double joint_friction = 0.2;   ///< Coulomb joint friction (frictionloss) [N·m]
  double joint_armature = 0.05;  ///< reflected rotor inertia [kg·m²]
  /// Each finger's squeeze on the rod in the closed hand [N]: the grasp force the Franka driver
  /// commands (gripper.grasp(…, 20 N, …), src/robot/franka_driver.cpp). 10 N until 2026-12-18,
  /// half of it: heavy rods slid out of the hand as it retracted (docs/physics.md, "Known
  /// failures").
  double finger_force = 20.0;
  double friction = 1.0;           ///< sliding friction coefficient of every contact
  double wrist_stiffness = 3.0;    ///< the person's rotational grip stiffness [N·m/rad]
  double arm_damping_ratio = 0.7;  ///< the person's arm spring-damper, damping ratio
  /// The largest acceleration of the person's target the arm's damper follows [m/s²]: ten times
  /// the peak of a minimum-jerk reach of 0.5 m in 0.8 s (4.5 m/s²); a jump of the target (a
  /// change of mind) acts through the spring only (docs/physics.md, "The person's grip").
  double hand_acceleration = 50.0;
};

/// The MJCF text of the physics world for `scenario`: the robot from `urdf` (its links' inertial
/// elements, the model's collision capsules), the hand, the rod, the person's capsules and the
/// table. Throws baton::Error naming the file.
std::string mujoco_model_xml(const std::filesystem::path& urdf, const model::RobotModel& model,
                             const Scenario& scenario, const PhysicsParams& params = {});

/// The physics world (docs/physics.md): MuJoCo simulates the Panda with its inertias under a
/// joint-impedance tracking loop with gravity compensation and torque/rate limits, a two-finger
/// friction hand, the rod as a free body and the person as spring-damper and mocap capsules.
class MujocoWorld final : public WorldBase {
 public:
  /// Builds the model from `urdf` and the scenario, the robot at scenario.q0 (the Panda's ready
  /// pose if empty). Throws baton::Error (with MuJoCo's message) on bad input.
  MujocoWorld(std::shared_ptr<const model::RobotModel> model, const Scenario& scenario,
              const std::filesystem::path& urdf, const PhysicsParams& params = {});
  ~MujocoWorld() override;
  MujocoWorld(MujocoWorld&&) noexcept;             ///< takes over the other's MuJoCo model and data
  MujocoWorld& operator=(MujocoWorld&&) noexcept;  ///< takes over the other's MuJoCo model and data
  MujocoWorld(const MujocoWorld&) = delete;
  MujocoWorld& operator=(const MujocoWorld&) = delete;

  using WorldBackend::step;
  const Measurements& step(const Eigen::Ref<const Eigen::VectorXd>& qdot,
                           HandCommand hand) noexcept override;
  /// The measured robot (MuJoCo's joint state).
  const Robot& robot() const noexcept override;
  std::string_view name() const noexcept override { return "mujoco"; }
  /// Copies the whole physical state (robot, fingers, rod), the tracking loop's desired state and
  /// last torque, the hand actuator and the wrench sensor of a MujocoWorld with the same model.
  void continue_from(const WorldBackend& previous) override;
  /// True: a MujocoWorld can be restarted (restart()).
  bool restartable() const noexcept override { return true; }
  /// A world built at setup and not stepped yet, started afresh as one built with q0 = `q0` [rad]
  /// and duration = `duration` [s] (WorldBackend::restart): MuJoCo's data reset, the robot, the
  /// rod (in the closed hand for a receiver, at the person's target for a giver), the person's
  /// capsules and the sensors placed and primed as a fresh build does, the random streams kept.
  bool restart(const Eigen::VectorXd& q0, double duration) noexcept override;

  /// The tracking loop's desired joint positions (the integrated command) [rad].
  const Eigen::VectorXd& desired_q() const noexcept;
  /// The last commanded joint torques, without gravity compensation [N·m].
  const Eigen::VectorXd& torque() const noexcept;
  /// The fingers' closure as MuJoCo has it (0 open … 1 closed on nothing).
  double finger_closure() const noexcept;
  const mjModel_* mj_model() const noexcept;  ///< MuJoCo's model (read-only)
  const mjData_* mj_data() const noexcept;    ///< MuJoCo's state after the last step (read-only)

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// A factory of MuJoCo worlds for trials and campaigns (the robot from `urdf`).
WorldFactory mujoco_world_factory(std::filesystem::path urdf, PhysicsParams params = {});

}  // namespace baton::sim
