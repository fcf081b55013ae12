// Every YAML reader rejects duplicate keys and text that is not UTF-8 before interpreting it,
// naming the file, the line and the key; a value of the wrong type names its key.
#include <gtest/gtest.h>

#include "baton/handover/parameters.hpp"
#include "baton/model/robot_model.hpp"
#include "baton/sim/campaign.hpp"
#include "baton/sim/replay.hpp"
#include "baton/sim/scenario.hpp"
#include "baton/sim/trial.hpp"
#include "common/yaml_check.hpp"
#include "support/expect_error.hpp"

namespace baton::sim {
namespace {

using test::expect_error;

TEST(InputChecks, Utf8) {
  EXPECT_TRUE(common::valid_utf8("plain, é, ✓, 🤖"));
  EXPECT_FALSE(common::valid_utf8("\xff"));
  EXPECT_FALSE(common::valid_utf8("a\xc3"));             // truncated
  EXPECT_FALSE(common::valid_utf8("\xc0\xaf"));          // overlong '/'
  EXPECT_FALSE(common::valid_utf8("\xed\xa0\x80"));      // a surrogate
  EXPECT_FALSE(common::valid_utf8("\xf4\x90\x80\x80"));  // beyond U+10FFFF
}

TEST(InputChecks, ATrialsStagesRunInOneWorld) {
  const TrialSpec same = trial_from_string(
      "stages:\n  - {world: mujoco, human: {role: giver}}\n"
      "  - {world: mujoco, human: {role: receiver}}\n",
      "t.yaml");
  EXPECT_EQ(same.stages[1].world.kind, WorldKind::mujoco);
  expect_error(
      [] {
        trial_from_string(
            "stages:\n  - {world: mujoco, human: {role: giver}}\n  - {human: {role: receiver}}\n",
            "t.yaml");
      },
      {"t.yaml", "stages[1].world.kind", "kinematic", "one world"});
}

TEST(InputChecks, DuplicateKeysAreRejected) {
  expect_error([] { scenario_from_string("name: a\nseed: 1\nseed: 2\n", "s.yaml"); },
               {"s.yaml:3", "key 'seed'", "appears twice"});
  expect_error(
      [] { scenario_from_string("human:\n  stiffness: 400\n  stiffness: 500\n", "s.yaml"); },
      {"s.yaml:3", "key 'human.stiffness'", "appears twice"});
  expect_error(
      [] { trial_from_string("name: x\nname: y\nstages:\n  - human: {role: giver}\n", "t.yaml"); },
      {"t.yaml:2", "key 'name'", "appears twice"});
  expect_error(
      [] {
        protocol_from_string(
            "name: p\noffers:\n  - {position: [0.6, 0, 0.4], label: a, label: b}\n", "p.yaml");
      },
      {"p.yaml:3", "key 'offers[0].label'", "appears twice"});
  expect_error([] { handover::parse_parameters("passing: {}\npassing: {}\n", "k.yaml"); },
               {"k.yaml:2", "key 'passing'", "appears twice"});
  expect_error(
      [] {
        model::RobotModel::from_strings("<robot name='r'><link name='a'/></robot>",
                                        "joints: {}\njoints: {}\n", {}, "m.urdf");
      },
      {"(limits):2", "key 'joints'", "appears twice"});
}

TEST(InputChecks, NamesAndLabelsMustBeUtf8) {
  expect_error([] { scenario_from_string("name: \"bad \xff name\"\n", "s.yaml"); },
               {"s.yaml:1", "key 'name'", "not valid UTF-8"});
  expect_error(
      [] {
        protocol_from_string("name: p\noffers:\n  - {position: [0.6, 0, 0.4], label: \"\xc3\"}\n",
                             "p.yaml");
      },
      {"p.yaml:3", "key 'offers[0].label'", "not valid UTF-8"});
}

TEST(InputChecks, AWrongTypeNamesTheKey) {
  expect_error([] { scenario_from_string("name: [1, 2]\n", "s.yaml"); },
               {"s.yaml", "key 'name'", "wrong type"});
  expect_error([] { scenario_from_string("? [a]\n: 1\n", "s.yaml"); },
               {"s.yaml:1", "a map key must be a plain name"});
}

TEST(InputChecks, AReplayCsvWithAByteOrderMarkIsRead) {
  const std::string csv = "t,x,y,z,qx,qy,qz,qw\n0,0.6,0,0.4,0,0,0,1\n1,0.6,0,0.5,0,0,0,1\n";
  const MotionRecording plain = recording_from_string(csv, "rec.csv");
  const MotionRecording marked = recording_from_string("\xEF\xBB\xBF" + csv, "rec.csv");
  EXPECT_EQ(marked.duration(), plain.duration());
}

TEST(InputChecks, ConfigurationsOutsideTheJointLimitsAreRejectedAtSetup) {
  const model::RobotModel panda =
      model::RobotModel::panda(std::filesystem::path(BATON_SOURCE_DIR) / "models");
  const TrialSpec outside =
      trial_from_string("name: q\nq0: [0, -0.785, 0, 0.5, 0, 1.571, 0.785]\n", "q.yaml");
  expect_error([&] { Trial(panda, outside, handover::Parameters{}); },
               {"key 'q0'", "panda_joint4", "outside its limits"});
  handover::Parameters p;
  p.rest_configuration[5] = 4.0;
  expect_error([&] { Trial(panda, trial_from_string("name: r\n", "r.yaml"), p); },
               {"idle.rest_configuration", "panda_joint6"});
  p = handover::Parameters{};
  p.retract_configuration[0] = -3.0;
  expect_error([&] { Trial(panda, trial_from_string("name: r\n", "r.yaml"), p); },
               {"retracting.configuration", "panda_joint1"});
}

// Positions that cannot be meant are refused at load (an offer_position of 1e300 would run a
// trial to a timeout): the person's positions within 10 m of the base, hand.com within 0.5 m of
// {tf}, in scenario files and in a protocol's offers.
TEST(InputChecks, PositionsThatCannotBeMeantAreRejected) {
  expect_error([] { scenario_from_string("human: {offer_position: [1e300, 0, 0.4]}\n", "s.yaml"); },
               {"s.yaml", "key 'human.offer_position'", "norm 1e+300 m is out of range [0, 10]"});
  expect_error([] { scenario_from_string("human: {start_position: [0, 11, 0]}\n", "s.yaml"); },
               {"key 'human.start_position'", "out of range [0, 10]"});
  expect_error([] { scenario_from_string("human: {reoffer_position: [0, 11, 0]}\n", "s.yaml"); },
               {"key 'human.reoffer_position'", "out of range [0, 10]"});
  expect_error([] { scenario_from_string("human: {stand_position: [-20, 0]}\n", "s.yaml"); },
               {"key 'human.stand_position'"});
  expect_error([] { scenario_from_string("hand: {com: [0.6, 0, 0]}\n", "s.yaml"); },
               {"key 'hand.com'", "out of range [0, 0.5]"});
  EXPECT_NO_THROW(scenario_from_string("human: {offer_position: [0.6, 0.1, 0.4]}\n", "s.yaml"));
  expect_error(
      [] {
        protocol_from_string("name: p\noffers:\n  - {position: [0, 1e300, 0.4], axis: [0, 0, 1]}\n",
                             "p.yaml");
      },
      {"p.yaml", "offer_position"});
}

}  // namespace
}  // namespace baton::sim
