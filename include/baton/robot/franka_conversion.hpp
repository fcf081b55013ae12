#pragma once
// The conversions between libfranka's types and baton's robot state and command (docs/realtime.md,
// "Franka"), on plain arrays so they build and are tested without libfranka; the adapter
// (franka_driver.cpp, built only where find_package(Franka) finds libfranka) is a thin shell that
// copies franka::RobotState's fields into these calls. noexcept, allocation-free.

#include <array>

#include "baton/handover/robot_state.hpp"

namespace baton::robot::franka {

/// The fields of franka::RobotState baton reads.
struct StateFields {
  double time = 0.0;           ///< franka::RobotState::time.toSec() [s]
  std::array<double, 7> q{};   ///< RobotState::q [rad]
  std::array<double, 7> dq{};  ///< RobotState::dq [rad/s]
  /// RobotState::O_F_ext_hat_K: the external wrench on the robot, in the base frame {O} = {w},
  /// about the stiffness frame K (set K to baton's {tf}, the grasp centre: Robot::setK) [N, N·m].
  std::array<double, 6> O_F_ext_hat_K{};
};

/// The gripper as the adapter's gripper thread reports it.
struct GripperFields {
  bool commanded_close = false;  ///< the last command the thread executes or executed
  bool busy = false;             ///< a move/grasp is running
  bool is_grasped = false;       ///< franka::GripperState::is_grasped
  double width = 0.0;            ///< franka::GripperState::width [m]
  double max_width = 0.08;       ///< franka::GripperState::max_width [m]
};

/// Fills `state` (q and qdot already sized 7): the wrench the robot exerts = −O_F_ext_hat_K.
void to_robot_state(const StateFields& in, handover::RobotState& state) noexcept;
/// The hand's state from the gripper's: closing/opening while busy, closed when grasped or the
/// close finished, open when the open finished.
handover::HandState hand_state(const GripperFields& gripper) noexcept;
/// The closure 0 … 1 from the width.
double hand_closure(const GripperFields& gripper) noexcept;
/// franka::JointVelocities' array from the command (0 for a missing or non-finite entry: the
/// runner never sends one).
std::array<double, 7> joint_velocities(const handover::RobotCommand& command) noexcept;

}  // namespace baton::robot::franka
