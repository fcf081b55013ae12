// The robot description (docs/model.md, "Robot description"): the shipped Panda's, a renamed
// copy's, and the errors of a bad one.

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "baton/error.hpp"
#include "baton/model/robot_description.hpp"
#include "baton/model/robot_model.hpp"
#include "support/expect_error.hpp"
#include "support/fingered_panda.hpp"
#include "support/renamed_panda.hpp"

namespace baton::model {
namespace {

const std::filesystem::path kModels = std::filesystem::path(BATON_SOURCE_DIR) / "models";
const std::filesystem::path kPanda = kModels / "panda";

const RobotModel& bare_panda() {  // URDF and limits, no description
  static const RobotModel model =
      RobotModel::load(kPanda / "panda.urdf", kPanda / "panda_limits.yaml");
  return model;
}

std::string shipped_description() {
  return test::read_text(kPanda / "panda_description.yaml");
}

// The shipped description with `from` replaced by `to` (once; the test fails if it is absent).
std::string edited(const std::string& from, const std::string& to) {
  std::string text = shipped_description();
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

RobotDescription parse(const std::string& text) {
  return RobotDescription::parse(text, bare_panda(), "d.yaml");
}

TEST(RobotDescription, ThePandaCarriesItsShippedDescription) {
  const RobotModel panda = RobotModel::panda(kModels);
  ASSERT_TRUE(panda.has_description());
  const RobotDescription& d = panda.description();
  EXPECT_EQ(d.flange, "panda_link8");
  EXPECT_EQ(d.hand, "panda_hand");
  EXPECT_EQ(d.tool, kPandaToolLink);
  EXPECT_EQ(d.on_table, (std::vector<std::string>{"panda_link0", "panda_link1"}));
  EXPECT_EQ(d.never_collide.size(), 9u);
  EXPECT_TRUE(d.never_collides("panda_link3", "panda_link1"));
  EXPECT_TRUE(d.never_collides("panda_hand", "panda_link7"));
  EXPECT_FALSE(d.never_collides("panda_link2", "panda_link5"));
  EXPECT_EQ(d.avoid_self, (std::vector<LinkPair>{{"panda_link5", "panda_hand"},
                                                 {"panda_link2", "panda_link5"},
                                                 {"panda_link2", "panda_link7"}}));
  EXPECT_TRUE(d.ready.isApprox(panda_ready_configuration(), 1e-15)) << d.ready.transpose();
  EXPECT_FALSE(bare_panda().has_description());
}

TEST(RobotDescription, EveryAdjacentPairOfCapsuleLinksNeverCollides) {
  // The shipped list holds each pair of consecutive capsule-carrying links (panda_link8 has no
  // capsule: link 7 and the hand are adjacent), and link 1 – link 3 besides.
  const RobotModel panda = RobotModel::panda(kModels);
  std::vector<std::string> links;
  for (const Capsule& c : panda.collision_capsules()) {
    if (links.empty() || links.back() != c.link) links.push_back(c.link);
  }
  ASSERT_EQ(links.size(), 9u);
  for (std::size_t i = 0; i + 1 < links.size(); ++i) {
    EXPECT_TRUE(panda.description().never_collides(links[i], links[i + 1])) << links[i];
  }
}

TEST(RobotDescription, ARenamedPandaLoadsWithItsOwnNames) {
  const test::RenamedPanda files = test::write_renamed_panda(
      kModels, std::filesystem::path(BATON_BINARY_DIR) / "tests" / "renamed_panda_model");
  LoadOptions options;
  options.description = files.description;
  const RobotModel arm = RobotModel::load(files.urdf, files.limits, options);
  const RobotModel panda = RobotModel::panda(kModels);
  EXPECT_EQ(arm.name(), "renamed_arm");
  const RobotDescription& d = arm.description();
  EXPECT_EQ(d.hand, "gripper_palm");
  EXPECT_EQ(d.tool, "gripper_tcp");
  EXPECT_EQ(d.flange, "arm_segment8");
  EXPECT_TRUE(d.never_collides("arm_segment1", "arm_segment3"));
  EXPECT_EQ(d.avoid_self.front(), (LinkPair{"arm_segment5", "gripper_palm"}));
  EXPECT_TRUE(d.ready.isApprox(panda.description().ready));
  const Eigen::VectorXd q = d.ready;
  EXPECT_TRUE(arm.link_pose(d.tool, q).p.isApprox(panda.link_pose(kPandaToolLink, q).p));
}

TEST(RobotDescription, ALinkTheUrdfLacksIsNamedWithTheFileAndKey) {
  test::expect_error([] { parse(edited("hand: panda_hand", "hand: panda_palm")); },
                     {"d.yaml", "key 'hand'", "'panda_palm' is not a link of robot 'panda'",
                      "panda_link0, panda_link1"});
  test::expect_error(
      [] { parse(edited("[panda_link1, panda_link3]", "[panda_link1, panda_link33]")); },
      {"d.yaml", "key 'never_collide[8][1]'", "'panda_link33' is not a link"});
  test::expect_error([] { parse(edited("[panda_link5, panda_hand]", "[panda_link5, hand]")); },
                     {"key 'avoid_self[0][1]'", "'hand' is not a link"});
  test::expect_error(
      [] { parse(edited("on_table: [panda_link0, panda_link1]", "on_table: [table]")); },
      {"key 'on_table[0]'", "'table' is not a link"});
  // Through the loader: the file's path is in the message.
  const std::filesystem::path file =
      std::filesystem::path(BATON_BINARY_DIR) / "tests" / "bad_description.yaml";
  std::filesystem::create_directories(file.parent_path());
  std::ofstream(file) << edited("tool: panda_grasp_centre", "tool: panda_tcp");
  test::expect_error(
      [&] {
        LoadOptions options;
        options.description = file;
        RobotModel::load(kPanda / "panda.urdf", kPanda / "panda_limits.yaml", options);
      },
      {file.string().c_str(), "key 'tool'", "'panda_tcp' is not a link of robot 'panda'"});
}

TEST(RobotDescription, BadStructureIsNamedWithTheKey) {
  test::expect_error([] { parse(edited("flange: panda_link8", "")); }, {"missing key 'flange'"});
  test::expect_error([] { parse(shipped_description() + "gripper: x\n"); },
                     {"d.yaml:", "key 'gripper'", "unknown key"});
  test::expect_error([] { parse(edited("hand: panda_hand", "hand: [panda_hand]")); },
                     {"key 'hand'", "expected a link name"});
  test::expect_error([] { parse(edited("  - [panda_link0, panda_link1]", "  - [panda_link0]")); },
                     {"key 'never_collide[0]'", "expected a pair"});
  test::expect_error(
      [] {
        parse(
            edited("avoid_self:\n  - [panda_link5, panda_hand]\n  - [panda_link2, panda_link5]\n"
                   "  - [panda_link2, panda_link7]\n",
                   "avoid_self: 3\n"));
      },
      {"key 'avoid_self'", "expected a list"});
  test::expect_error([] { parse(shipped_description() + "hand: panda_hand\n"); },
                     {"key 'hand'", "appears twice"});
  test::expect_error([] { parse("- a\n"); }, {"d.yaml", "expected a mapping"});
  test::expect_error([] { parse("hand: [\n"); }, {"d.yaml", "not valid YAML"});
  test::expect_error([] { RobotDescription::load("/nonexistent/description.yaml", bare_panda()); },
                     {"cannot read robot description", "/nonexistent/description.yaml"});
}

TEST(RobotDescription, InconsistentLinksAndPairsAreRefused) {
  test::expect_error([] { parse(edited("hand: panda_hand", "hand: panda_link8")); },
                     {"key 'hand'", "'panda_link8' carries no collision capsule"});
  test::expect_error([] { parse(edited("flange: panda_link8", "flange: panda_grasp_centre")); },
                     {"key 'hand'", "not at or below the flange 'panda_grasp_centre'"});
  test::expect_error([] { parse(edited("tool: panda_grasp_centre", "tool: panda_link7")); },
                     {"key 'tool'", "not at or below the hand 'panda_hand'"});
  test::expect_error(
      [] { parse(edited("[panda_link1, panda_link3]", "[panda_link3, panda_link3]")); },
      {"key 'never_collide[8]'", "one link with itself"});
  test::expect_error(
      [] { parse(edited("[panda_link1, panda_link3]", "[panda_link1, panda_link0]")); },
      {"key 'never_collide[8]'", "listed twice"});
  test::expect_error(
      [] { parse(edited("[panda_link2, panda_link5]", "[panda_link8, panda_link5]")); },
      {"key 'avoid_self[1]'", "'panda_link8' carries no collision capsule"});
  test::expect_error(
      [] { parse(edited("[panda_link2, panda_link5]", "[panda_link3, panda_link1]")); },
      {"key 'avoid_self[1]'", "also in never_collide"});
}

TEST(RobotDescription, TheFingersAreALinkBelowTheHandWithCapsules) {
  const RobotModel shipped = RobotModel::panda(kModels);
  EXPECT_EQ(shipped.description().fingers, "");
  EXPECT_TRUE(shipped.description().grasps("panda_hand"));
  EXPECT_FALSE(shipped.description().grasps(""));
  const std::string urdf = test::fingered_panda_urdf(kModels);
  const std::string limits = test::read_text(kPanda / "panda_limits.yaml");
  const std::string description = test::fingered_panda_description(kModels);
  const RobotModel m = RobotModel::from_strings(urdf, limits, {}, "f.urdf", description);
  const RobotDescription& d = m.description();
  EXPECT_EQ(d.fingers, "panda_fingers");
  EXPECT_TRUE(d.grasps("panda_fingers"));
  EXPECT_TRUE(d.grasps("panda_hand"));
  EXPECT_FALSE(d.grasps("panda_link7"));
  EXPECT_TRUE(d.never_collides("panda_fingers", "panda_hand"));
  EXPECT_EQ(m.collision_capsules().size(), shipped.collision_capsules().size() + 3);
  // The envelope's capsules in {tf}: cores along y_tf from -0.07 to 0.07 m at x_tf = 0.015 m.
  const Eigen::VectorXd q = d.ready;
  const expr::Frame tf = m.link_pose(d.tool, q);
  const expr::Frame fingers = m.link_pose(d.fingers, q);
  for (const Capsule& c : m.collision_capsules()) {
    if (c.link != d.fingers) continue;
    const expr::Vector3 a = tf.R.transpose() * (fingers.R * c.a + fingers.p - tf.p);
    const expr::Vector3 b = tf.R.transpose() * (fingers.R * c.b + fingers.p - tf.p);
    EXPECT_NEAR(a.x(), 0.015, 1e-12);
    EXPECT_NEAR(std::abs(a.y() - b.y()), 0.14, 1e-12);
    EXPECT_NEAR(a.z(), b.z(), 1e-12);
    EXPECT_DOUBLE_EQ(c.radius, 0.0225);
  }
  const auto with = [&](const std::string& fingers_line) {
    std::string text = description;
    text.replace(text.find("fingers: panda_fingers"), 22, fingers_line);
    return RobotModel::from_strings(urdf, limits, {}, "f.urdf", text);
  };
  test::expect_error([&] { with("fingers: panda_hand"); },
                     {"key 'fingers'", "'panda_hand' is not below the hand 'panda_hand'"});
  test::expect_error([&] { with("fingers: panda_link7"); },
                     {"key 'fingers'", "'panda_link7' is not below the hand"});
  test::expect_error([&] { with("fingers: panda_grasp_centre"); },
                     {"key 'fingers'", "'panda_grasp_centre' carries no collision capsule"});
  test::expect_error([&] { with("fingers: panda_finger"); },
                     {"key 'fingers'", "'panda_finger' is not a link of robot 'panda'"});
  test::expect_error([&] { with("fingers: [panda_fingers]"); },
                     {"key 'fingers'", "expected a link name"});
}

TEST(RobotDescription, TheReadyConfigurationIsCheckedJointByJoint) {
  test::expect_error([] { parse(edited("panda_joint4: -2.356194490192345", "")); },
                     {"key 'ready_configuration'", "no position for joint 'panda_joint4'"});
  test::expect_error([] { parse(edited("panda_joint4: -2.356194490192345", "panda_joint4: 0.5")); },
                     {"key 'ready_configuration.panda_joint4'", "outside its limits"});
  test::expect_error(
      [] { parse(edited("panda_joint4: -2.356194490192345", "panda_joint4: .nan")); },
      {"key 'ready_configuration.panda_joint4'", "outside its limits"});
  test::expect_error(
      [] { parse(edited("panda_joint4: -2.356194490192345", "panda_joint4: elbow")); },
      {"key 'ready_configuration.panda_joint4'", "not a number"});
  test::expect_error(
      [] { parse(edited("panda_joint4: -2.356194490192345", "panda_joint9: -2.3")); },
      {"key 'ready_configuration.panda_joint9'", "not an actuated joint of robot 'panda'"});
}

TEST(RobotDescription, AModelWithoutOneSaysSo) {
  test::expect_error([] { bare_panda().description(); },
                     {"robot 'panda' has no robot description"});
  RobotModel model = bare_panda();
  RobotDescription d = parse(shipped_description());
  d.hand = "nowhere";
  test::expect_error([&] { model.set_description(d); },
                     {"robot description", "key 'hand'", "'nowhere' is not a link"});
  EXPECT_FALSE(model.has_description());
  d.hand = "panda_hand";
  model.set_description(d);
  EXPECT_EQ(model.description().hand, "panda_hand");
}

TEST(RobotDescription, FromStringsTakesTheDescriptionText) {
  const RobotModel m = RobotModel::from_strings(test::read_text(kPanda / "panda.urdf"),
                                                test::read_text(kPanda / "panda_limits.yaml"), {},
                                                "p.urdf", shipped_description());
  EXPECT_EQ(m.description().tool, kPandaToolLink);
  test::expect_error(
      [] {
        RobotModel::from_strings(test::read_text(kPanda / "panda.urdf"),
                                 test::read_text(kPanda / "panda_limits.yaml"), {}, "p.urdf",
                                 edited("hand: panda_hand", "hand: x"));
      },
      {"p.urdf (description)", "key 'hand'"});
}

}  // namespace
}  // namespace baton::model
