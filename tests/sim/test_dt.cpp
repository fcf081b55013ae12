// The scenario's dt is the control period end to end: the whole demo handover (both
// directions) at dt = 0.5, 1, 2 and 4 ms, with the world checking every command as a Panda does at
// that period, has no limit violation. Before the skill passed dt to its controller, 2 ms gave
// position violations and 0.5 ms thousands of acceleration and jerk violations.

#include <gtest/gtest.h>

#include <filesystem>

#include "baton/error.hpp"
#include "baton/handover/parameters.hpp"
#include "baton/model/robot_model.hpp"
#include "baton/sim/trial.hpp"

namespace baton::sim {
namespace {

const std::filesystem::path kModels = std::filesystem::path(BATON_SOURCE_DIR) / "models";

TEST(Dt, TheDemoHandoverHasNoLimitViolationAtAnyDt) {
  const model::RobotModel panda = model::RobotModel::panda(kModels);
  handover::Parameters params;
  params.robot_to_human = true;
  for (const double dt : {5e-4, 1e-3, 2e-3, 4e-3}) {
    TrialSpec spec = load_trial(kModels / "scenarios" / "demo_fig7.yaml");
    for (Scenario& stage : spec.stages)
      stage.dt = dt;
    Trial trial(panda, spec, params);
    std::uint64_t refused = 0;  // cycles the controller refused (bad input or numerical failure)
    while (trial.step()) {
      const control::Status status = trial.output().control_status;
      if (status == control::Status::invalid_input || status == control::Status::numerical_failure)
        ++refused;
    }
    const TrialSummary& s = trial.finish();
    EXPECT_EQ(refused, 0u) << "dt = " << dt;
    const Violations& v = s.violations;
    EXPECT_EQ(v.total(), 0u) << "dt = " << dt << ": position " << v.position << ", velocity "
                             << v.velocity << ", acceleration " << v.acceleration << ", jerk "
                             << v.jerk << ", rejected " << v.rejected;
    EXPECT_GT(s.cycles, static_cast<std::uint64_t>(1.0 / dt)) << dt;  // it really ran
  }
}

// A trial runs at one dt: stages with different ones are refused at setup.
TEST(Dt, StagesWithDifferentDtAreRefused) {
  const model::RobotModel panda = model::RobotModel::panda(kModels);
  handover::Parameters params;
  params.robot_to_human = true;
  TrialSpec spec = load_trial(kModels / "scenarios" / "demo_fig7.yaml");
  Scenario receiver = spec.stages.front();
  receiver.human = HumanParams{};
  receiver.human.role = HumanRole::receiver;
  receiver.dt = 2e-3;
  spec.stages.push_back(receiver);
  EXPECT_THROW(run_trial(panda, spec, params), Error);
}

}  // namespace
}  // namespace baton::sim
