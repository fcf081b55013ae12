#pragma once
// The `sim` driver (docs/realtime.md): a simulated trial (baton::sim::Trial, the kinematic or the
// MuJoCo world, its stages and metrics) behind the RobotDriver interface, so the runner's whole
// real-time path — threads, pacing by the clock, watchdogs, logging — runs without a robot. Lives
// in the adapter library baton_robot_sim (robot + sim): baton_robot does not depend on the
// simulator.
//
// The runner steps the trial's own skill (skill()); read() is the world's measurements in trial
// time, write() one world step of dt with the command. Per cycle noexcept and allocation-free, the
// switch to the receiver stage included, in either world (sim::Trial builds that stage's world at
// setup and restarts it at the switch, WorldBackend::restart).

#include <memory>

#include "baton/handover/parameters.hpp"
#include "baton/model/robot_model.hpp"
#include "baton/robot/driver.hpp"
#include "baton/sim/trial.hpp"

namespace baton::robot {

/// A simulated trial as a robot.
class SimDriver final : public RobotDriver {
 public:
  /// Builds the trial (setup; throws baton::Error on bad input).
  SimDriver(const model::RobotModel& model, sim::TrialSpec spec,
            const handover::Parameters& parameters, sim::WorldFactory world = {});

  void start(RobotState& state) override;
  DriverStatus read(RobotState& state) noexcept override;
  DriverStatus write(const RobotCommand& command) noexcept override;
  std::string_view name() const noexcept override { return "sim"; }

  /// The skill the runner steps (the trial's).
  handover::HandoverSkill& skill() noexcept { return trial_.skill(); }
  /// The trial.
  sim::Trial& trial() noexcept { return trial_; }
  /// The trial's summary (after the run; setup, allocates).
  const sim::TrialSummary& finish() { return trial_.finish(); }

 private:
  sim::Trial trial_;
  bool finished_ = false;
};

}  // namespace baton::robot
