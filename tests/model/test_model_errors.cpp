// Every kind of bad URDF or limits file fails with a message that names the file and the problem.
#include <gtest/gtest.h>

#include <fstream>

#include "baton/error.hpp"
#include "baton/model/robot_model.hpp"
#include "support/expect_error.hpp"

namespace baton::model {
namespace {

using test::expect_error;

const std::filesystem::path kModels = std::filesystem::path(BATON_SOURCE_DIR) / "models";

constexpr const char* kLimits = "joints:\n  j1: {acceleration: 10, jerk: 100}\n";

std::string one_joint(const std::string& joint_body, const std::string& type = "revolute") {
  return R"(<robot name="r"><link name="a"/><link name="b"/><joint name="j1" type=")" + type +
         R"("><parent link="a"/><child link="b"/>)" + joint_body + "</joint></robot>";
}

TEST(UrdfErrors, NotXml) {
  expect_error([] { RobotModel::from_strings("<robot name='r'><link", kLimits, {}, "bad.urdf"); },
               {"bad.urdf", "not a valid URDF"});
}

TEST(UrdfErrors, NoRobotElement) {
  expect_error([] { RobotModel::from_strings("<model/>", kLimits, {}, "x.urdf"); },
               {"x.urdf", "robot"});
}

TEST(UrdfErrors, RevoluteWithoutLimits) {
  expect_error(
      [] { RobotModel::from_strings(one_joint(R"(<axis xyz="0 0 1"/>)"), kLimits, {}, "r.urdf"); },
      {"r.urdf", "j1"});
}

TEST(UrdfErrors, LowerAboveUpper) {
  expect_error(
      [] {
        RobotModel::from_strings(
            one_joint(
                R"(<axis xyz="0 0 1"/><limit lower="1" upper="-1" velocity="1" effort="1"/>)"),
            kLimits, {}, "r.urdf");
      },
      {"r.urdf", "joint 'j1'", "lower < upper"});
}

TEST(UrdfErrors, ZeroVelocityLimit) {
  expect_error(
      [] {
        RobotModel::from_strings(
            one_joint(
                R"(<axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="0" effort="1"/>)"),
            kLimits, {}, "r.urdf");
      },
      {"joint 'j1'", "velocity limit"});
}

TEST(UrdfErrors, ZeroAxis) {
  expect_error(
      [] {
        RobotModel::from_strings(
            one_joint(
                R"(<axis xyz="0 0 0"/><limit lower="-1" upper="1" velocity="1" effort="1"/>)"),
            kLimits, {}, "r.urdf");
      },
      {"joint 'j1'", "axis"});
}

TEST(UrdfErrors, UnsupportedJointType) {
  expect_error([] { RobotModel::from_strings(one_joint("", "floating"), kLimits, {}, "r.urdf"); },
               {"joint 'j1'", "not supported"});
}

TEST(UrdfErrors, UnknownBaseOrTip) {
  const std::string urdf =
      one_joint(R"(<axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="1"/>)");
  expect_error(
      [&] { RobotModel::from_strings(urdf, kLimits, {.base = "nope", .tip = ""}, "r.urdf"); },
      {"base link 'nope'"});
  expect_error(
      [&] { RobotModel::from_strings(urdf, kLimits, {.base = "", .tip = "nope"}, "r.urdf"); },
      {"tip link 'nope'"});
  expect_error(
      [&] { RobotModel::from_strings(urdf, kLimits, {.base = "b", .tip = "a"}, "r.urdf"); },
      {"not below base link 'b'"});
}

TEST(UrdfErrors, UnreadableFiles) {
  expect_error(
      [] { RobotModel::load("/nonexistent/robot.urdf", kModels / "panda/panda_limits.yaml"); },
      {"cannot read URDF file", "/nonexistent/robot.urdf"});
  expect_error([] { RobotModel::load(kModels / "panda/panda.urdf", "/nonexistent/limits.yaml"); },
               {"cannot read limits file", "/nonexistent/limits.yaml"});
}

class LimitsErrors : public ::testing::Test {
 protected:
  static std::string urdf() {
    return one_joint(R"(<axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="1"/>)");
  }
  static void expect(const std::string& yaml, std::initializer_list<const char*> parts) {
    expect_error([&] { RobotModel::from_strings(urdf(), yaml, {}, "r.urdf"); }, parts);
  }
};

TEST_F(LimitsErrors, NotYaml) {
  expect("joints: [unclosed", {"limits", "not valid YAML"});
}
TEST_F(LimitsErrors, MissingJointsTable) {
  expect("robot: r\n", {"missing mapping 'joints'"});
}
TEST_F(LimitsErrors, UnknownTopLevelKey) {
  expect("joint: {}\n", {"unknown key 'joint'"});
}
TEST_F(LimitsErrors, MissingJoint) {
  expect("joints: {}\n", {"no acceleration and jerk limits for joint 'j1'"});
}
TEST_F(LimitsErrors, UnknownJoint) {
  expect("joints:\n  j1: {acceleration: 1, jerk: 1}\n  j9: {acceleration: 1, jerk: 1}\n",
         {"joint 'j9' is not a joint of robot 'r'"});
}
TEST_F(LimitsErrors, MissingField) {
  expect("joints:\n  j1: {acceleration: 1}\n", {"j1", "missing 'jerk'"});
}
TEST_F(LimitsErrors, UnknownField) {
  expect("joints:\n  j1: {acceleration: 1, jerk: 1, snap: 3}\n", {"j1", "unknown key 'snap'"});
}
TEST_F(LimitsErrors, NotANumber) {
  expect("joints:\n  j1: {acceleration: fast, jerk: 1}\n",
         {"j1", "'acceleration' is not a number"});
}
TEST_F(LimitsErrors, NonPositive) {
  expect("joints:\n  j1: {acceleration: 1, jerk: -5}\n", {"j1", "'jerk' must be in (0, 1e+08]"});
  expect("joints:\n  j1: {acceleration: .nan, jerk: 5}\n",
         {"j1", "'acceleration' must be in (0, 100000]"});
}
// Magnitudes that cannot be meant (docs/model.md, "Ranges") are refused with the range and the
// value: beyond them the joint-limit box and the QP's data overflow or lose all precision.
TEST_F(LimitsErrors, HugeLimits) {
  expect("joints:\n  j1: {acceleration: 1e300, jerk: 5}\n",
         {"r.urdf", "j1", "'acceleration' must be in (0, 100000] (got 1e+300)"});
  expect("joints:\n  j1: {acceleration: 1, jerk: 1e9}\n", {"j1", "'jerk'", "(got 1e+09)"});
}

TEST(UrdfErrors, HugeMagnitudes) {
  const auto load = [](const std::string& body) {
    return [body] { RobotModel::from_strings(one_joint(body), kLimits, {}, "r.urdf"); };
  };
  expect_error(
      load(R"(<axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1e300" effort="1"/>)"),
      {"r.urdf", "joint 'j1'", "velocity limit must be in (0, 1000]", "got 1e+300"});
  expect_error(
      load(R"(<axis xyz="0 0 1"/><limit lower="-1e300" upper="1" velocity="1" effort="1"/>)"),
      {"joint 'j1'", "position limits must be within ±1000", "got -1e+300, 1"});
  expect_error(load(R"(<origin xyz="0 0 1e300"/><axis xyz="0 0 1"/>)"
                    R"(<limit lower="-1" upper="1" velocity="1" effort="1"/>)"),
               {"joint 'j1'", "origin 1e+300 m from its parent along an axis, beyond 1000 m"});
  const std::string far_capsule =
      R"(<robot name="r"><link name="a"/><link name="b"><collision><origin xyz="1e300 0 0"/>)"
      R"(<geometry><sphere radius="0.1"/></geometry></collision></link>)"
      R"(<joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>)"
      R"(<limit lower="-1" upper="1" velocity="1" effort="1"/></joint></robot>)";
  expect_error([&] { RobotModel::from_strings(far_capsule, kLimits, {}, "r.urdf"); },
               {"link 'b'", "collision geometry reaches beyond 1000 m"});
  // The largest values in range load.
  EXPECT_NO_THROW(RobotModel::from_strings(
      one_joint(R"(<origin xyz="0 0 1000"/><axis xyz="0 0 1"/>)"
                R"(<limit lower="-1000" upper="1000" velocity="1000" effort="1"/>)"),
      "joints:\n  j1: {acceleration: 1e5, jerk: 1e8}\n"));
}

}  // namespace
}  // namespace baton::model
