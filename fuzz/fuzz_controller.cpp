// Controller::update on fuzzed specs and inputs: a Panda spec whose gains, weights, bounds and
// hard/soft flags come from the input (a position target, a height bound, an orientation
// target), then cycles with fuzzed joint positions, times and goals. Setup may refuse the spec
// with baton::Error; every cycle must return (no hang) with a finite command within the joint
// velocity limits, whatever the status.
#include <fuzzer/FuzzedDataProvider.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "baton/control/controller.hpp"
#include "baton/model/robot_model.hpp"
#include "fuzz_support.hpp"

namespace {

const baton::model::RobotModel& panda() {
  static const baton::model::RobotModel robot = baton::model::RobotModel::panda(BATON_MODELS_DIR);
  return robot;
}

// Any double, including huge, tiny, negative, NaN and Inf ones.
double value(FuzzedDataProvider& in) {
  switch (in.ConsumeIntegralInRange(0, 3)) {
    case 0:
      return in.ConsumeFloatingPointInRange(-10.0, 10.0);
    case 1:
      return in.ConsumeFloatingPoint<double>();
    case 2:
      return in.ConsumeProbability<double>();
    default: {
      const double special[] = {0.0, -0.0, 1e-300, 1e300, -1e308, NAN, INFINITY, -INFINITY};
      return special[in.ConsumeIntegralInRange(0, 7)];
    }
  }
}

baton::task::ConstraintOptions options(FuzzedDataProvider& in) {
  baton::task::ConstraintOptions o;
  o.gain = value(in);
  o.weight = value(in);
  o.hard = in.ConsumeBool();
  return o;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace e = baton::expr;
  FuzzedDataProvider in(data, size);
  const baton::model::RobotModel& robot = panda();
  baton::fuzz::expect_only_errors([&] {
    baton::task::TaskSpec spec(robot);
    const e::FrameExpr tool = robot.pose(baton::model::kPandaToolLink);
    const auto goal = e::input_vector("goal");
    spec.add_target("position", e::origin(tool) - goal, options(in));
    if (in.ConsumeBool()) {
      const double a = value(in), b = value(in);
      spec.add_bounds("height", e::z(e::origin(tool)), a, b, options(in));
    }
    if (in.ConsumeBool()) {
      const auto up = e::input_vector("up");
      spec.add_target("upright", e::rotation(tool) * e::constant(e::Vector3::UnitZ()) - up,
                      options(in));
    }
    baton::control::Controller controller(spec);
    const auto goal_in = controller.input_vector("goal");
    controller.reset();
    const Eigen::VectorXd limits = robot.velocity_limits();
    Eigen::VectorXd q = baton::model::panda_ready_configuration();
    for (int cycle = 0; cycle < 8 && in.remaining_bytes() > 0; ++cycle) {
      if (in.ConsumeBool()) q[in.ConsumeIntegralInRange(0, 6)] = value(in);
      controller.set_input(goal_in, e::Vector3(value(in), value(in), value(in)));
      const double t = in.ConsumeBool() ? value(in) : 1e-3 * cycle;
      controller.update(q, t);
      const Eigen::VectorXd& command = controller.command();
      for (int j = 0; j < command.size(); ++j) {
        if (!std::isfinite(command[j]) || std::abs(command[j]) > limits[j] * (1 + 1e-9)) {
          std::fprintf(
              stderr, "cycle %d: joint %d command %g (limit %g), status %s\n", cycle, j, command[j],
              limits[j],
              std::string(baton::control::to_string(controller.diagnostics().status)).c_str());
          std::abort();
        }
      }
      if (std::isfinite(q[0])) q += 1e-3 * command;
    }
  });
  return 0;
}
