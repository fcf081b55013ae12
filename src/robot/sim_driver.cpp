#include "baton/robot/sim_driver.hpp"

#include <utility>

namespace baton::robot {

SimDriver::SimDriver(const model::RobotModel& model, sim::TrialSpec spec,
                     const handover::Parameters& parameters, sim::WorldFactory world)
    : trial_(model, std::move(spec), parameters, std::move(world)) {}

void SimDriver::start(RobotState& state) {
  state = trial_.robot_state();
  finished_ = trial_.done();
}

DriverStatus SimDriver::read(RobotState& state) noexcept {
  if (finished_) return DriverStatus::finished;
  state = trial_.robot_state();
  return DriverStatus::ok;
}

DriverStatus SimDriver::write(const RobotCommand& command) noexcept {
  if (finished_) return DriverStatus::finished;
  if (!trial_.apply(command)) finished_ = true;
  return DriverStatus::ok;
}

}  // namespace baton::robot
