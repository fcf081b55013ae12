#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "baton/error.hpp"
#include "baton/handover/parameters.hpp"
#include "baton/model/robot_model.hpp"
#include "baton/sim/recorder.hpp"
#include "baton/sim/trial.hpp"
#include "baton/sim/world.hpp"
#include "passing_impedance.hpp"
#include "support/allocation_counter.hpp"
#include "support/expect_error.hpp"
#include "support/unrestartable_world.hpp"

namespace baton::sim {
namespace {

using expr::Vector3;
using handover::Reason;
using handover::State;

const std::filesystem::path kModels = std::filesystem::path(BATON_SOURCE_DIR) / "models";

const model::RobotModel& panda() {
  static const model::RobotModel model = model::RobotModel::panda(kModels);
  return model;
}

handover::Parameters parameters(bool robot_to_human = true) {
  handover::Parameters params;
  params.robot_to_human = robot_to_human;
  return params;
}

TrialSpec scenario(const std::string& file) {
  return load_trial(kModels / "scenarios" / file);
}

TrialSpec demo_spec() {
  return scenario("demo_fig7.yaml");
}

const TrialSummary& demo_summary() {
  static const TrialSummary summary = run_trial(panda(), demo_spec(), parameters());
  return summary;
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
  // A retraction the person resisted goes back to passing and releases again: such a detour
  // (retracting → passing, resisted; passing → retracting, released) is the skill not pulling,
  // and is left out of the Fig. 7 sequence.
  std::vector<TransitionRecord> sequence;
  for (std::size_t i = 0; i < s.transitions.size(); ++i) {
    const TransitionRecord& tr = s.transitions[i];
    if (tr.reason == Reason::resisted) {
      ASSERT_EQ(tr.from, State::retracting_full) << i;
      ASSERT_LT(i + 1, s.transitions.size());
      EXPECT_EQ(s.transitions[i + 1].reason, Reason::released) << i;
      ++i;  // the retraction that follows is already in the sequence
      continue;
    }
    sequence.push_back(tr);
  }
  ASSERT_EQ(sequence.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(sequence[i].from, expected[i].from) << i;
    EXPECT_EQ(sequence[i].to, expected[i].to) << i;
    EXPECT_EQ(sequence[i].reason, expected[i].reason) << i;
    if (i > 0) {
      EXPECT_GE(sequence[i].t, sequence[i - 1].t);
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
  // (a retraction the person resisted does not end it: the last start into retracting with the
  // object does).
  double reach = -1.0, retract = -1.0, present = -1.0, taken = -1.0;
  for (const TransitionRecord& tr : s.transitions) {
    if (tr.to == State::reaching) reach = tr.t;
    if (tr.from == State::passing_receive && tr.to == State::retracting_full) retract = tr.t;
    if (tr.to == State::presenting) present = tr.t;
    if (tr.to == State::retracting_empty && tr.reason == Reason::taken) taken = tr.t;
  }
  ASSERT_GE(reach, 0.0);
  ASSERT_GT(retract, reach);
  EXPECT_DOUBLE_EQ(*s.handover_time_s, retract - reach);
  EXPECT_GT(*s.handover_time_s, 0.5);
  EXPECT_LT(*s.handover_time_s, 10.0);
  ASSERT_TRUE(s.give_time_s);
  EXPECT_DOUBLE_EQ(*s.give_time_s, taken - present);
}

TEST(Trial, HandoverPhasesSplitTheHandoverTime) {
  const TrialSummary& s = demo_summary();
  ASSERT_TRUE(s.handover_time_s && s.handover_phases);
  const HandoverPhases& p = *s.handover_phases;
  EXPECT_NEAR(p.reach_s + p.closing_s + p.holding_s + p.release_s, *s.handover_time_s, 1e-9);
  // The reach ends at the contact transition of the last approach.
  double reach = -1.0, contact = -1.0;
  for (const TransitionRecord& tr : s.transitions) {
    if (tr.to == State::reaching) reach = tr.t;
    if (tr.from == State::reaching && tr.to == State::passing_receive) contact = tr.t;
  }
  EXPECT_NEAR(p.reach_s, contact - reach, 1e-9);
  EXPECT_GT(p.holding_s, 0.0);  // both held the rod before the person let go
  EXPECT_GT(p.release_s, 0.0);  // the release is detected after the let-go
  EXPECT_GT(s.speed_at_contact_mps, 0.0);
  EXPECT_LE(s.speed_at_contact_mps, s.peak_approach_speed_mps);
  const std::string json = summary_json(s);
  for (const char* key : {"\"handover_phases_s\"", "\"closing\"", "\"speed_at_contact_mps\""}) {
    EXPECT_NE(json.find(key), std::string::npos) << key;
  }
}

// A nominal offer: the hand starts pre-shaping well before the palm touches the rod (timed from
// the predicted time to contact) and needs only the rest of its closing after it; with the
// paper's close on contact it starts at the contact and takes the hand's whole closing time.
struct GraspTiming {
  double close_command = -1.0, contact = -1.0, closed = -1.0;
  bool opened_before_contact = false;  // an open command after the first close, before contact
  TrialSummary summary;
};
GraspTiming grasp_timing(const handover::Parameters& params) {
  Trial trial(panda(), scenario("giver_default.yaml"), params);
  GraspTiming g;
  while (trial.step()) {
    if (trial.stage() > 0) continue;
    const double t = trial.time();
    const Truth& truth = trial.world().truth();
    if (g.close_command < 0.0 && trial.output().hand == handover::HandCommand::close) {
      g.close_command = t;
    }
    g.opened_before_contact =
        g.opened_before_contact || (g.close_command >= 0.0 && g.contact < 0.0 &&
                                    trial.output().hand == handover::HandCommand::open);
    if (g.contact < 0.0 && truth.holder == RodHolder::human && truth.contact_force > 0.1) {
      g.contact = t;
    }
    if (g.closed < 0.0 && trial.world().measurements().hand == handover::HandState::closed) {
      g.closed = t;
    }
  }
  g.summary = trial.finish();
  return g;
}

TEST(Trial, AnticipatedClosingPreShapesBeforeContactAndClosesTheRestAfterIt) {
  handover::Parameters anticipating = parameters(false);
  anticipating.approach.shaped = true;
  anticipating.grasp.anticipate = true;
  const GraspTiming g = grasp_timing(anticipating);
  ASSERT_TRUE(g.summary.success) << g.summary.failure.value_or("");
  EXPECT_EQ(g.summary.failed_grasps, 0u);
  // Close, hold at the entry closure, close on the rod: the fingers never open to wait.
  EXPECT_FALSE(g.opened_before_contact);
  EXPECT_EQ(g.summary.hand_command_changes, 3u);
  ASSERT_GE(g.close_command, 0.0);
  ASSERT_GE(g.contact, 0.0);
  ASSERT_GE(g.closed, 0.0);
  // The fingers stop at the entry closure until the palm has the rod (a rod 2 cm thick: the
  // world's fingers would push it out beyond it), so the closing ends the rest of the 1 s after
  // the palm's arrival, not before it.
  const double entry = anticipating.grasp.entry_closure(anticipating.avoidance.rod_radius, 0.0);
  EXPECT_LT(g.close_command, g.contact - 0.3);
  EXPECT_GT(g.closed, g.contact);
  EXPECT_LE(g.closed - g.contact, 1.0 - entry + 0.1);
  ASSERT_TRUE(g.summary.handover_phases);
  EXPECT_LE(g.summary.handover_phases->closing_s, 1.0 - entry + 0.1);

  handover::Parameters paper = parameters(false);
  paper.grasp.anticipate = false;
  const GraspTiming p = grasp_timing(paper);
  ASSERT_TRUE(p.summary.success) << p.summary.failure.value_or("");
  EXPECT_GT(p.close_command, p.contact);
  EXPECT_NEAR(p.closed - p.close_command, 1.0, 0.01);  // the hand's closing time
  ASSERT_TRUE(p.summary.handover_phases);
  EXPECT_GT(p.summary.handover_phases->closing_s, 0.9);
}

// A fast offer (the person's reach in 0.3 s): the approach is shaped by the proximity to the rod,
// so the tool is at most 0.25 m/s within 10 cm of the person's hand and 0.15 m/s at contact; the
// standoff's fixed time held back near the person's hand (approach.hand_limit) keeps the first;
// without either it is faster there.
TEST(Trial, TheSpeedLimitsNearThePersonsHandHoldOnAFastOffer) {
  TrialSpec spec = scenario("giver_default.yaml");
  for (Scenario& stage : spec.stages)
    stage.human.reach_duration = 0.3;
  handover::Parameters shaped = parameters(false);
  shaped.approach.shaped = true;
  const TrialSummary s = run_trial(panda(), spec, shaped);
  ASSERT_TRUE(s.success) << s.failure.value_or("");
  EXPECT_GT(s.peak_approach_speed_mps, 0.5);
  EXPECT_LE(s.peak_speed_near_hand_mps, 0.25);
  EXPECT_GT(s.speed_at_contact_mps, 0.0);
  EXPECT_LE(s.speed_at_contact_mps, 0.15);

  handover::Parameters held = parameters(false);
  held.approach.hand_limit = true;
  const TrialSummary d = run_trial(panda(), spec, held);
  ASSERT_TRUE(d.success) << d.failure.value_or("");
  EXPECT_LE(d.peak_speed_near_hand_mps, 0.25);

  handover::Parameters unshaped = parameters(false);
  unshaped.approach.shaped = false;
  unshaped.grasp.anticipate = false;
  const TrialSummary u = run_trial(panda(), spec, unshaped);
  EXPECT_GT(std::max(u.peak_speed_near_hand_mps - 0.25, u.speed_at_contact_mps - 0.15), 0.0);
}

TEST(Trial, SameSeedSameSummaryDifferentSeedDifferentRun) {
  const TrialSummary again = run_trial(panda(), demo_spec(), parameters());
  EXPECT_EQ(summary_json(again), summary_json(demo_summary()));
  TrialSpec other = demo_spec();
  set_seed(other, 8);
  EXPECT_EQ(other.stages.back().seed, 8u);
  const TrialSummary different = run_trial(panda(), other, parameters());
  EXPECT_NE(summary_json(different), summary_json(demo_summary()));
}

TEST(Trial, HumanToRobotOnlyEndsAfterTheRetraction) {
  const TrialSummary s = run_trial(panda(), scenario("giver_default.yaml"), parameters(false));
  ASSERT_TRUE(s.success) << s.failure.value_or("");
  EXPECT_FALSE(s.bidirectional);
  ASSERT_FALSE(s.transitions.empty());
  EXPECT_EQ(s.transitions.back().from, State::retracting_full);
  EXPECT_EQ(s.transitions.back().to, State::idle);
}

TEST(Trial, PersonWhoNeverLetsGoIsAPassingTimeoutNeverPulled) {
  // The hand closes and F_des lifts, but the person holds on: the release test never passes
  // (the load does not transfer), the robot never moves its hand away while the person holds,
  // and after passing_timeout it opens its hand and retracts empty.
  const TrialSummary s = run_trial(panda(), scenario("giver_hold_forever.yaml"), parameters());
  EXPECT_FALSE(s.success);
  ASSERT_TRUE(s.failure);
  EXPECT_EQ(s.outcome.kind, FailureKind::passing_timeout) << *s.failure;
  EXPECT_LE(s.max_contact_force_n, 20.0);
  EXPECT_FALSE(s.retracted);
  const auto timeout = std::find_if(s.transitions.begin(), s.transitions.end(),
                                    [](const auto& tr) { return tr.reason == Reason::timeout; });
  ASSERT_NE(timeout, s.transitions.end());
  EXPECT_EQ(timeout->from, State::passing_receive);
  EXPECT_EQ(timeout->to, State::retracting_empty);
  const auto contact = std::find_if(s.transitions.begin(), s.transitions.end(),
                                    [](const auto& tr) { return tr.to == State::passing_receive; });
  ASSERT_NE(contact, s.transitions.end());
  EXPECT_NEAR(timeout->t - contact->t, handover::Parameters{}.passing_timeout, 2e-3);
}

// The skill closing the hand on contact (the paper's; the anticipated grasp closes it during the
// approach, and there is no closing in contact to let go in).
handover::Parameters closing_on_contact() {
  handover::Parameters p = parameters(false);
  p.grasp.anticipate = false;
  return p;
}

// The time the skill commands the hand to close (enters passing) in `spec`, closing on contact.
double closing_start(const TrialSpec& spec) {
  const TrialSummary s = run_trial(panda(), spec, closing_on_contact());
  for (const TransitionRecord& tr : s.transitions) {
    if (tr.to == State::passing_receive) return tr.t;
  }
  return -1.0;
}

TEST(Trial, APersonWhoLetsGoDuringTheClosingDropsTheRod) {
  TrialSpec spec = scenario("giver_default.yaml");
  const double closing = closing_start(spec);
  ASSERT_GT(closing, 0.0);
  // Half-way through the hand's 1 s closing: the rod falls out of the closing hand.
  spec.stages.front().human.let_go_time = closing + 0.5;
  const TrialSummary s = run_trial(panda(), spec, closing_on_contact());
  ASSERT_TRUE(s.failure);
  EXPECT_EQ(s.outcome.kind, FailureKind::dropped) << *s.failure;
  EXPECT_GT(s.outcome.time, closing + 0.5);
  EXPECT_LT(s.outcome.time, closing + 1.5);
  EXPECT_EQ(s.failure->rfind("dropped: the rod landed on the table", 0), 0u) << *s.failure;
  // Letting go before the robot's hand is there is the person's drop, not the robot's failure.
  spec.stages.front().human.let_go_time = spec.stages.front().human.start_time + 0.9;
  const TrialSummary early = run_trial(panda(), spec, closing_on_contact());
  EXPECT_EQ(early.outcome.kind, FailureKind::dropped_by_person) << early.failure.value_or("");
  EXPECT_TRUE(excluded(early.outcome.kind));
}

TEST(Trial, ASlowCautiousPersonIsPulledExactlyWhenTheTruthSaysSo) {
  // A release rule unlike the skill's: lets go once the load they carry is down to 0.8 m g (as
  // soon as the robot takes a fifth of the weight), sustained 0.3 s, after a 0.4 s reaction,
  // opening over 0.2 s. The world's verdict must agree with the truth, whichever it is: the
  // person's grip on the rod more than 2 cm from where their arm's target puts it, or the robot
  // retracting, while the person held it with more than 2 N.
  TrialSpec spec = scenario("giver_default.yaml");
  HumanParams& h = spec.stages.front().human;
  h.release_load_fraction = 0.8;
  h.release_confirm_time = 0.3;
  h.reaction_delay = 0.4;
  h.release_duration = 0.2;
  Trial trial(panda(), spec, parameters(false));
  bool pulled = false;
  double pulled_at = -1.0;
  while (trial.step()) {
    const Truth& tr = trial.world().truth();
    if (tr.holder != RodHolder::both) continue;
    const Human& person = trial.world().human();
    const double offset =
        (person.grip_point(person.target()) - person.grip_point(tr.object)).norm();
    const bool away = offset > 0.02 || trial.skill().state() == State::retracting_full;
    if (!pulled && away && tr.human_force.norm() > 2.0) {
      pulled = true;
      pulled_at = trial.time();
    }
  }
  const TrialSummary& s = trial.finish();
  EXPECT_EQ(s.outcome.kind == FailureKind::pulled_from_person, pulled) << s.failure.value_or("");
  if (pulled) {
    EXPECT_NEAR(s.outcome.time, pulled_at, 1e-9);
  } else {
    EXPECT_TRUE(s.success) << s.failure.value_or("");
  }
}

TEST(Trial, AMissedGraspIsNamedAsSuchNotAsThePassingTimeout) {
  // The hand closes outside its capture region: it holds nothing, the release test sees no load
  // (the robot does not retract with an empty hand) and the passing timeout follows; the cause is
  // the missed grasp.
  TrialSpec spec = scenario("giver_default.yaml");
  // No capture region: every closing misses (2 mm was enough to miss until the avoidance rows
  // changed the final approach, which now ends within it).
  spec.stages.front().hand.capture_radius = 0.0;
  const TrialSummary s = run_trial(panda(), spec, parameters(false));
  EXPECT_FALSE(s.success);
  ASSERT_TRUE(s.failure);
  EXPECT_EQ(s.failure->rfind("not grasped: the hand closed 1 time(s)", 0), 0u) << *s.failure;
  EXPECT_FALSE(s.grasped);
  EXPECT_TRUE(std::any_of(s.transitions.begin(), s.transitions.end(),
                          [](const auto& tr) { return tr.reason == Reason::timeout; }));
}

TEST(Trial, PassingHasTheStiffnessOfEquation15InTheWorld) {
  // A person who holds on: once the lift is in, robot and person settle where the admittance of
  // eq. 11 balances the pose rows of eq. 9, F − F_des = K_eq,f (p_target − p_tf) (eq. 13–15 with
  // docs/conventions.md §3's sign), K_eq,z = 170 N/m. Measured in the simulated world: filtered,
  // bias-tared wrench estimate against the true tool pose, averaged over the last second before the
  // timeout. The lift's ramp and its probes (docs/handover.md) change the weight expected while
  // the person holds on, so the pose never settles: they are off here, to measure the passing
  // phase's stiffness itself. The deflection is taken from where passing captured its target,
  // which is the equilibrium's reference only for a tool at rest there: the hand closing on
  // contact, as in the paper. With the anticipated grasp passing starts as the hand reports
  // closed, the tool still moving at about 0.1 m/s, and the settled pose was 0.8 mm off that
  // reference in z (183 N/m; the wrench estimate's own error on the final approach, −0.01 N,
  // does not explain it); the per-axis fit below, whose constant term absorbs the reference,
  // measured eq. 15 with it (170.6 N/m).
  handover::Parameters params = parameters();
  params.approach.shaped = false;
  params.grasp.anticipate = false;
  params.release.lift_rate = 0.0;
  params.release.probe_time = 10.0;  // longer than the passing timeout
  Trial trial(panda(), scenario("giver_hold_forever.yaml"), params);
  std::optional<double> contact_at;
  Vector3 p_target = Vector3::Zero();
  Vector3 force_sum = Vector3::Zero(), deflection_sum = Vector3::Zero();
  Vector3 desired_sum = Vector3::Zero();
  int samples = 0;
  while (trial.step()) {
    const double t = trial.time();
    if (!contact_at && trial.skill().state() == State::passing_receive) {
      contact_at = t;
      p_target = trial.world().truth().tool.p;
    }
    if (contact_at && t > *contact_at + params.passing_timeout - 1.0 &&
        trial.skill().state() == State::passing_receive) {
      force_sum += trial.output().contact_force;
      desired_sum += trial.output().desired_force;
      deflection_sum += p_target - trial.world().truth().tool.p;
      ++samples;
    }
  }
  ASSERT_TRUE(contact_at);
  ASSERT_GT(samples, 900);
  const Vector3 force = force_sum / samples, deflection = deflection_sum / samples;
  const Vector3 k_eq = params.passing.equivalent_stiffness_force();
  // F_des as the skill applies it (s·F_des, s ramped in once the hand has closed).
  const double lifted = desired_sum.z() / samples;
  // The person resists the lift: the hand rose (deflection < 0) by about (10 N − F_z)/170 N/m.
  ASSERT_LT(deflection.z(), -0.005) << deflection.transpose();
  EXPECT_NEAR((force.z() - lifted) / deflection.z(), k_eq.z(), 0.05 * k_eq.z())
      << "F " << force.transpose() << " N, deflection " << deflection.transpose() << " m";
}

TEST(Trial, PassingIsTheImpedanceOfEquation15PerAxis) {
  // A person who holds on and whose hand drifts slowly (passing_impedance.hpp): per axis, the
  // stiffness of eq. 15 and the damping D_eq,f of the same weighted least squares, within 10 %.
  handover::Parameters params;
  const PassingImpedance fit =
      passing_impedance(panda(), kModels, params, kinematic_world_factory());
  expect_equation15("kinematic", fit, params.passing);
  // Passing entered as the anticipated grasp closes, the tool still moving.
  params.approach.shaped = true;
  params.grasp.anticipate = true;
  params.grasp.axial_tolerance = 0.03;
  const PassingImpedance anticipated =
      passing_impedance(panda(), kModels, params, kinematic_world_factory());
  expect_equation15("kinematic, anticipated", anticipated, params.passing);
}

TEST(Trial, GivingHoldsTheHandWhereTheReceiverTookIt) {
  // Robot-to-human: no lift (F_des is not applied), and once the hand opens the object's weight
  // is no longer expected, so the hand neither rises with F_des nor reacts to the weight leaving.
  Trial trial(panda(), demo_spec(), parameters());
  std::optional<double> z0;
  double lowest = 0.0, highest = 0.0;
  while (trial.step()) {
    if (trial.skill().state() != State::passing_give) continue;
    const double z = trial.world().truth().tool.p.z();
    if (!z0) z0 = z;
    lowest = std::min(lowest, z - *z0);
    highest = std::max(highest, z - *z0);
  }
  ASSERT_TRUE(z0);
  ASSERT_TRUE(trial.finish().success) << trial.summary().failure.value_or("");
  EXPECT_LT(highest, 0.01);
  EXPECT_GT(lowest, -0.01);
}

TEST(Trial, ApproachFromTheReadyPoseTurnsThePalmToTheRod) {
  // giver_default starts at the Panda's ready pose (palm down): the closest member of the rod's
  // symmetric family would turn the back of the hand to the rod; the approach cone keeps the palm
  // facing the direction of travel.
  const TrialSummary s = run_trial(panda(), scenario("giver_default.yaml"), parameters());
  ASSERT_TRUE(s.success) << s.failure.value_or("");
  EXPECT_TRUE(s.collisions.empty());
  EXPECT_TRUE(s.grasped && s.retracted && s.taken);
}

TEST(Trial, ThePapersReachingFromTheReadyPoseHitsTheRod) {
  // Eq. 7–8 as in the paper: the rotation about the rod's axis free, the goal the closest member
  // of the family, a linear profile. From the ready pose that approaches with the back of the
  // hand, and the rod strikes it — the paper's collision failures (§4.2).
  handover::Parameters paper = parameters();
  paper.reaching = handover::ReachingParameters::paper();
  const TrialSummary s = run_trial(panda(), scenario("giver_default.yaml"), paper);
  EXPECT_FALSE(s.success);
  ASSERT_TRUE(s.failure);
  EXPECT_EQ(s.failure->rfind("collision: rod_", 0), 0u) << *s.failure;
  ASSERT_EQ(s.collisions.size(), 1u);
}

TEST(Trial, LostObjectIsATimeout) {
  // The tracker loses the rod for good during the approach: the robot gives up and waits.
  TrialSpec spec = trial_from_string(R"(
name: lost
duration: 6.0
human: {role: giver, offer_position: [0.55, 0.0, 0.40]}
tracker: {dropout_rate: 0.0, dropouts: [[1.0, 100.0]]}
)");
  // Lost at 0.9 m/s, 13 cm short of the offer: not reached for blind, also by the faster shaped
  // approach (it did, into the person's hand: collision at 1.84 s).
  handover::Parameters shaped = parameters();
  shaped.approach.shaped = true;
  shaped.grasp.anticipate = true;
  shaped.grasp.axial_tolerance = 0.03;
  for (const handover::Parameters& params : {parameters(), shaped}) {
    const TrialSummary s = run_trial(panda(), spec, params);
    EXPECT_FALSE(s.success);
    ASSERT_TRUE(s.failure);
    EXPECT_EQ(s.failure->rfind("timeout:", 0), 0u) << *s.failure;
    EXPECT_FALSE(s.grasped);
  }
}

TEST(Trial, RecordingOffAllocatesNothingPerCycle) {
  Trial trial(panda(), scenario("giver_default.yaml"), parameters(false));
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

// The kinematic world as a world that cannot be restarted (as the MuJoCo world): a trial then
// builds each later stage's world when the stage starts, as it did before it built them at setup.
using Unrestartable = test::Unrestartable<World>;

// The demo (giver, then receiver) with the receiver's world built at setup and restarted at the
// switch: cycle for cycle what building it at the switch gives (the measurements, the truth, the
// summary), and no allocation on any cycle, the switch's included.
TEST(Trial, ALaterStagesWorldBuiltAtSetupRunsAsOneBuiltAtTheSwitch) {
  Trial prebuilt(panda(), demo_spec(), parameters());
  Trial built(panda(), demo_spec(), parameters(),
              [](std::shared_ptr<const model::RobotModel> model, const Scenario& scenario) {
                return std::make_unique<Unrestartable>(std::move(model), scenario);
              });
  std::uint64_t cycles = 0, allocations = 0, differing = 0, built_allocations = 0;
  for (bool more = true; more;) {
    baton::testing::AllocationCounter counter;
    more = prebuilt.step(nullptr);
    allocations += counter.count();
    baton::testing::AllocationCounter other;
    const bool built_more = built.step(nullptr);
    built_allocations += other.count();
    ++cycles;
    const Measurements& a = prebuilt.world().measurements();
    const Measurements& b = built.world().measurements();
    if (built_more != more || prebuilt.stage() != built.stage() || a.time != b.time || a.q != b.q ||
        a.wrench.force != b.wrench.force || a.object.pose.p != b.object.pose.p ||
        prebuilt.world().truth().object.p != built.world().truth().object.p ||
        prebuilt.output().joint_velocity != built.output().joint_velocity) {
      ++differing;
    }
  }
  EXPECT_EQ(differing, 0u);
  EXPECT_EQ(prebuilt.stage(), 1u);  // the receiver stage ran
  EXPECT_GT(cycles, 10000u);
  EXPECT_EQ(allocations, 0u);
  EXPECT_GT(built_allocations, 0u);  // the unrestartable world is built at the switch
  const TrialSummary& s = prebuilt.finish();
  const TrialSummary& r = built.finish();
  ASSERT_TRUE(s.success) << s.failure.value_or("");
  EXPECT_EQ(summary_json(s), summary_json(r));
}

TEST(Trial, RecordingOnWritesOneRowPerCycleWithoutAllocating) {
  const auto file = std::filesystem::temp_directory_path() / "baton_test_trial.csv";
  Trial trial(panda(), scenario("giver_default.yaml"), parameters(false));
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

// A recording that reaches its size limit stops, and close() reports it and leaves no file (the
// limit is kMaxRecordingBytes by default; 64 KiB here, about 70 rows of a 5000-cycle trial).
TEST(Trial, ARecordingBeyondItsLimitIsAnErrorAndNoFile) {
  const auto dir = std::filesystem::temp_directory_path() / "baton_test_recording_limit";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const auto file = dir / "trial.csv";
  Trial trial(panda(), scenario("giver_default.yaml"), parameters(false));
  Recorder recorder(file, 64 * 1024);
  while (trial.step(&recorder)) {
  }
  EXPECT_LT(recorder.rows(), trial.finish().cycles);
  const std::string message = test::error_of([&] { recorder.close(); });
  EXPECT_NE(message.find("reached its limit of 65536 bytes"), std::string::npos) << message;
  EXPECT_NE(message.find(file.string()), std::string::npos) << message;
  EXPECT_TRUE(std::filesystem::is_empty(dir)) << "a half-written recording was left in " << dir;
  std::filesystem::remove_all(dir);
}

TEST(Trial, BadFilesNameFileAndKey) {
  const std::string unknown = test::error_of([] {
    trial_from_string("name: x\nstages:\n  - human: {role: giver, stifness: 400}\n", "t.yaml");
  });
  EXPECT_NE(unknown.find("t.yaml"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("stages[0]"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("human.stifness"), std::string::npos) << unknown;
  const std::string top = test::error_of([] { trial_from_string("stages: []\n", "t.yaml"); });
  EXPECT_NE(top.find("'stages'"), std::string::npos) << top;
  const std::string extra = test::error_of(
      [] { trial_from_string("stagez: 1\nstages:\n  - human: {role: giver}\n", "t.yaml"); });
  EXPECT_NE(extra.find("'stagez'"), std::string::npos) << extra;
  const std::string order =
      test::error_of([] { trial_from_string("stages:\n  - human: {role: receiver}\n", "t.yaml"); });
  EXPECT_NE(order.find("giver"), std::string::npos) << order;
  const std::string missing = test::error_of([] { load_trial("/nonexistent/trial.yaml"); });
  EXPECT_NE(missing.find("/nonexistent/trial.yaml"), std::string::npos) << missing;
  const std::string params =
      test::error_of([] { handover::parse_parameters("contact_treshold: 1.0\n", "p.yaml"); });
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
