#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "baton/error.hpp"
#include "baton/expr/plan.hpp"
#include "baton/model/robot_model.hpp"
#include "support/allocation_counter.hpp"

namespace baton::model {
namespace {

using expr::Frame;
using expr::Vector3;

const std::filesystem::path kModels = std::filesystem::path(BATON_SOURCE_DIR) / "models";

Eigen::VectorXd ready_pose() {
  Eigen::VectorXd q(7);
  const double pi = std::numbers::pi;
  q << 0, -pi / 4, 0, -3 * pi / 4, 0, pi / 2, pi / 4;
  return q;
}

Eigen::VectorXd random_configuration(const RobotModel& model, std::mt19937& rng) {
  Eigen::VectorXd q(model.num_joints());
  for (int i = 0; i < model.num_joints(); ++i) {
    const auto& l = model.joints()[static_cast<std::size_t>(i)].limits;
    const double lo = std::isfinite(l.lower) ? l.lower : -std::numbers::pi;
    const double hi = std::isfinite(l.upper) ? l.upper : std::numbers::pi;
    q[i] = std::uniform_real_distribution<double>(lo, hi)(rng);
  }
  return q;
}

TEST(Panda, JointsAndLimitsMatchTheDatasheet) {
  const RobotModel panda = RobotModel::panda(kModels);
  EXPECT_EQ(panda.name(), "panda");
  EXPECT_EQ(panda.base_link(), "panda_link0");
  ASSERT_EQ(panda.num_joints(), 7);
  const double upper[7] = {2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973};
  const double lower[7] = {-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973};
  const double velocity[7] = {2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61};
  const double acceleration[7] = {15, 7.5, 10, 12.5, 15, 20, 20};
  const double jerk[7] = {7500, 3750, 5000, 6250, 7500, 10000, 10000};
  for (int i = 0; i < 7; ++i) {
    const Joint& j = panda.joints()[static_cast<std::size_t>(i)];
    EXPECT_EQ(j.name, "panda_joint" + std::to_string(i + 1));
    EXPECT_EQ(j.index, i);
    EXPECT_DOUBLE_EQ(j.limits.upper, upper[i]);
    EXPECT_DOUBLE_EQ(j.limits.lower, lower[i]);
    EXPECT_DOUBLE_EQ(j.limits.velocity, velocity[i]);
    EXPECT_DOUBLE_EQ(j.limits.acceleration, acceleration[i]);
    EXPECT_DOUBLE_EQ(j.limits.jerk, jerk[i]);
  }
  EXPECT_DOUBLE_EQ(panda.jerk_limits()[1], 3750.0);
  EXPECT_TRUE(panda.has_link("panda_grasp_centre"));
  EXPECT_EQ(panda.collision_capsules().size(), 10u);
}

TEST(Panda, ChainToTheToolRunsFromTheBase) {
  const RobotModel robot = RobotModel::panda(kModels);
  const std::vector<int> chain = robot.chain_to(kPandaToolLink);
  std::vector<std::string> names;
  for (const int l : chain)
    names.push_back(robot.link_name(l));
  const std::vector<std::string> expected = {"panda_link0",
                                             "panda_link1",
                                             "panda_link2",
                                             "panda_link3",
                                             "panda_link4",
                                             "panda_link5",
                                             "panda_link6",
                                             "panda_link7",
                                             "panda_link8",
                                             "panda_hand",
                                             std::string(kPandaToolLink)};
  EXPECT_EQ(names, expected);
  EXPECT_EQ(robot.link_parent(0), -1);
  for (std::size_t i = 1; i < chain.size(); ++i)
    EXPECT_EQ(robot.link_parent(chain[i]), chain[i - 1]);
  EXPECT_THROW((void)robot.chain_to("no_such_link"), Error);
}

TEST(Panda, FlangeAtTheReadyPose) {
  const RobotModel panda = RobotModel::panda(kModels);
  const Frame flange = panda.link_pose("panda_link8", ready_pose());
  EXPECT_NEAR(flange.p.x(), 0.3069, 1e-4);
  EXPECT_NEAR(flange.p.y(), 0.0, 1e-4);
  EXPECT_NEAR(flange.p.z(), 0.5903, 1e-4);
  // At the ready pose the flange points down.
  EXPECT_NEAR(flange.R.col(2).z(), -1.0, 1e-9);
}

TEST(Panda, GraspCentreAxesFollowTheHand) {
  const RobotModel panda = RobotModel::panda(kModels);
  const Eigen::VectorXd q = ready_pose();
  const Frame hand = panda.link_pose("panda_hand", q);
  const Frame tf = panda.link_pose("panda_grasp_centre", q);
  EXPECT_NEAR((tf.p - (hand.p + 0.1034 * hand.R.col(2))).norm(), 0.0, 1e-12);
  EXPECT_NEAR((tf.R.col(0) - hand.R.col(2)).norm(), 0.0, 1e-12);  // approach
  EXPECT_NEAR((tf.R.col(1) - hand.R.col(1)).norm(), 0.0, 1e-12);  // closing direction
  EXPECT_NEAR((tf.R.col(2) + hand.R.col(0)).norm(), 0.0, 1e-12);  // rod axis
}

// The pose expression of every link agrees with the numeric forward kinematics, and its Jacobian
// with central finite differences of it.
TEST(Panda, PoseExpressionsMatchForwardKinematics) {
  const RobotModel panda = RobotModel::panda(kModels);
  expr::PlanBuilder builder(panda.joint_variables());
  std::vector<expr::Output<Frame>> outputs;
  for (int i = 0; i < panda.num_links(); ++i)
    outputs.push_back(builder.add(panda.pose(panda.link_name(i))));
  expr::Plan plan = builder.compile();

  std::mt19937 rng(7);
  std::vector<Frame> poses(static_cast<std::size_t>(panda.num_links()));
  std::vector<Frame> plus(poses.size()), minus(poses.size());
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::VectorXd q = random_configuration(panda, rng);
    plan.set_variables(q);
    plan.evaluate();
    panda.forward_kinematics(q, poses);
    for (std::size_t k = 0; k < poses.size(); ++k) {
      const Frame& value = plan.value(outputs[k]);
      ASSERT_LT((value.p - poses[k].p).norm(), 1e-12);
      ASSERT_LT((value.R - poses[k].R).norm(), 1e-12);
    }
    const double h = 1e-6;
    for (int j = 0; j < 7; ++j) {
      Eigen::VectorXd qp = q, qm = q;
      qp[j] += h;
      qm[j] -= h;
      panda.forward_kinematics(qp, plus);
      panda.forward_kinematics(qm, minus);
      for (std::size_t k = 0; k < poses.size(); ++k) {
        const auto jac = plan.jacobian(outputs[k]);
        const Vector3 v = (plus[k].p - minus[k].p) / (2 * h);
        const expr::Matrix3 dR = (plus[k].R - minus[k].R) / (2 * h) * poses[k].R.transpose();
        const Vector3 w(dR(2, 1) - dR(1, 2), dR(0, 2) - dR(2, 0), dR(1, 0) - dR(0, 1));
        ASSERT_LT((jac.col(j).head<3>() - v).norm(), 1e-6 * std::max(1.0, v.norm()));
        ASSERT_LT((jac.col(j).tail<3>() - 0.5 * w).norm(), 1e-6 * std::max(1.0, w.norm()));
      }
    }
  }
}

TEST(Panda, ForwardKinematicsDoesNotAllocate) {
  const RobotModel panda = RobotModel::panda(kModels);
  std::vector<Frame> poses(static_cast<std::size_t>(panda.num_links()));
  const Eigen::VectorXd q = ready_pose();
  testing::AllocationCounter counter;
  panda.forward_kinematics(q, poses);
  EXPECT_EQ(counter.count(), 0u);
}

constexpr const char* kTree = R"(<?xml version="1.0"?>
<robot name="tree">
  <link name="base"/><link name="torso"/><link name="left"/><link name="right"/><link name="slider"/>
  <link name="left_tool"/>
  <joint name="a_torso" type="continuous"><parent link="base"/><child link="torso"/>
    <origin xyz="0 0 0.5"/><axis xyz="0 0 1"/><limit velocity="1.0" effort="1"/></joint>
  <joint name="b_left" type="revolute"><parent link="torso"/><child link="left"/>
    <origin xyz="0 0.2 0" rpy="0.3 0 0"/><axis xyz="1 0 0"/><limit lower="-1" upper="1" velocity="2" effort="1"/></joint>
  <joint name="c_right" type="revolute"><parent link="torso"/><child link="right"/>
    <origin xyz="0 -0.2 0"/><axis xyz="0 1 1"/><limit lower="-1" upper="1" velocity="2" effort="1"/></joint>
  <joint name="d_slider" type="prismatic"><parent link="right"/><child link="slider"/>
    <origin xyz="0.1 0 0"/><axis xyz="1 0 0"/><limit lower="0" upper="0.3" velocity="0.5" effort="1"/></joint>
  <joint name="e_tool" type="fixed"><parent link="left"/><child link="left_tool"/><origin xyz="0 0.1 0"/></joint>
</robot>)";

constexpr const char* kTreeLimits = R"(joints:
  a_torso: {acceleration: 1, jerk: 10}
  b_left: {acceleration: 2, jerk: 20}
  c_right: {acceleration: 3, jerk: 30}
  d_slider: {acceleration: 4, jerk: 40}
)";

TEST(Tree, BranchesPrismaticAndContinuousJoints) {
  const RobotModel tree = RobotModel::from_strings(kTree, kTreeLimits);
  ASSERT_EQ(tree.num_joints(), 4);
  EXPECT_EQ(tree.joints()[0].name, "a_torso");
  EXPECT_EQ(tree.joints()[3].name, "d_slider");
  EXPECT_EQ(tree.joints()[0].type, JointType::continuous);
  EXPECT_TRUE(std::isinf(tree.joints()[0].limits.upper));
  EXPECT_EQ(tree.joints()[3].type, JointType::prismatic);
  EXPECT_NEAR(tree.joints()[2].axis.norm(), 1.0, 1e-15);

  Eigen::VectorXd q(4);
  q << std::numbers::pi / 2, 0.0, 0.0, 0.25;
  const Frame slider = tree.link_pose("slider", q);
  // Torso turned 90° about z: the right arm's x axis points along world y.
  EXPECT_NEAR((slider.p - Vector3(0.2, 0.35, 0.5)).norm(), 0.0, 1e-12);

  // The pose of a link relative to another, as an expression.
  expr::PlanBuilder builder(tree.joint_variables());
  const auto rel = builder.add(tree.relative_pose("left_tool", "slider"));
  expr::Plan plan = builder.compile();
  plan.set_variables(q);
  plan.evaluate();
  const Frame left_tool = tree.link_pose("left_tool", q);
  const Vector3 expected = slider.R.transpose() * (left_tool.p - slider.p);
  EXPECT_NEAR((plan.value(rel).p - expected).norm(), 0.0, 1e-12);
}

TEST(Tree, TipSelectsTheChainAndLocksTheRest) {
  const RobotModel arm =
      RobotModel::from_strings(kTree,
                               "joints:\n  a_torso: {acceleration: 1, jerk: 10}\n"
                               "  b_left: {acceleration: 2, jerk: 20}\n",
                               LoadOptions{.base = "base", .tip = "left_tool"});
  ASSERT_EQ(arm.num_joints(), 2);
  EXPECT_EQ(arm.joints()[1].name, "b_left");
  EXPECT_TRUE(arm.has_link("slider"));  // still there, with its joints locked at zero
  Eigen::VectorXd q = Eigen::VectorXd::Zero(2);
  EXPECT_NEAR((arm.link_pose("slider", q).p - Vector3(0.1, -0.2, 0.5)).norm(), 0.0, 1e-12);
}

TEST(Tree, BaseBelowTheRoot) {
  const RobotModel sub = RobotModel::from_strings(
      kTree,
      "joints:\n  d_slider: {acceleration: 4, jerk: 40}\n  c_right: {acceleration: 3, jerk: 30}\n",
      LoadOptions{.base = "torso", .tip = "slider"});
  EXPECT_EQ(sub.base_link(), "torso");
  EXPECT_EQ(sub.num_joints(), 2);
  EXPECT_FALSE(sub.has_link("base"));
}

}  // namespace
}  // namespace baton::model
