#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "baton/error.hpp"
#include "baton/sim/scenario.hpp"
#include "support/expect_error.hpp"

namespace baton::sim {
namespace {

const std::filesystem::path kScenarios =
    std::filesystem::path(BATON_SOURCE_DIR) / "models" / "scenarios";

std::string error_of(const std::string& yaml, const std::string& source = "test.yaml") {
  try {
    (void)scenario_from_string(yaml, source);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Scenario, DefaultsFollowDesignTable) {
  const Scenario s = scenario_from_string("");
  EXPECT_EQ(s.human.role, HumanRole::giver);
  EXPECT_DOUBLE_EQ(s.human.reach_duration, 0.8);
  EXPECT_DOUBLE_EQ(s.human.stiffness, 400.0);
  EXPECT_DOUBLE_EQ(s.human.reaction_delay, 0.15);
  EXPECT_DOUBLE_EQ(s.human.tremor_frequency, 8.0);
  EXPECT_DOUBLE_EQ(s.human.tremor_amplitude, 5e-5);
  EXPECT_DOUBLE_EQ(s.tracker.rate, 250.0);
  EXPECT_DOUBLE_EQ(s.tracker.latency, 0.022);
  EXPECT_DOUBLE_EQ(s.wrench.force_noise, 0.5);
  EXPECT_DOUBLE_EQ(s.rod.mass, 0.2);
  EXPECT_DOUBLE_EQ(s.hand.mass, 0.5);
  EXPECT_DOUBLE_EQ(s.hand.closing_time, 1.0);
}

TEST(Scenario, TheWorldKeyNamesTheWorldAndRejectsOthers) {
  EXPECT_EQ(scenario_from_string("").world.kind, WorldKind::kinematic);
  EXPECT_EQ(scenario_from_string("world: mujoco\n").world.kind, WorldKind::mujoco);
  const Scenario s = scenario_from_string("world: {kind: mujoco, table_height: -0.1}\n");
  EXPECT_EQ(s.world.kind, WorldKind::mujoco);
  EXPECT_DOUBLE_EQ(s.world.table_height, -0.1);
  EXPECT_EQ(scenario_from_string("world: {table_height: 0}\n").world.kind, WorldKind::kinematic);
  for (const char* bad : {"world: bullet\n", "world: {kind: [mujoco]}\n", "world: {kind: ''}\n"}) {
    const std::string e = error_of(bad);
    EXPECT_NE(e.find("test.yaml"), std::string::npos) << bad << ": " << e;
    EXPECT_NE(e.find("world"), std::string::npos) << bad << ": " << e;
    EXPECT_NE(e.find("expected kinematic or mujoco"), std::string::npos) << bad << ": " << e;
  }
  EXPECT_NE(error_of("world: {kind: mujoco, gravity: 1}\n").find("world.gravity"),
            std::string::npos);
}

TEST(Scenario, ShippedFilesLoad) {
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kScenarios)) {
    if (entry.path().extension() != ".yaml") continue;
    EXPECT_NO_THROW((void)load_scenario(entry.path())) << entry.path();
    ++count;
  }
  EXPECT_GE(count, 3);
  const Scenario r = load_scenario(kScenarios / "receiver_default.yaml");
  EXPECT_EQ(r.human.role, HumanRole::receiver);
  const Scenario i = load_scenario(kScenarios / "giver_interrupt.yaml");
  EXPECT_GT(i.human.intent_break_time, 0.0);
  EXPECT_GT(i.human.reoffer_time, i.human.intent_break_time);
}

TEST(Scenario, ParsesValues) {
  const Scenario s = scenario_from_string(R"(
seed: 42
duration: 12
human:
  role: receiver
  offer_position: [0.5, 0.1, 0.3]
  offer_axis: [0, 1, 0]
  hold_forever: true
tracker:
  dropouts: [[1.0, 0.2], [3.0, 0.5]]
)");
  EXPECT_EQ(s.seed, 42u);
  EXPECT_DOUBLE_EQ(s.duration, 12.0);
  EXPECT_EQ(s.human.role, HumanRole::receiver);
  EXPECT_TRUE(s.human.hold_forever);
  EXPECT_NEAR((s.human.offer_orientation.col(2) - expr::Vector3(0, 1, 0)).norm(), 0.0, 1e-12);
  ASSERT_EQ(s.tracker.dropouts.size(), 2u);
  EXPECT_DOUBLE_EQ(s.tracker.dropouts[1].duration, 0.5);
}

TEST(Scenario, UnknownKeyIsNamedWithTheFile) {
  const std::string e = error_of("human:\n  stifness: 300\n", "my.yaml");
  EXPECT_NE(e.find("my.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("human.stifness"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key"), std::string::npos) << e;
  EXPECT_NE(error_of("sed: 3\n").find("'sed'"), std::string::npos);
}

TEST(Scenario, OutOfRangeValuesAreRejected) {
  const struct {
    const char* yaml;
    const char* key;
  } cases[] = {
      {"human: {stiffness: -5}", "human.stiffness"},
      {"human: {reaction_delay: 9}", "human.reaction_delay"},
      {"tracker: {rate: 5000}", "tracker.rate"},
      {"tracker: {latency: -0.1}", "tracker.latency"},
      {"wrench: {force_noise: -1}", "wrench.force_noise"},
      {"rod: {mass: 100}", "rod.mass"},
      {"hand: {closing_time: 0}", "hand.closing_time"},
      {"duration: 0", "duration"},
      {"seed: -1", "seed"},
      {"human: {intent_break_time: 2, reoffer_time: 1}", "human.reoffer_time"},
  };
  for (const auto& c : cases) {
    const std::string e = error_of(c.yaml);
    EXPECT_NE(e.find(std::string("'") + c.key + "'"), std::string::npos) << c.yaml << " → " << e;
  }
}

TEST(Scenario, NewPersonWorldAndRodKeysAreReadAndValidatedWithFileLineAndKey) {
  const Scenario s = scenario_from_string(R"(
world:
  table_height: -0.1
rod:
  com_height: 0.1
human:
  release_duration: 0.2
  let_go_time: 3.0
  hold_time: 0.5
  hesitation_time: 1.0
  hesitation_duration: 0.3
  withdraw_if_closer_than: 0.1
  withdraw_if_faster_than: 0.5
  stand_position: [1.0, 0.3]
  handedness: left
  upper_arm_length: 0.3
)");
  EXPECT_DOUBLE_EQ(s.world.table_height, -0.1);
  EXPECT_DOUBLE_EQ(s.rod.com(), 0.1);
  EXPECT_DOUBLE_EQ(s.human.release_duration, 0.2);
  EXPECT_DOUBLE_EQ(s.human.let_go_time, 3.0);
  EXPECT_DOUBLE_EQ(s.human.hold_time, 0.5);
  EXPECT_DOUBLE_EQ(s.human.hesitation_time, 1.0);
  EXPECT_DOUBLE_EQ(s.human.hesitation_duration, 0.3);
  EXPECT_DOUBLE_EQ(s.human.withdraw_if_closer_than, 0.1);
  EXPECT_DOUBLE_EQ(s.human.withdraw_if_faster_than, 0.5);
  EXPECT_TRUE(s.human.has_stand_position);
  EXPECT_DOUBLE_EQ(s.human.stand_position.y(), 0.3);
  EXPECT_EQ(s.human.handedness, Handedness::left);
  EXPECT_DOUBLE_EQ(s.human.upper_arm_length, 0.3);
  const struct {
    const char* yaml;
    const char* key;
    const char* what;
  } cases[] = {
      {"name: x\nhuman:\n  release_duration: 5\n", "human.release_duration", "out of range"},
      {"name: x\nhuman:\n  let_go_time: -3\n", "human.let_go_time", "out of range"},
      {"name: x\nhuman:\n  hold_time: soon\n", "human.hold_time", "expected a number"},
      {"name: x\nhuman:\n  hesitation_time: [1]\n", "human.hesitation_time", "expected a number"},
      {"name: x\nhuman:\n  hesitation_duration: 20\n", "human.hesitation_duration", "out of range"},
      {"name: x\nhuman:\n  withdraw_if_closer_than: 2\n", "human.withdraw_if_closer_than",
       "out of range"},
      {"name: x\nhuman:\n  withdraw_if_faster_than: -1\n", "human.withdraw_if_faster_than",
       "out of range"},
      {"name: x\nhuman:\n  stand_position: [1, 2, 3]\n", "human.stand_position", "2 numbers"},
      {"name: x\nhuman:\n  handedness: both\n", "human.handedness", "right or left"},
      {"name: x\nhuman:\n  stand_distanse: 1\n", "human.stand_distanse", "unknown key"},
      {"name: x\nworld:\n  table_height: 3\n", "world.table_height", "out of range"},
      {"name: x\nworld:\n  table: 0\n", "world.table", "unknown key"},
      {"name: x\nrod:\n  com_height: 2\n", "rod.com_height", "out of range"},
  };
  for (const auto& c : cases) {
    test::expect_error([&] { (void)scenario_from_string(c.yaml, "s.yaml"); },
                       {"s.yaml:3:", c.key, c.what});
  }
  // The centre of mass must lie on the rod (checked against its length, also for C++ input).
  test::expect_error([] { (void)scenario_from_string("rod: {length: 0.2, com_height: 0.3}"); },
                     {"rod.com_height", "out of range"});
}

TEST(Scenario, WrongTypesAreNamed) {
  EXPECT_NE(error_of("human: {stiffness: soft}").find("human.stiffness"), std::string::npos);
  EXPECT_NE(error_of("human: {offer_position: [1, 2]}").find("human.offer_position"),
            std::string::npos);
  EXPECT_NE(error_of("human: {role: juggler}").find("human.role"), std::string::npos);
  EXPECT_NE(error_of("human: {hold_forever: maybe}").find("human.hold_forever"), std::string::npos);
  EXPECT_NE(error_of("human: 3").find("human"), std::string::npos);
  EXPECT_NE(error_of("[1, 2").find("not valid YAML"), std::string::npos);
  EXPECT_EQ(error_of("{}"), "");
  try {
    (void)load_scenario("/nonexistent/file.yaml");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/file.yaml"), std::string::npos);
  }
}

}  // namespace
}  // namespace baton::sim
