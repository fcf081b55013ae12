#include <gtest/gtest.h>

#include <cmath>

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

}  // namespace
}  // namespace baton::task
