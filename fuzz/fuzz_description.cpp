// Robot descriptions (YAML): model::RobotDescription::parse against the shipped Panda; a
// description it accepts must give a kinematic world that constructs and steps with finite
// joint positions.
#include <memory>
#include <utility>

#include "baton/model/robot_model.hpp"
#include "baton/sim/world.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const baton::model::RobotModel panda = baton::model::RobotModel::panda(BATON_MODELS_DIR);
  const std::string_view yaml = baton::fuzz::text(data, size);
  baton::fuzz::expect_only_errors([&] {
    baton::model::RobotDescription description =
        baton::model::RobotDescription::parse(yaml, panda, "fuzz.yaml");
    auto model = std::make_shared<baton::model::RobotModel>(panda);
    model->set_description(std::move(description));
    baton::sim::Scenario scenario;
    scenario.human.start_time = 100.0;
    baton::sim::World world(std::shared_ptr<const baton::model::RobotModel>(model), scenario);
    const Eigen::VectorXd still = Eigen::VectorXd::Zero(model->num_joints());
    for (int k = 0; k < 3; ++k)
      world.step(still, baton::handover::HandCommand::open);
    if (!world.measurements().q.allFinite()) std::abort();
  });
  return 0;
}
