#pragma once
// What the runner (runner.hpp) talks to: a robot driver (state in, command out) and an object-pose
// source (the tracker's stream). docs/realtime.md.
//
// Setup calls (start, stop) may allocate and throw baton::Error; the per-cycle calls (read,
// write) are noexcept, allocation-free and lock-free, and report through their status.
// Units and frames are those of baton/handover/robot_state.hpp: SI, {w} = the robot's base.

#include <cstdint>
#include <string_view>

#include "baton/handover/robot_state.hpp"

namespace baton::robot {

using handover::ObjectPose;
using handover::RobotCommand;
using handover::RobotState;

/// What a driver's per-cycle call reports.
enum class DriverStatus : std::uint8_t {
  ok,            ///< a new state was read / the command was sent
  no_new_state,  ///< read: nothing new since the last call (the state is left as it was)
  finished,      ///< the robot (or the simulation) has ended: no more cycles
  error,         ///< the driver failed: error() says why
};
/// "ok", "no_new_state", "finished", "error".
std::string_view to_string(DriverStatus status) noexcept;

/// A robot as the runner sees it (docs/realtime.md).
class RobotDriver {
 public:
  virtual ~RobotDriver() = default;
  /// Setup: connects and fills `state` with the first state (its sizes stay fixed from here on).
  /// Throws baton::Error.
  virtual void start(RobotState& state) = 0;
  /// The latest state: time [s], q [rad], q̇ [rad/s], the wrench the robot exerts in {w}, the
  /// hand. Fills `object` only if the driver carries the tracker itself (the sim driver); with
  /// an ObjectPoseSource the runner fills it.
  virtual DriverStatus read(RobotState& state) noexcept = 0;
  /// The command for this cycle: joint velocities [rad/s] (within the robot's limits: the runner
  /// and the skill guarantee it) and the hand command.
  virtual DriverStatus write(const RobotCommand& command) noexcept = 0;
  /// The joint velocity [rad/s] and acceleration [rad/s²] the robot commanded itself in the
  /// cycle before the state last read (a Panda's dq_d, ddq_d): the runner's last command as the
  /// robot applied it, or the robot's own extrapolation when that command did not come in time.
  /// False (nothing written) if the driver does not know them; the runner then takes its own
  /// last command for the robot's.
  virtual bool commanded(Eigen::Ref<Eigen::VectorXd> /*velocity*/,
                         Eigen::Ref<Eigen::VectorXd> /*acceleration*/) const noexcept {
    return false;
  }
  /// Whether the robot's state stream paces the cycles (the UDP bridge, libfranka): the runner
  /// then calls wait_for_state() instead of sleeping until the next deadline.
  virtual bool paces() const noexcept { return false; }
  /// Returns when a new state is there or after `timeout` [s] (paces() only).
  virtual void wait_for_state(double /*timeout*/) noexcept {}
  /// After the last cycle (setup): disconnects. May be called more than once.
  virtual void stop() noexcept {}
  /// Why the last call failed (a static string; empty if none).
  virtual std::string_view error() const noexcept { return {}; }
  /// "sim", "udp", "franka", ...
  virtual std::string_view name() const noexcept = 0;

 protected:
  RobotDriver() = default;                               ///< for the drivers
  RobotDriver(const RobotDriver&) = default;             ///< for the drivers
  RobotDriver& operator=(const RobotDriver&) = default;  ///< for the drivers
};

/// What an object-pose source's read reports.
enum class SourceStatus : std::uint8_t {
  fresh,    ///< a message arrived since the last call (valid or not): `pose` holds it
  no_news,  ///< nothing since the last call (`pose` untouched)
  error,    ///< the source failed
};

/// The tracked object as its own stream: {obj} in {w} (already transformed into the robot's base
/// frame), its validity (false while the tracker does not see it) and capture stamp [s, the
/// robot's clock].
class ObjectPoseSource {
 public:
  virtual ~ObjectPoseSource() = default;
  /// Setup (may throw baton::Error).
  virtual void start() {}
  /// Per cycle: the newest message into `pose` (noexcept, allocation-free).
  virtual SourceStatus read(ObjectPose& pose) noexcept = 0;

 protected:
  ObjectPoseSource() = default;                                    ///< for the sources
  ObjectPoseSource(const ObjectPoseSource&) = default;             ///< for the sources
  ObjectPoseSource& operator=(const ObjectPoseSource&) = default;  ///< for the sources
};

}  // namespace baton::robot
