#pragma once
// The `franka` driver (docs/realtime.md, "Franka"): libfranka's joint-velocity control loop and
// the Franka Hand behind RobotDriver. Built only where find_package(Franka) finds libfranka (the
// library baton_robot_franka); NOT compiled or run in baton's CI or development machine (libfranka
// is not in Debian) — see docs/realtime.md for what has and has not run.
//
// libfranka's Robot::control runs its 1 kHz callback on its own thread; the callback takes the
// command baton wrote for its cycle from a lock-free ring (franka::CommandStream: one cycle of
// latency — a command answers the state of the cycle before —, and a cycle without one carries the
// motion on at constant acceleration; the callback never waits for baton), and pushes the robot's
// state with what it commanded into another. read() pops the newest state, write() pushes the
// command tagged with its cycle; commanded() reports the callback's command, so the runner
// re-bases after a cycle baton missed. The conversions and the command stream are
// franka_conversion.hpp's (tested without libfranka). The gripper's blocking calls run on a third
// thread.

#include <memory>
#include <string>

#include "baton/robot/driver.hpp"

namespace baton::robot {

/// A Franka Panda through libfranka.
class FrankaDriver final : public RobotDriver {
 public:
  /// Connects to the robot and the hand at `robot_ip` (setup; throws baton::Error).
  explicit FrankaDriver(const std::string& robot_ip);
  ~FrankaDriver() override;  ///< stops the control loop

  void start(RobotState& state) override;
  DriverStatus read(RobotState& state) noexcept override;
  DriverStatus write(const RobotCommand& command) noexcept override;
  void stop() noexcept override;
  /// What the callback commanded in the cycle of the state last read (StateFields::dq_c, ddq_c).
  bool commanded(Eigen::Ref<Eigen::VectorXd> velocity,
                 Eigen::Ref<Eigen::VectorXd> acceleration) const noexcept override;
  bool paces() const noexcept override { return true; }
  void wait_for_state(double timeout) noexcept override;
  std::string_view error() const noexcept override;
  std::string_view name() const noexcept override { return "franka"; }

  class Impl;  ///< the libfranka objects and threads

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace baton::robot
