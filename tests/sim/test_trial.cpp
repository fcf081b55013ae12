#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "baton/error.hpp"
#include "baton/handover/parameters.hpp"
#include "baton/model/robot_model.hpp"
#include "baton/sim/recorder.hpp"
#include "baton/sim/trial.hpp"
#include "support/allocation_counter.hpp"

namespace baton::sim {
namespace {

using handover::Reason;
using handover::State;

const std::filesystem::path kModels = std::filesystem::path(BATON_SOURCE_DIR) / "models";

const model::RobotModel& panda() {
  static const model::RobotModel model = model::RobotModel::panda(kModels);
  return model;
}

TrialSpec demo_spec() {
  return load_trial(kModels / "scenarios" / "demo_fig7.yaml");
}

// The demo's start: the palm facing the person, z_tf up; the skill rests and retracts there (as
// `baton demo` does).
Eigen::VectorXd front_rest() {
  return demo_spec().stages.front().q0;
}

handover::Parameters front_parameters(bool robot_to_human = true) {
  handover::Parameters params;
  params.rest_configuration = front_rest();
  params.retract_configuration = front_rest();
  params.robot_to_human = robot_to_human;
  return params;
}

TrialSpec front_spec(const std::string& file) {
  TrialSpec spec = load_trial(kModels / "scenarios" / file);
  for (Scenario& s : spec.stages)
    s.q0 = front_rest();
  return spec;
}

const TrialSummary& demo_summary() {
  static const TrialSummary summary = run_trial(panda(), demo_spec(), front_parameters());
  return summary;
}

std::string message_of(auto&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Trial, DemoSucceedsWithTheFig7Sequence) {
  const TrialSummary& s = demo_summary();
  ASSERT_TRUE(s.success) << s.failure.value_or("");
  EXPECT_FALSE(s.failure);
  EXPECT_TRUE(s.bidirectional && s.grasped && s.retracted && s.taken);
  EXPECT_TRUE(s.collisions.empty());
  EXPECT_EQ(s.violations.total(), 0u);
  struct Expected {
    State from, to;
    Reason reason;
  };
  const std::vector<Expected> expected = {
      {State::idle, State::reaching, Reason::object_entered_workspace},
      {State::reaching, State::idle, Reason::object_left_workspace},  // the intent break
      {State::idle, State::reaching, Reason::object_entered_workspace},
      {State::reaching, State::passing_receive, Reason::contact},
      {State::passing_receive, State::retracting_full, Reason::released},
      {State::retracting_full, State::presenting, Reason::retracted},
      {State::presenting, State::passing_give, Reason::contact},
      {State::passing_give, State::retracting_empty, Reason::taken},
      {State::retracting_empty, State::idle, Reason::retracted},
  };
  ASSERT_EQ(s.transitions.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(s.transitions[i].from, expected[i].from) << i;
    EXPECT_EQ(s.transitions[i].to, expected[i].to) << i;
    EXPECT_EQ(s.transitions[i].reason, expected[i].reason) << i;
    if (i > 0) {
      EXPECT_GE(s.transitions[i].t, s.transitions[i - 1].t);
    }
  }
  EXPECT_GT(s.max_contact_force_n, 1.0);
  EXPECT_LT(s.max_contact_force_n, 60.0);
  EXPECT_GT(s.both_hold_time_s, 0.1);
  EXPECT_GT(s.peak_approach_speed_mps, 0.05);
  EXPECT_LE(s.peak_speed_near_hand_mps, s.peak_approach_speed_mps);
}

TEST(Trial, HandoverTimeIsFromTheLastApproachToTheRetraction) {
  const TrialSummary& s = demo_summary();
  ASSERT_TRUE(s.handover_time_s);
  // The last transition into reaching (the re-offer, not the interrupted approach) to the start
  // of the retraction with the object.
  ASSERT_GE(s.transitions.size(), 5u);
  const double expected = s.transitions[4].t - s.transitions[2].t;
  EXPECT_DOUBLE_EQ(*s.handover_time_s, expected);
  EXPECT_GT(*s.handover_time_s, 0.5);
  EXPECT_LT(*s.handover_time_s, 10.0);
  ASSERT_TRUE(s.give_time_s);
  EXPECT_DOUBLE_EQ(*s.give_time_s, s.transitions[7].t - s.transitions[5].t);
}

TEST(Trial, SameSeedSameSummaryDifferentSeedDifferentRun) {
  const TrialSummary again = run_trial(panda(), demo_spec(), front_parameters());
  EXPECT_EQ(summary_json(again), summary_json(demo_summary()));
  TrialSpec other = demo_spec();
  set_seed(other, 8);
  EXPECT_EQ(other.stages.back().seed, 8u);
  const TrialSummary different = run_trial(panda(), other, front_parameters());
  EXPECT_NE(summary_json(different), summary_json(demo_summary()));
}

TEST(Trial, HumanToRobotOnlyEndsAfterTheRetraction) {
  const TrialSummary s =
      run_trial(panda(), front_spec("giver_default.yaml"), front_parameters(false));
  ASSERT_TRUE(s.success) << s.failure.value_or("");
  EXPECT_FALSE(s.bidirectional);
  ASSERT_FALSE(s.transitions.empty());
  EXPECT_EQ(s.transitions.back().from, State::retracting_full);
  EXPECT_EQ(s.transitions.back().to, State::idle);
}

TEST(Trial, PersonWhoNeverLetsGoIsAFailure) {
  // The skill retracts once its hand has closed and the force is low; the person holds on, so
  // the robot drags the rod against the person's arm: not a handover.
  const TrialSummary s =
      run_trial(panda(), front_spec("giver_hold_forever.yaml"), front_parameters());
  EXPECT_FALSE(s.success);
  ASSERT_TRUE(s.failure);
  EXPECT_EQ(s.failure->rfind("not released:", 0), 0u) << *s.failure;
  EXPECT_GT(s.max_contact_force_n, 20.0);
}

TEST(Trial, ApproachFromTheReadyPoseHitsTheRod) {
  // From the Panda's ready pose (palm down) the skill turns the back of the hand to the rod: the
  // rod touches link 7 during the approach (see docs/sim.md) — a collision ends the trial.
  const TrialSummary s = run_trial(
      panda(), load_trial(kModels / "scenarios" / "giver_default.yaml"), handover::Parameters{});
  EXPECT_FALSE(s.success);
  ASSERT_TRUE(s.failure);
  EXPECT_EQ(s.failure->rfind("collision: rod_link", 0), 0u) << *s.failure;
  ASSERT_EQ(s.collisions.size(), 1u);
  EXPECT_EQ(s.collisions.front().kind, "rod_link");
}

TEST(Trial, LostObjectIsATimeout) {
  // The tracker loses the rod for good during the approach: the robot gives up and waits.
  TrialSpec spec = trial_from_string(R"(
name: lost
duration: 6.0
human: {role: giver, offer_position: [0.55, 0.0, 0.40]}
tracker: {dropout_rate: 0.0, dropouts: [[1.0, 100.0]]}
)");
  spec.stages.front().q0 = front_rest();
  const TrialSummary s = run_trial(panda(), spec, front_parameters());
  EXPECT_FALSE(s.success);
  ASSERT_TRUE(s.failure);
  EXPECT_EQ(s.failure->rfind("timeout:", 0), 0u) << *s.failure;
  EXPECT_FALSE(s.grasped);
}

TEST(Trial, RecordingOffAllocatesNothingPerCycle) {
  Trial trial(panda(), front_spec("giver_default.yaml"), front_parameters(false));
  std::uint64_t allocations = 0;
  long cycles = 0;
  while (true) {
    baton::testing::AllocationCounter counter;
    const bool more = trial.step(nullptr);
    allocations += counter.count();
    ++cycles;
    if (!more) break;
  }
  EXPECT_GT(cycles, 3000);
  EXPECT_EQ(allocations, 0u);
  EXPECT_TRUE(trial.finish().success) << trial.summary().failure.value_or("");
}

TEST(Trial, RecordingOnWritesOneRowPerCycleWithoutAllocating) {
  const auto file = std::filesystem::temp_directory_path() / "baton_test_trial.csv";
  Trial trial(panda(), front_spec("giver_default.yaml"), front_parameters(false));
  Recorder recorder(file);
  std::uint64_t allocations = 0;
  while (true) {
    baton::testing::AllocationCounter counter;
    const bool more = trial.step(&recorder);
    allocations += counter.count();
    if (!more) break;
  }
  recorder.close();
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(recorder.rows(), trial.finish().cycles);
  std::filesystem::remove(file);
}

TEST(Trial, BadFilesNameFileAndKey) {
  const std::string unknown = message_of([] {
    trial_from_string("name: x\nstages:\n  - human: {role: giver, stifness: 400}\n", "t.yaml");
  });
  EXPECT_NE(unknown.find("t.yaml"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("stages[0]"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("human.stifness"), std::string::npos) << unknown;
  const std::string top = message_of([] { trial_from_string("stages: []\n", "t.yaml"); });
  EXPECT_NE(top.find("'stages'"), std::string::npos) << top;
  const std::string extra = message_of(
      [] { trial_from_string("stagez: 1\nstages:\n  - human: {role: giver}\n", "t.yaml"); });
  EXPECT_NE(extra.find("'stagez'"), std::string::npos) << extra;
  const std::string order =
      message_of([] { trial_from_string("stages:\n  - human: {role: receiver}\n", "t.yaml"); });
  EXPECT_NE(order.find("giver"), std::string::npos) << order;
  const std::string missing = message_of([] { load_trial("/nonexistent/trial.yaml"); });
  EXPECT_NE(missing.find("/nonexistent/trial.yaml"), std::string::npos) << missing;
  const std::string params =
      message_of([] { handover::parse_parameters("contact_treshold: 1.0\n", "p.yaml"); });
  EXPECT_NE(params.find("p.yaml"), std::string::npos) << params;
  EXPECT_NE(params.find("contact_treshold"), std::string::npos) << params;
}

TEST(Trial, SummaryJsonHasTheFields) {
  const std::string json = summary_json(demo_summary());
  for (const char* key : {"\"success\"", "\"failure\"", "\"handover_time_s\"", "\"transitions\"",
                          "\"max_contact_force_n\"", "\"violations\"", "\"collisions\""}) {
    EXPECT_NE(json.find(key), std::string::npos) << key;
  }
}

}  // namespace
}  // namespace baton::sim
