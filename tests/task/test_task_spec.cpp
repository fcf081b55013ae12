#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <memory>

#include "baton/error.hpp"
#include "baton/task/task_spec.hpp"
#include "support/expect_error.hpp"

namespace baton::task {
namespace {

const std::filesystem::path kModels = std::filesystem::path(BATON_SOURCE_DIR) / "models";

using test::error_of;

class TaskSpecTest : public ::testing::Test {
 protected:
  model::RobotModel panda = model::RobotModel::panda(kModels);
  TaskSpec spec{panda};
  expr::FrameExpr tool = panda.pose("panda_grasp_centre");
};

TEST_F(TaskSpecTest, RowsAreNamedPerComponent) {
  spec.add_group("reach");
  spec.add_target("position", expr::origin(tool) - expr::input_vector("goal"),
                  {.gain = 2, .weight = 1, .hard = false, .group = "reach"});
  spec.add_target("rotation", expr::log(expr::rotation(tool)), {.gain = 2}, {true, true, false});
  spec.add_bounds("height", expr::z(expr::origin(tool)), 0.1, kUnbounded, {.hard = true});
  ASSERT_EQ(spec.rows().size(), 6u);
  EXPECT_EQ(spec.rows()[0].name, "position.x");
  EXPECT_EQ(spec.rows()[2].name, "position.z");
  EXPECT_EQ(spec.rows()[3].name, "rotation.x");
  EXPECT_EQ(spec.rows()[4].name, "rotation.y");
  EXPECT_EQ(spec.rows()[5].name, "height");
  EXPECT_EQ(spec.constraints()[0].group, 0);
  EXPECT_EQ(spec.constraints()[1].group, -1);
  EXPECT_EQ(spec.constraints()[1].num_rows, 2);
  EXPECT_EQ(spec.constraint_index("height"), 2);
  EXPECT_EQ(spec.group_index("reach"), 0);
}

TEST_F(TaskSpecTest, MeasurementRows) {
  const expr::VectorExpr force = expr::input_vector("force");
  spec.add_measurement("force", expr::origin(tool), 0.01 * force, {.gain = 1.5});
  spec.add_measurement("moment", expr::rotation(tool), 0.3 * expr::input_vector("moment"),
                       {.gain = 1});
  ASSERT_EQ(spec.rows().size(), 6u);
  EXPECT_EQ(spec.rows()[0].form, RowForm::measurement);
  EXPECT_TRUE(std::holds_alternative<AngularComponent>(spec.rows()[4].expression));
  EXPECT_EQ(std::get<AngularComponent>(spec.rows()[5].expression).axis, 2);
}

TEST_F(TaskSpecTest, ErrorsNameTheConstraint) {
  const expr::ScalarExpr e = expr::z(expr::origin(tool));
  EXPECT_NE(error_of([&] { spec.add_target("a", e, {.gain = -1}); }).find("constraint 'a': gain"),
            std::string::npos);
  EXPECT_NE(
      error_of([&] { spec.add_target("b", e, {.weight = 0}); }).find("constraint 'b': weight"),
      std::string::npos);
  EXPECT_NE(error_of([&] { spec.add_target("c", e, {}, std::nan("")); }).find("'c': target"),
            std::string::npos);
  EXPECT_NE(
      error_of([&] { spec.add_target("d", e, {.group = "none"}); }).find("unknown group 'none'"),
      std::string::npos);
  EXPECT_NE(error_of([&] { spec.add_bounds("e", e, 1.0, 0.0, {}); }).find("'e': bounds"),
            std::string::npos);
  spec.add_target("f", e, {});
  EXPECT_NE(error_of([&] { spec.add_target("f", e, {}); }).find("'f' is defined twice"),
            std::string::npos);
  // An expression of a variable the controller does not solve for.
  const expr::ScalarExpr stranger = expr::variable("stranger", expr::VariableKind::joint);
  const std::string unknown = error_of([&] { spec.add_target("g", e + stranger, {}); });
  EXPECT_NE(unknown.find("constraint row 'g'"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("stranger"), std::string::npos) << unknown;
  // Mismatched dimensions.
  EXPECT_NE(error_of([&] {
              spec.add_joint_box("box", Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(7));
            }).find("joint box 'box': bounds need 7 entries"),
            std::string::npos);
  EXPECT_NE(error_of([&] { spec.add_feature("phi", -1.0); }).find("feature 'phi': weight"),
            std::string::npos);
  EXPECT_NE(error_of([&] { spec.add_monitor("m", e, std::nan("")); }).find("monitor 'm'"),
            std::string::npos);
}

TEST_F(TaskSpecTest, FeaturesAreColumns) {
  const expr::ScalarExpr phi = spec.add_feature("phi", 0.5);
  spec.add_target("spin", expr::z(expr::origin(tool)) + phi, {});
  ASSERT_EQ(spec.features().size(), 1u);
  EXPECT_EQ(spec.features()[0].name, "phi");
  EXPECT_DOUBLE_EQ(spec.features()[0].weight, 0.5);
}

// Magnitudes that cannot be meant are refused at setup with the range and the constraint named
// (weights of 1e308 would make the QP overflow), and the refused constraint is not added.
TEST_F(TaskSpecTest, GainsWeightsAndValuesOutsideTheirRangesAreRefused) {
  const expr::ScalarExpr e = expr::z(expr::origin(tool));
  const auto expect_refused = [&](const std::function<void()>& add, const std::string& what) {
    const std::size_t constraints = spec.constraints().size(), rows = spec.rows().size();
    const std::string message = error_of(add);
    EXPECT_NE(message.find(what), std::string::npos) << message;
    EXPECT_EQ(spec.constraints().size(), constraints) << message;
    EXPECT_EQ(spec.rows().size(), rows) << message;
  };
  expect_refused([&] { spec.add_target("w", e, {.weight = 1e308}); },
                 "constraint 'w': weight must be in (0, 1e+09] (got 1e+308)");
  expect_refused([&] { spec.add_target("k", e, {.gain = 1e200}); },
                 "constraint 'k': gain must be in [0, 10000] 1/s (got 1e+200)");
  expect_refused([&] { spec.add_target("t", e, {}, 1e300); }, "constraint 't': target must be");
  expect_refused([&] { spec.add_bounds("b", e, -1e300, 0.0, {}); },
                 "constraint 'b': lower bound must be ±inf or finite");
  expect_refused([&] { spec.add_measurement("m", e, expr::input_scalar("f"), {.gain = 1e5}); },
                 "constraint 'm': gain");
  expect_refused([&] { spec.add_target("v", expr::origin(tool), {.weight = -1}); },
                 "constraint 'v': weight");
  EXPECT_NE(error_of([&] { spec.add_feature("phi", 1e10); }).find("feature 'phi': weight"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              spec.add_feature("phi", 1.0, -1e300);
            }).find("feature 'phi': lower velocity bound"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              spec.add_joint_box("box", Eigen::VectorXd::Constant(7, -1e300),
                                 Eigen::VectorXd::Zero(7));
            }).find("joint box 'box', joint 0: lower bound"),
            std::string::npos);
  EXPECT_NE(error_of([&] { spec.add_monitor("mon", e, 1e300); }).find("monitor 'mon': threshold"),
            std::string::npos);
  // The edges of the ranges are accepted.
  spec.add_target("edge", e, {.gain = kMaxGain, .weight = kMaxWeight}, kMaxValue);
  spec.add_bounds("edge_bounds", e, -kMaxValue, kUnbounded, {});
  EXPECT_EQ(spec.constraints().size(), 2u);
}

// A failed add_* leaves the spec unchanged (strong guarantee): a retry under the same name works.
TEST_F(TaskSpecTest, AFailedAddLeavesTheSpecUnchanged) {
  const expr::VectorExpr p = expr::origin(tool);
  const expr::ScalarExpr stranger = expr::variable("stranger", expr::VariableKind::joint);
  spec.add_target("first", expr::z(p), {});
  const auto unchanged = [&] {
    EXPECT_EQ(spec.constraints().size(), 1u);
    EXPECT_EQ(spec.rows().size(), 1u);
  };
  EXPECT_THROW(spec.add_target("a", expr::z(p) + stranger, {}), Error);
  unchanged();
  EXPECT_THROW(spec.add_target("a", p + expr::vector(stranger, stranger, stranger), {}), Error);
  unchanged();
  EXPECT_THROW(spec.add_bounds("a", stranger, 0.0, 1.0, {}), Error);
  unchanged();
  EXPECT_THROW(spec.add_measurement("a", stranger, expr::input_scalar("f"), {}), Error);
  unchanged();
  EXPECT_THROW(spec.add_measurement("a", p + expr::vector(stranger, stranger, stranger),
                                    expr::input_vector("f3"), {}),
               Error);
  unchanged();
  // The retry: the name is free and the rows point at the right constraint.
  spec.add_target("a", p, {});
  ASSERT_EQ(spec.constraints().size(), 2u);
  ASSERT_EQ(spec.rows().size(), 4u);
  EXPECT_EQ(spec.constraints()[1].first_row, 1);
  EXPECT_EQ(spec.constraints()[1].num_rows, 3);
  EXPECT_EQ(spec.rows()[3].constraint, 1);
  EXPECT_EQ(spec.rows()[3].name, "a.z");
}

// The spec shares its robot model: it outlives the caller's copy, copies of the spec share it, and
// expressions of the caller's model fit the spec built from a copy of it.
TEST(TaskSpecModel, SharesItsRobotModel) {
  std::unique_ptr<TaskSpec> copy;
  std::weak_ptr<const model::RobotModel> weak;
  {
    auto robot = std::make_shared<const model::RobotModel>(model::RobotModel::panda(kModels));
    weak = robot;
    TaskSpec spec(robot);
    spec.add_target("height", expr::z(expr::origin(robot->pose("panda_grasp_centre"))), {}, 0.4);
    copy = std::make_unique<TaskSpec>(spec);
  }
  ASSERT_FALSE(weak.expired());
  EXPECT_EQ(copy->robot().num_joints(), 7);
  EXPECT_EQ(copy->shared_robot().get(), weak.lock().get());
  copy.reset();
  EXPECT_TRUE(weak.expired());
  EXPECT_THROW(TaskSpec(std::shared_ptr<const model::RobotModel>()), Error);

  const model::RobotModel panda = model::RobotModel::panda(kModels);
  TaskSpec from_reference(panda);  // a copy of the model, the same joint variables
  EXPECT_NE(&from_reference.robot(), &panda);
  EXPECT_NO_THROW(from_reference.add_target(
      "x", expr::x(expr::origin(panda.pose("panda_grasp_centre"))), {}, 0.3));
}

// A guard is checked like a row: its threshold in range, its expression of the spec's columns.
TEST_F(TaskSpecTest, GuardsAreChecked) {
  const expr::ScalarExpr z = expr::z(expr::origin(tool));
  ConstraintOptions bad_threshold;
  bad_threshold.guard = z;
  bad_threshold.guard_threshold = 1e12;
  EXPECT_NE(error_of([&] {
              spec.add_bounds("b", z, 0.1, kUnbounded, bad_threshold);
            }).find("guard threshold"),
            std::string::npos);
  ConstraintOptions foreign;
  foreign.guard = expr::variable("elsewhere", expr::VariableKind::joint);
  EXPECT_NE(error_of([&] { spec.add_bounds("b", z, 0.1, kUnbounded, foreign); }).find("(guard)"),
            std::string::npos);
  EXPECT_TRUE(spec.constraints().empty());
  ConstraintOptions ok;
  ok.guard = z - 0.1;
  ok.guard_threshold = 0.05;
  spec.add_bounds("b", z, 0.1, kUnbounded, ok);
  EXPECT_EQ(spec.rows().size(), 1u);
}

}  // namespace
}  // namespace baton::task
