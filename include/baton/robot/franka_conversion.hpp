#pragma once
// The conversions between libfranka's types and baton's robot state and command (docs/realtime.md,
// "Franka"), on plain arrays so they build and are tested without libfranka; the adapter
// (franka_driver.cpp, built only where find_package(Franka) finds libfranka) is a thin shell that
// copies franka::RobotState's fields into these calls. noexcept, allocation-free.

#include <array>
#include <cstdint>

#include "baton/handover/robot_state.hpp"

namespace baton::robot::franka {

/// The fields of franka::RobotState baton reads, and what the callback commanded.
struct StateFields {
  std::uint64_t cycle = 0;     ///< the callback's cycle (1, 2, ...)
  double time = 0.0;           ///< franka::RobotState::time.toSec() [s]
  std::array<double, 7> q{};   ///< RobotState::q [rad]
  std::array<double, 7> dq{};  ///< RobotState::dq [rad/s]
  /// RobotState::O_F_ext_hat_K: the external wrench on the robot, in the base frame {O} = {w},
  /// about the stiffness frame K (set K to baton's {tf}, the grasp centre: Robot::setK) [N, N·m].
  std::array<double, 6> O_F_ext_hat_K{};
  /// The joint velocity [rad/s] and acceleration [rad/s²] the callback commanded in this cycle
  /// (CommandStream: baton's command for it, or the motion carried on when none came in time):
  /// RobotDriver::commanded.
  std::array<double, 7> dq_c{};
  std::array<double, 7> ddq_c{};  ///< see dq_c
};

/// A command from baton's write() to the callback: for the callback's cycle `cycle` (the one after
/// the state it answers: one cycle of latency, the callback never waits for baton).
struct CycleCommand {
  std::uint64_t cycle = 0;       ///< the callback cycle it is for
  std::array<double, 7> qdot{};  ///< [rad/s]
  bool final = false;            ///< the last command: the callback ends the motion
};

/// The callback's side of the command stream (tested without libfranka): each cycle applies the
/// command baton wrote for it; one that comes after its cycle is dropped (late); a cycle without
/// one carries the motion on at constant acceleration (as the Panda's FCI does on a lost command:
/// no jump, the runner re-bases on it through StateFields::dq_c/ddq_c). noexcept, allocation-free.
class CommandStream {
 public:
  /// The control period dt [s] (libfranka's 1 ms).
  explicit CommandStream(double dt) noexcept : dt_(dt) {}
  /// A command received (any order; the newest for a cycle wins).
  void offer(const CycleCommand& command) noexcept;
  /// The velocity for cycle `cycle` (cycles counted up by one per call).
  const std::array<double, 7>& next(std::uint64_t cycle) noexcept;
  /// The last next()'s velocity [rad/s] and its backward difference [rad/s²].
  const std::array<double, 7>& velocity() const noexcept { return v_; }
  const std::array<double, 7>& acceleration() const noexcept { return a_; }  ///< see velocity()
  /// Whether the last next() applied the final command.
  bool finished() const noexcept { return finished_; }
  std::uint64_t missed() const noexcept { return missed_; }  ///< cycles without a command
  std::uint64_t late() const noexcept { return late_; }      ///< commands after their cycle

 private:
  static constexpr std::size_t kSlots = 16;  // commands ahead of their cycle
  double dt_;
  std::array<CycleCommand, kSlots> slots_{};
  std::array<bool, kSlots> used_{};
  std::array<double, 7> v_{}, a_{};
  std::uint64_t cycle_ = 0;  // the last next()'s
  bool started_ = false;     // a command of baton's was applied
  bool finished_ = false;
  std::uint64_t missed_ = 0, late_ = 0;
};

/// The gripper as the adapter's gripper thread reports it.
struct GripperFields {
  /// The last command the hand thread executes or executed (hold: a running move or grasp
  /// stopped, the fingers where they stopped).
  handover::HandCommand commanded = handover::HandCommand::open;
  bool busy = false;        ///< a move/grasp is running
  bool is_grasped = false;  ///< franka::GripperState::is_grasped
  double width = 0.0;       ///< franka::GripperState::width [m]
  double max_width = 0.08;  ///< franka::GripperState::max_width [m]
};

/// Fills `state` (q and qdot already sized 7): the wrench the robot exerts = −O_F_ext_hat_K.
void to_robot_state(const StateFields& in, handover::RobotState& state) noexcept;
/// The hand's state from the gripper's: closing/opening while busy, closed when grasped or the
/// close finished, open when the open finished; held, stopped (closed when it holds a grasp,
/// open at the open width).
handover::HandState hand_state(const GripperFields& gripper) noexcept;
/// The closure 0 … 1 from the width.
double hand_closure(const GripperFields& gripper) noexcept;
/// franka::JointVelocities' array from the command (0 for a missing or non-finite entry: the
/// runner never sends one).
std::array<double, 7> joint_velocities(const handover::RobotCommand& command) noexcept;

}  // namespace baton::robot::franka
