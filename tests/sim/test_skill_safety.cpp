// The skill against people who do not release as it would (docs/conventions.md §5.0): people who
// hold on, release late or only at a high load share, a heavier rod than the skill's prior, a rod
// withdrawn during passing, a dropped rod, and a noisy tracker — in the simulated world.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>

#include "baton/handover/parameters.hpp"
#include "baton/model/robot_model.hpp"
#include "baton/sim/campaign.hpp"
#include "baton/sim/trial.hpp"

namespace baton::sim {
namespace {

using handover::Reason;
using handover::State;

const std::filesystem::path kModels = std::filesystem::path(BATON_SOURCE_DIR) / "models";

const model::RobotModel& panda() {
  static const model::RobotModel model = model::RobotModel::panda(kModels);
  return model;
}

handover::Parameters parameters() {
  handover::Parameters p;
  p.robot_to_human = false;
  return p;
}

// A plain giver at offer i of the random protocol (seed 13): none of the protocol's early
// releases, hesitations or withdrawals, only what the test sets.
TrialSpec offer(std::size_t i) {
  const Protocol protocol = random_protocol(i + 1, 13);
  TrialSpec spec = trial_spec(protocol.offer(i), 13, i);
  HumanParams& h = spec.stages.front().human;
  h.let_go_time = -1.0;
  h.hold_time = 0.0;
  h.hesitation_time = -1.0;
  h.withdraw_if_closer_than = 0.0;
  h.withdraw_if_faster_than = 0.0;
  h.intent_break_time = -1.0;
  h.release_duration = 0.0;
  // The sensors are the protocol's (bias turning with the flange, drift, the hand's and the rod's
  // inertia, the dynamics model's error drawn per trial); the hand's mass is the skill's
  // parameter's.
  EXPECT_DOUBLE_EQ(spec.stages.front().hand.mass, parameters().hand_mass);
  spec.duration = 20.0;
  return spec;
}

bool has(const TrialSummary& s, State from, State to, Reason reason) {
  return std::any_of(s.transitions.begin(), s.transitions.end(), [&](const auto& tr) {
    return tr.from == from && tr.to == to && tr.reason == reason;
  });
}

TEST(SkillSafety, PeopleWhoNeverLetGoEndInThePassingTimeoutNeverPulled) {
  for (std::size_t i = 0; i < 10; ++i) {
    TrialSpec spec = offer(i);
    spec.stages.front().human.hold_forever = true;
    Trial trial(panda(), spec, parameters());
    const TrialSummary& s = trial.run();
    SCOPED_TRACE("offer " + std::to_string(i) + ": " + s.failure.value_or("success"));
    EXPECT_EQ(s.outcome.kind, FailureKind::passing_timeout);
    EXPECT_TRUE(has(s, State::passing_receive, State::retracting_empty, Reason::timeout));
    EXPECT_TRUE(has(s, State::retracting_empty, State::idle, Reason::retracted));
    EXPECT_FALSE(has(s, State::passing_receive, State::retracting_full, Reason::released));
    EXPECT_EQ(trial.world().measurements().hand, HandState::open);
    EXPECT_FALSE(trial.world().truth().holder == RodHolder::robot);
    EXPECT_LE(s.max_contact_force_n, 20.0);
  }
}

// People who give up the weight to the robot's lift (their support yields, docs/sim.md) but never
// let go: a 1 kg rod whose load moves to the robot as its hand sinks back looks released to both
// the let-go and the transfer rule; the release check's push down meets the person's arm, and
// every trial ends in the passing timeout.
TEST(SkillSafety, PeopleWhoGiveUpTheWeightButNeverLetGoAreNeverPulled) {
  int yielded = 0;
  for (std::size_t i = 0; i < 10; ++i) {
    TrialSpec spec = offer(i);
    spec.stages.front().human.hold_forever = true;
    spec.stages.front().human.support_yield_time = 0.3;
    spec.stages.front().rod.mass = 1.0;
    Trial trial(panda(), spec, parameters());
    const TrialSummary& s = trial.run();
    SCOPED_TRACE("offer " + std::to_string(i) + ": " + s.failure.value_or("success"));
    EXPECT_EQ(s.outcome.kind, FailureKind::passing_timeout);
    EXPECT_FALSE(has(s, State::passing_receive, State::retracting_full, Reason::released));
    EXPECT_EQ(trial.world().measurements().hand, HandState::open);
    EXPECT_LE(s.max_contact_force_n, 20.0);
    yielded += trial.world().human().weight_share() < 0.5 ? 1 : 0;
  }
  EXPECT_GE(yielded, 5);  // most of them gave the robot most of the weight
}

TEST(SkillSafety, APersonWhoReleasesOnlyAtEightTenthsOfTheWeightIsNotPulled) {
  for (std::size_t i = 0; i < 5; ++i) {
    TrialSpec spec = offer(i);
    HumanParams& h = spec.stages.front().human;
    h.release_load_fraction = 0.8;
    h.release_confirm_time = 0.3;
    h.reaction_delay = 0.4;
    const TrialSummary s = run_trial(panda(), spec, parameters());
    SCOPED_TRACE("offer " + std::to_string(i) + ": " + s.failure.value_or("success"));
    // Never pulled, never above 20 N, and the handover succeeds.
    EXPECT_NE(s.outcome.kind, FailureKind::pulled_from_person);
    EXPECT_TRUE(s.success);
    EXPECT_LE(s.max_contact_force_n, 20.0);
  }
}

TEST(SkillSafety, APersonWhoHoldsOnForThreeSecondsIsWaitedFor) {
  TrialSpec spec = offer(0);
  spec.stages.front().human.hold_time = 3.0;
  Trial trial(panda(), spec, parameters());
  double released = -1.0, retract = -1.0;
  while (trial.step()) {
    if (released < 0.0 && trial.world().human().release_time() >= 0.0) released = trial.time();
    if (retract < 0.0 && trial.skill().state() == State::retracting_full) retract = trial.time();
  }
  const TrialSummary& s = trial.finish();
  EXPECT_TRUE(s.success) << s.failure.value_or("");
  ASSERT_GT(released, 0.0);
  ASSERT_GT(retract, 0.0);
  EXPECT_GE(retract, released);
  EXPECT_LE(s.max_contact_force_n, 20.0);
}

TEST(SkillSafety, AOneKilogramRodIsEstimatedWithinTenPercentAndNotReleasedEarly) {
  TrialSpec spec = offer(1);
  spec.stages.front().rod.mass = 1.0;  // five times the skill's prior (0.2 kg)
  spec.stages.front().human.stiffness = 800.0;
  Trial trial(panda(), spec, parameters());
  double released = -1.0, retract = -1.0, mass = 0.0;
  while (trial.step()) {
    if (released < 0.0 && trial.world().human().release_time() >= 0.0) released = trial.time();
    if (retract < 0.0 && trial.skill().state() == State::retracting_full) {
      retract = trial.time();
      mass = trial.skill().object_mass();
    }
  }
  const TrialSummary& s = trial.finish();
  EXPECT_TRUE(s.success) << s.failure.value_or("");
  ASSERT_GT(retract, 0.0);
  EXPECT_GE(retract, released);
  EXPECT_NEAR(mass, 1.0, 0.1);
  EXPECT_LE(s.max_contact_force_n, 20.0);
}

TEST(SkillSafety, ARodWithdrawnDuringPassingIsFollowed) {
  // The person withdraws while the hand closes, then offers again: the hand opens, the skill
  // goes back to idle and reaches again, instead of waiting closed on nothing. The hand closing
  // on contact (the paper's): closing ahead of the contact, it has closed as passing starts.
  TrialSpec spec = offer(2);
  handover::Parameters params = parameters();
  params.grasp.anticipate = false;
  Trial probe(panda(), spec, params);
  double contact = -1.0;
  while (probe.step() && contact < 0.0) {
    if (probe.skill().state() == State::passing_receive) contact = probe.time();
  }
  ASSERT_GT(contact, 0.0);
  HumanParams& h = spec.stages.front().human;
  h.intent_break_time = contact + 0.3;
  h.reoffer_time = contact + 2.5;
  h.reoffer_position = h.offer_position;
  h.reoffer_orientation = h.offer_orientation;
  const TrialSummary s = run_trial(panda(), spec, params);
  EXPECT_TRUE(has(s, State::passing_receive, State::idle, Reason::object_withdrawn));
  const auto withdrawn =
      std::find_if(s.transitions.begin(), s.transitions.end(),
                   [](const auto& tr) { return tr.reason == Reason::object_withdrawn; });
  ASSERT_NE(withdrawn, s.transitions.end());
  EXPECT_LT(withdrawn->t - h.intent_break_time, 1.0);
  EXPECT_TRUE(s.success) << s.failure.value_or("");
}

TEST(SkillSafety, ANoisyTrackerDoesNotMakeTheSkillChatter) {
  TrialSpec spec = offer(3);
  spec.stages.front().tracker.position_noise = 0.05;
  const TrialSummary s = run_trial(panda(), spec, parameters());
  std::size_t intent = 0;
  for (const auto& tr : s.transitions) {
    if (tr.reason == Reason::object_entered_workspace || tr.reason == Reason::object_left_workspace)
      ++intent;
  }
  EXPECT_LE(intent, 3u);
  EXPECT_NE(s.outcome.kind, FailureKind::collision_robot_person) << s.failure.value_or("");
}

}  // namespace
}  // namespace baton::sim
