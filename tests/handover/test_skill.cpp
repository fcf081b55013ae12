// The handover state machine on the kinematic Panda with scripted measurements.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <numbers>
#include <random>

#include "baton/error.hpp"
#include "baton/handover/skill.hpp"
#include "support/allocation_counter.hpp"

namespace baton::handover {
namespace {

using expr::Frame;
using expr::Vector3;

const std::filesystem::path kModels = std::filesystem::path(BATON_SOURCE_DIR) / "models";
constexpr double kDt = 1e-3;

// The skill's parameters for the harness, whose measured wrench has no inertial term: the skill
// predicts none (hand_mass 0; the hand's weight is in the tared free-hand wrench).
Parameters harness_parameters(bool anticipate = false) {
  Parameters p;
  p.hand_mass = 0.0;
  p.approach.shaped = anticipate;  // the shaped approach and the hand closing ahead of contact
  p.grasp.anticipate = anticipate;
  return p;
}

// A kinematic robot, a scripted person and sensors; the test decides the measured wrench.
class Harness {
 public:
  explicit Harness(bool anticipate = false) : Harness(harness_parameters(anticipate)) {}
  explicit Harness(const Parameters& parameters)
      : panda_(model::RobotModel::panda(kModels)), skill_(panda_, parameters) {
    input_.q = Parameters{}.rest_configuration;
    poses_.resize(static_cast<std::size_t>(panda_.num_links()));
    tool_link_ = static_cast<std::size_t>(panda_.link_index("panda_grasp_centre"));
    panda_.forward_kinematics(input_.q, poses_);
    R_rest_ = poses_[tool_link_].R;
    skill_.reset(input_.q, 0.0);
    object_.p = Vector3(0.55, 0.15, 0.40);
    object_.R = Eigen::AngleAxisd(0.4, Vector3::UnitX()).toRotationMatrix();
  }

  // Runs until `done` or `seconds` pass; the object is `visible` at `object_`, the measured force
  // is the free-hand wrench plus `contact`.
  template <typename Done>
  bool run(double seconds, Done done) {
    const long steps = static_cast<long>(seconds / kDt);
    for (long k = 0; k < steps; ++k) {
      input_.time = t_;
      input_.object.pose = object_;
      input_.object.valid = visible;
      // The free-hand wrench is a bias fixed in the sensor's frame: it turns with the hand.
      panda_.forward_kinematics(input_.q, poses_);
      if (holding_object) object_.p = poses_[tool_link_].p;  // held: it moves with the hand
      input_.wrench.force = poses_[tool_link_].R * R_rest_.transpose() * free_wrench + contact +
                            (holding_object ? Vector3(0, 0, object_mass * 9.81) : Vector3::Zero()) +
                            spring();
      input_.wrench.moment = Vector3::Zero();
      // The hand follows its command within a second, and stays where it is under hold.
      const SkillOutput& out = skill_.step(input_);
      if (out.hand != HandCommand::hold) {
        hand_progress_ += (out.hand == HandCommand::close ? kDt : -kDt);
      }
      hand_progress_ = std::clamp(hand_progress_, 0.0, 1.0);
      input_.hand = hand_progress_ >= 1.0            ? HandState::closed
                    : hand_progress_ <= 0.0          ? HandState::open
                    : out.hand == HandCommand::close ? HandState::closing
                    : out.hand == HandCommand::hold  ? HandState::stopped
                                                     : HandState::opening;
      input_.q += out.joint_velocity * kDt;
      t_ += kDt;
      if (done(out)) return true;
    }
    return false;
  }
  // The person offers the object: it is seen outside the workspace for 20 ms, then at
  // `object_` (an object first seen inside it is not an offer until it moves, skill.hpp).
  void offer() {
    const Vector3 at = object_.p;
    object_.p = Vector3(0.95, 0.2, 0.4);  // 0.97 m from the shoulder
    visible = true;
    run(0.02, [](const SkillOutput&) { return false; });
    object_.p = at;
  }
  bool run_until(double seconds, State state) {
    return run(seconds, [&](const SkillOutput& o) { return o.state == state; });
  }
  // The person's spring force on the hand (tool() allocates: only when there is one).
  Vector3 spring() const {
    return person_stiffness > 0.0 ? Vector3(person_stiffness * (tool().p - person_anchor))
                                  : Vector3::Zero();
  }
  Frame tool() const { return panda_.link_pose("panda_grasp_centre", input_.q); }
  // The force the robot exerts on a rod its palm presses, `force` along the approach (x of {tf})
  // [N] (tool() allocates).
  Vector3 palm(double force) const { return force * tool().R.col(0); }

  model::RobotModel panda_;
  HandoverSkill skill_;
  RobotState input_;
  Frame object_;
  bool visible = false;
  bool holding_object = false;  // the robot carries the object's weight
  double object_mass = 0.2;     // [kg]
  // A person holding on: a spring of this stiffness [N/m] from the anchor to the hand.
  double person_stiffness = 0.0;
  Vector3 person_anchor = Vector3::Zero();
  Vector3 free_wrench = Vector3(1.5, -2.0, 4.0);  // bias at the rest pose: tared in idle
  Vector3 contact = Vector3::Zero();
  double t_ = 0.0;
  double hand_progress_ = 0.0;
  std::vector<Frame> poses_;
  std::size_t tool_link_ = 0;
  expr::Matrix3 R_rest_;
};

// The hand closed on the rod: the person holds on (a 400 N/m spring at the hand) while the hand
// closes and for `hold` [s], with no retraction meanwhile, then lets go and the robot carries the
// weight; the skill retracts within `release` [s].
void hold_then_let_go(Harness& h, double hold = 1.5, double release = 1.0) {
  h.person_anchor = h.tool().p;
  h.person_stiffness = 400.0;
  ASSERT_FALSE(h.run_until(hold, State::retracting_full));
  h.person_stiffness = 0.0;
  h.holding_object = true;
  ASSERT_TRUE(h.run_until(release, State::retracting_full));
}

TEST(HandoverSkill, FullBidirectionalSequence) {
  Harness h;
  ASSERT_FALSE(h.run_until(0.5, State::reaching));  // nothing offered: stays idle
  h.offer();
  ASSERT_TRUE(h.run_until(0.1, State::reaching));
  // The robot approaches the rod, aiming 1 cm past its axis (reaching.contact_depth); touching it
  // gives a contact force.
  ASSERT_TRUE(
      h.run(4.0, [&](const SkillOutput&) { return (h.tool().p - h.object_.p).norm() < 0.015; }));
  h.contact = h.palm(2.0) + Vector3(0.0, 0.0, 0.5);
  ASSERT_TRUE(h.run_until(0.5, State::passing_receive));
  EXPECT_EQ(h.skill_.step(h.input_).hand, HandCommand::close);
  // Hand closes (1 s); the person holds on (a spring at the hand), then lets go.
  h.contact = Vector3::Zero();
  ASSERT_NO_FATAL_FAILURE(hold_then_let_go(h));
  const double q7_released = h.input_.q[6];
  h.visible = false;
  ASSERT_TRUE(h.run_until(10.0, State::presenting));
  // The retract configuration, or it with joint 7 turned by π (the shorter turn; the rod upside
  // down): the retraction turned joint 7 by less than π/2 + 0.5 rad.
  Eigen::VectorXd turned = Parameters{}.retract_configuration;
  turned[6] += std::numbers::pi;
  EXPECT_LT(std::min((h.input_.q - Parameters{}.retract_configuration).norm(),
                     (h.input_.q - turned).norm()),
            1e-2);
  EXPECT_LT(std::abs(h.input_.q[6] - q7_released), std::numbers::pi / 2 + 0.5);
  const bool presented = h.run(4.0, [&](const SkillOutput&) {
    return (h.tool().p - Parameters{}.present_pose.p).norm() < 0.01;
  });
  ASSERT_TRUE(presented) << (h.tool().p - Parameters{}.present_pose.p).transpose() << " q "
                         << h.input_.q.transpose();
  // The person grasps (contact), then pulls: the robot opens, then retracts empty.
  h.contact = Vector3(1.5, 0.0, 0.0);
  ASSERT_TRUE(h.run_until(0.5, State::passing_give));
  h.contact = Vector3(6.0, 0.0, 0.0);
  ASSERT_TRUE(h.run(0.5, [&](const SkillOutput& o) { return o.hand == HandCommand::open; }));
  ASSERT_TRUE(h.run(1.5, [&](const SkillOutput&) { return h.input_.hand == HandState::open; }));
  h.holding_object = false;
  h.contact = Vector3::Zero();
  ASSERT_TRUE(h.run_until(1.0, State::retracting_empty));
  ASSERT_TRUE(h.run_until(6.0, State::idle));

  const auto transitions = h.skill_.transitions();
  const State expected[] = {State::reaching,   State::passing_receive, State::retracting_full,
                            State::presenting, State::passing_give,    State::retracting_empty,
                            State::idle};
  ASSERT_EQ(transitions.size(), std::size(expected));
  for (std::size_t i = 0; i < transitions.size(); ++i)
    EXPECT_EQ(transitions[i].to, expected[i]);
  EXPECT_EQ(transitions[0].reason, Reason::object_entered_workspace);
  EXPECT_EQ(transitions[1].reason, Reason::contact);
  EXPECT_EQ(transitions[2].reason, Reason::released);
  EXPECT_EQ(transitions[3].reason, Reason::retracted);
  EXPECT_EQ(transitions[5].reason, Reason::taken);
  for (std::size_t i = 1; i < transitions.size(); ++i)
    EXPECT_GT(transitions[i].t, transitions[i - 1].t);
}

// The sensor's bias is fixed in its frame and turns with the hand (5 N here). Tared in {tf}, it is
// not mistaken for the person resisting when the retraction turns the hand: no `resisted`, and the
// contact force stays small from the release to presenting.
TEST(HandoverSkill, ABiasTurningWithTheHandIsNotAResistingPerson) {
  Harness h;
  h.free_wrench = Vector3(3.0, -4.0, 0.0);
  h.offer();
  ASSERT_TRUE(h.run_until(0.2, State::reaching));
  ASSERT_TRUE(
      h.run(4.0, [&](const SkillOutput&) { return (h.tool().p - h.object_.p).norm() < 0.015; }));
  h.contact = h.palm(2.0) + Vector3(0.0, 0.0, 0.5);
  ASSERT_TRUE(h.run_until(0.5, State::passing_receive));
  h.contact = Vector3::Zero();
  h.holding_object = true;  // nobody holds it: the robot carries its weight once closed
  ASSERT_TRUE(h.run_until(3.0, State::retracting_full));
  const Frame released = h.tool();
  double largest = 0.0;
  h.visible = false;
  h.run(9.0, [&](const SkillOutput& o) {
    static int k = 0;
    if (k++ % 300 == 0)
      std::printf("DBG %.2f %d q %s z %.3f %.3f %.3f\n", h.t_, int(o.state),
                  ([&] {
                    std::string r;
                    for (int i = 0; i < 7; ++i)
                      r += std::to_string(h.input_.q[i]).substr(0, 6) + " ";
                    return r;
                  })()
                      .c_str(),
                  h.tool().R(0, 2), h.tool().R(1, 2), h.tool().R(2, 2));
    return false;
  });
  ASSERT_TRUE(h.run(10.0, [&](const SkillOutput& o) {
    largest = std::max(largest, o.contact_force.norm());
    return o.state != State::retracting_full;
  }));
  EXPECT_EQ(h.skill_.state(), State::presenting);
  // The hand turned by more than 30° on the way, which with a bias tared in {w} is a 2.6 N error.
  const double turned = Eigen::AngleAxisd(released.R.transpose() * h.tool().R).angle();
  EXPECT_GT(turned, 0.5);
  EXPECT_LT(largest, 1.5);
  for (const Transition& tr : h.skill_.transitions())
    EXPECT_NE(tr.reason, Reason::resisted);
}

TEST(HandoverSkill, InterruptedApproachReturnsToIdleAndReoffers) {
  Harness h;
  h.offer();
  ASSERT_TRUE(h.run_until(0.1, State::reaching));
  ASSERT_FALSE(h.run_until(0.4, State::idle));
  h.object_.p = Vector3(-0.3, 1.2, 0.4);  // taken out of the workspace (behind, far)
  // Decided on the 2 Hz-filtered position, outside by the hysteresis for 0.2 s.
  ASSERT_FALSE(h.run_until(0.2, State::idle));
  ASSERT_TRUE(h.run_until(0.4, State::idle));
  EXPECT_EQ(h.skill_.transitions().back().reason, Reason::object_left_workspace);
  h.object_.p = Vector3(0.5, -0.1, 0.45);
  ASSERT_TRUE(h.run_until(0.5, State::reaching));
}

// A rod held still within reach from the start (a person standing close with the rod at their
// side) is not an offer; moved 10 cm (the person reaches out with it), it is.
TEST(HandoverSkill, ARodHeldStillWithinReachIsNotAnOfferUntilItMoves) {
  Harness h;
  h.object_.p = Vector3(0.45, 0.1, 0.35);
  h.visible = true;
  ASSERT_FALSE(h.run_until(2.0, State::reaching));
  h.object_.p += Vector3(-0.04, 0.0, 0.04);  // 5.7 cm: still not an offer
  ASSERT_FALSE(h.run_until(1.0, State::reaching));
  h.object_.p += Vector3(-0.04, 0.0, 0.04);  // 11.3 cm from where it was first seen still
  ASSERT_TRUE(h.run_until(1.0, State::reaching));
}

TEST(HandoverSkill, LostTrackerReturnsToIdle) {
  Harness h;
  h.object_.p = Vector3(0.70, 0.25, 0.40);  // the tool 0.25 m away or more 0.55 s into the reach
  h.offer();
  ASSERT_TRUE(h.run_until(0.5, State::reaching));
  h.visible = false;
  ASSERT_FALSE(h.run_until(0.45, State::idle));  // short dropouts are ridden through
  // Still farther than reaching.lost_near_distance (0.25 m) from where it was last seen.
  ASSERT_GT((h.tool().p - h.object_.p).norm(), Parameters{}.object_lost_near_distance);
  ASSERT_TRUE(h.run_until(0.2, State::idle));
  EXPECT_EQ(h.skill_.transitions().back().reason, Reason::object_lost);
}

TEST(HandoverSkill, AnObjectHiddenByTheHandClosingInIsStillReachedAndTouched) {
  // The robot's own arm hides the rod from the tracker in the last 20 cm: the reach goes on
  // towards where it was last seen (reaching.lost_near_timeout), and touching it starts passing.
  Harness h;
  h.offer();
  ASSERT_TRUE(h.run_until(0.1, State::reaching));
  const double near = h.skill_.parameters().object_lost_near_distance;
  ASSERT_TRUE(
      h.run(4.0, [&](const SkillOutput&) { return (h.tool().p - h.object_.p).norm() < 0.2; }));
  ASSERT_LT(0.2, near);
  h.visible = false;
  bool idle = false;
  ASSERT_TRUE(h.run(4.0, [&](const SkillOutput& o) {
    idle = idle || o.state == State::idle;
    return (h.tool().p - h.object_.p).norm() < 0.015;
  }));
  EXPECT_FALSE(idle);
  h.contact = h.palm(2.0) + Vector3(0.0, 0.0, 0.5);
  EXPECT_TRUE(h.run_until(0.5, State::passing_receive));
}

TEST(HandoverSkill, AnObjectHiddenForTooLongIsGivenUpOnceAndReachedWhenSeenAgain) {
  // Hidden near the hand beyond reaching.lost_near_timeout: the skill goes idle and stays there
  // (the filter's last value of an unseen object is no offer) until the object is seen again.
  Harness h;
  h.offer();
  ASSERT_TRUE(h.run_until(0.1, State::reaching));
  ASSERT_TRUE(
      h.run(4.0, [&](const SkillOutput&) { return (h.tool().p - h.object_.p).norm() < 0.2; }));
  h.visible = false;
  const double timeout = h.skill_.parameters().object_lost_near_timeout;
  ASSERT_FALSE(h.run_until(timeout - 0.1, State::idle));
  ASSERT_TRUE(h.run_until(0.2, State::idle));
  EXPECT_EQ(h.skill_.transitions().back().reason, Reason::object_lost);
  const std::size_t transitions = h.skill_.transitions().size();
  EXPECT_FALSE(h.run_until(2.0, State::reaching));
  EXPECT_EQ(h.skill_.transitions().size(), transitions);  // no idle ↔ reaching chatter
  h.visible = true;
  EXPECT_TRUE(h.run_until(0.5, State::reaching));
}

// Offers the object and reaches until the tool is within 1.5 cm of it.
void reach_to_the_rod(Harness& h) {
  h.offer();
  ASSERT_TRUE(h.run_until(0.2, State::reaching));
  ASSERT_TRUE(
      h.run(4.0, [&](const SkillOutput&) { return (h.tool().p - h.object_.p).norm() < 0.015; }));
}

// Reaches the offered object and touches it: passing(receive) starts, the hand closes.
void reach_and_touch(Harness& h) {
  ASSERT_NO_FATAL_FAILURE(reach_to_the_rod(h));
  h.contact = h.palm(2.0);
  ASSERT_TRUE(h.run_until(0.5, State::passing_receive));
  h.contact = Vector3::Zero();
}

// A reading of the wrench's error past the contact threshold that points back against the
// approach (the robot pulling, not pressing) is not the rod in the palm: the fingers closed on it
// pushed the rod out of the hand with up to 23 N (`workspace-0555`, `-0856`: −1.1 to −1.3 N along
// x of {tf}, the true force 0). The same force along the approach is.
TEST(HandoverSkill, AForceAgainstTheApproachIsNotAContact) {
  Harness h;
  ASSERT_NO_FATAL_FAILURE(reach_to_the_rod(h));
  h.contact = h.palm(-1.5) + Vector3(0.0, 0.0, 0.3);
  EXPECT_FALSE(h.run(0.5, [](const SkillOutput& o) { return o.state != State::reaching; }));
  h.contact = h.palm(1.5) + Vector3(0.0, 0.0, 0.3);
  ASSERT_TRUE(h.run_until(0.1, State::passing_receive));
  EXPECT_EQ(h.skill_.transitions().back().reason, Reason::contact);
}

// The retraction with the object ends with the rod upright (its held end down) when the robot
// keeps it: a rod upside down in a two-finger grip pivots out of it under its weight's moment.
// Here that is the longer turn of joint 7; a robot that presents the rod next takes the shorter
// one, and the rod ends upside down.
TEST(HandoverSkill, TheRetractionWithTheObjectEndsWithTheRodUpright) {
  for (const bool presents : {false, true}) {
    SCOPED_TRACE(presents ? "presenting next" : "keeping it");
    Parameters p = harness_parameters();
    p.robot_to_human = presents;
    Harness h(p);
    reach_and_touch(h);
    ASSERT_NO_FATAL_FAILURE(hold_then_let_go(h));
    // The rod's axis in {tf}, fixed by the grasp.
    const Vector3 axis = h.tool().R.transpose() * h.object_.R.col(2);
    h.visible = false;
    ASSERT_TRUE(
        h.run(12.0, [&](const SkillOutput& o) { return o.state != State::retracting_full; }));
    const double up = (h.tool().R * axis).z();
    if (presents) {
      EXPECT_LT(up, -0.5);
    } else {
      EXPECT_GT(up, 0.5);
    }
  }
}

// After a missed grasp: the hand opens where it is — the tool stays within 5 mm until the hand
// reports open (1 s) — then the robot backs away until the hand is clear of the rod (farther than
// the tare distance, 8 cm, from the grasp point) and reaches again for the offer.
void expect_opens_in_place_then_reaches_again(Harness& h) {
  const Vector3 at = h.tool().p;
  const double from_rod = (at - h.object_.p).norm();
  EXPECT_EQ(h.skill_.step(h.input_).hand, HandCommand::open);
  double drift = 0.0;
  ASSERT_TRUE(h.run(1.5, [&](const SkillOutput&) {
    if (h.input_.hand != HandState::open) drift = std::max(drift, (h.tool().p - at).norm());
    return h.input_.hand == HandState::open;
  }));
  EXPECT_LT(drift, 0.005);
  ASSERT_TRUE(h.run_until(2.0, State::idle));  // backing off for 1.5 s
  EXPECT_EQ(h.skill_.transitions().back().reason, Reason::backed_off);
  EXPECT_GT((h.tool().p - h.object_.p).norm(), std::max(from_rod, 0.08));
  ASSERT_TRUE(h.run_until(1.5, State::reaching));
}

// The hand closes beside the rod (contact was felt, but the rod's axis is 5 cm from the grasp
// centre once the hand has closed): the skill opens the hand where it is (its fingers may hold
// the rod the person holds), backs away once it is open and reaches again, without waiting for
// the passing timeout.
TEST(HandoverSkill, AGraspBesideTheRodIsMissedAndRetried) {
  Harness h;
  reach_and_touch(h);
  h.object_.p += Vector3(0.05, 0.0, 0.0);  // away from the robot, across the rod's axis
  ASSERT_TRUE(h.run_until(1.5, State::retracting_empty));
  EXPECT_EQ(h.skill_.transitions().back().from, State::passing_receive);
  EXPECT_EQ(h.skill_.transitions().back().reason, Reason::missed_grasp);
  expect_opens_in_place_then_reaches_again(h);
}

// Closing ahead of the contact (grasp.anticipate) with a hand faster than the skill believes
// (here it closes at once, as the pre-shaping starts), the hand closes with the rod not yet in
// the palm: the grasp has failed, the hand re-opens and the robot reaches again.
TEST(HandoverSkill, AFailedAnticipatedGraspReopensAndRetries) {
  Harness h(true);
  h.offer();
  ASSERT_TRUE(h.run_until(0.2, State::reaching));
  ASSERT_TRUE(h.run(4.0, [](const SkillOutput& o) { return o.hand == HandCommand::close; }));
  EXPECT_EQ(h.skill_.state(), State::reaching);  // closing before any contact
  EXPECT_GT((h.tool().p - h.object_.p).norm(), 0.02);
  h.hand_progress_ = 1.0;
  ASSERT_TRUE(h.run_until(0.1, State::retracting_empty));
  EXPECT_EQ(h.skill_.transitions().back().from, State::reaching);
  EXPECT_EQ(h.skill_.transitions().back().reason, Reason::missed_grasp);
  EXPECT_GT((h.tool().p - h.object_.p).norm(), 0.02);
  expect_opens_in_place_then_reaches_again(h);
}

// Drawn back early in the closing (0.1 s after it started, the palm still far from the rod) along
// the approach, the rod would not reach the palm before the hand closed: the fingers stop where
// they are (hold, not open: a Panda's gripper stops its grasp) while the robot follows the rod,
// with no failed grasp, and close as the palm arrives at its new place.
TEST(HandoverSkill, AnAnticipatedGraspHoldsWhenTheRodIsDrawnBackEarly) {
  Harness h(true);
  h.offer();
  ASSERT_TRUE(h.run_until(0.2, State::reaching));
  ASSERT_TRUE(h.run(4.0, [](const SkillOutput& o) { return o.hand == HandCommand::close; }));
  ASSERT_FALSE(h.run(0.1, [](const SkillOutput& o) { return o.state != State::reaching; }));
  EXPECT_GT((h.tool().p - h.object_.p).norm(), 0.025);
  h.object_.p += 0.06 * h.tool().R.col(0);  // along the approach, away from the palm
  ASSERT_TRUE(h.run(0.3, [](const SkillOutput& o) { return o.hand == HandCommand::hold; }));
  EXPECT_EQ(h.skill_.state(), State::reaching);
  const double held_at = h.hand_progress_;
  EXPECT_GT(held_at, 0.0);
  EXPECT_LT(held_at, 1.0);
  bool opened = false;
  ASSERT_TRUE(h.run(4.0, [&](const SkillOutput& o) {
    opened = opened || o.hand == HandCommand::open;
    return o.state == State::passing_receive;
  }));
  EXPECT_FALSE(opened);
  for (const Transition& tr : h.skill_.transitions())
    EXPECT_NE(tr.reason, Reason::missed_grasp);
  EXPECT_LE((h.tool().p - h.object_.p).norm(), 0.02);
}

// The same offer without the person drawing back: the hand pre-shapes during the approach, never
// closing beyond its entry closure (the fingers' gap the thickest rod's diameter plus the
// clearance) before the palm reaches the rod, is most of the way there as it arrives, then
// closes on it: passing(receive) starts (reason grasped, or contact if the palm's force came
// first) with the rod within the capture distance, the rest of the closing after the arrival.
TEST(HandoverSkill, AnAnticipatedGraspPreShapesThenClosesAsThePalmArrives) {
  Harness h(true);
  const Parameters p = harness_parameters(true);
  const double entry = p.grasp.entry_closure(p.avoidance.rod_radius, 0.0);
  ASSERT_GT(entry, 0.3);
  h.offer();
  ASSERT_TRUE(h.run_until(0.2, State::reaching));
  // The grasp zone's distance as the skill takes it: to the rod's axis, the offset along it
  // counted beyond grasp.axial_tolerance.
  const auto to_axis = [&] {
    const Vector3 d = h.tool().p - h.object_.p;
    const double along = d.dot(h.object_.R.col(2));
    return std::hypot((d - along * h.object_.R.col(2)).norm(),
                      std::max(std::abs(along) - p.grasp.axial_tolerance, 0.0));
  };
  double widest_before = 0.0;
  int command_changes = 0;
  HandCommand last = HandCommand::open;
  ASSERT_TRUE(h.run(4.0, [&](const SkillOutput& o) {
    if (o.hand != last) {
      ++command_changes;
      EXPECT_NE(o.hand, HandCommand::open) << "opened before the palm arrived, at " << h.t_;
    }
    last = o.hand;
    if (to_axis() > p.contact_distance) {
      widest_before = std::max(widest_before, h.hand_progress_);
      return false;
    }
    return true;
  }));
  EXPECT_LE(widest_before, entry + 1e-9);
  EXPECT_GT(h.hand_progress_, entry - 0.15);  // pre-shaped as the palm arrives
  EXPECT_LE(command_changes, 2);              // close, then at most one hold: no open-close chatter
  const double arrived_at = h.t_, closure_at_arrival = h.hand_progress_;
  ASSERT_TRUE(h.run_until(1.5, State::passing_receive));
  EXPECT_EQ(h.skill_.transitions().back().reason, Reason::grasped);
  // The hand reported closed the rest of its closing time after the arrival.
  EXPECT_NEAR(h.t_ - arrived_at, 1.0 - closure_at_arrival, 0.02);
  EXPECT_LE((h.tool().p - h.object_.p).norm(), 0.02);
}

// A person who holds on (a spring of `stiffness` at the hand, carrying the weight) until the
// timeout: the robot waits, the contact force stays low, the hand opens where it is and the robot
// moves away only once the hand is open.
void expect_waits_then_times_out(double stiffness) {
  Harness h;
  reach_and_touch(h);
  h.person_anchor = h.tool().p;
  h.person_stiffness = stiffness;
  double largest = 0.0, farthest_closed = 0.0;
  const bool timed_out = h.run(Parameters{}.passing_timeout + 0.5, [&](const SkillOutput& o) {
    largest = std::max(largest, (h.input_.wrench.force - h.free_wrench).norm());
    if (h.input_.hand != HandState::open) {
      farthest_closed = std::max(farthest_closed, (h.tool().p - h.person_anchor).norm());
    }
    return o.state == State::retracting_empty;
  });
  ASSERT_TRUE(timed_out) << "stiffness " << stiffness;
  EXPECT_EQ(h.skill_.transitions().back().reason, Reason::timeout);
  EXPECT_EQ(h.skill_.step(h.input_).hand, HandCommand::open);
  // The person lets go once the hand opens; the robot retracts only then.
  ASSERT_TRUE(h.run(2.0, [&](const SkillOutput&) {
    if (h.input_.hand != HandState::open) {
      farthest_closed = std::max(farthest_closed, (h.tool().p - h.person_anchor).norm());
      largest = std::max(largest, (h.input_.wrench.force - h.free_wrench).norm());
    }
    return h.input_.hand == HandState::open;
  }));
  h.person_stiffness = 0.0;
  ASSERT_TRUE(h.run_until(8.0, State::idle));
  EXPECT_LT(largest, 20.0) << "stiffness " << stiffness;
  // The lift (F_des) raises the hand by at most F_des / K_eq,z = 2.4 cm; it never retracts.
  EXPECT_LT(farthest_closed, 0.025) << "stiffness " << stiffness;
  for (const Transition& tr : h.skill_.transitions())
    EXPECT_NE(tr.to, State::retracting_full);
}

TEST(HandoverSkill, APersonWhoNeverLetsGoTimesOut) {
  for (const double stiffness : {200.0, 400.0, 800.0, 2400.0})
    expect_waits_then_times_out(stiffness);
}

TEST(HandoverSkill, APersonWhoPushesSidewaysIsNotReleased) {
  Harness h;
  reach_and_touch(h);
  h.contact = Vector3(-3.0, 0.0, 0.0);
  h.holding_object = true;  // the robot carries the weight, but something pushes on the hand
  ASSERT_TRUE(h.run_until(Parameters{}.passing_timeout + 0.5, State::retracting_empty));
  EXPECT_EQ(h.skill_.transitions().back().reason, Reason::timeout);
}

TEST(HandoverSkill, APersonWhoHoldsOnForThreeSecondsIsWaitedFor) {
  Harness h;
  reach_and_touch(h);
  h.person_anchor = h.tool().p;
  h.person_stiffness = 400.0;
  ASSERT_FALSE(h.run_until(1.0 + 3.0, State::retracting_full));  // closing, then 3 s held
  h.person_stiffness = 0.0;
  h.holding_object = true;
  const double let_go = h.t_;
  ASSERT_TRUE(h.run_until(1.0, State::retracting_full));
  EXPECT_EQ(h.skill_.transitions().back().reason, Reason::released);
  // The still hand's probe (release.probe_time, then the lowering of probe_duration / 2 through
  // the window), the confirm time (0.15 s) and the release check's legs down and back up.
  EXPECT_LT(h.t_ - let_go, 0.8);
}

// A rod too light for the wrench to tell (0.02 kg: below release.min_mass, within the sensor's
// error) held by the robot alone: the load shows nothing, but the person's tracked hand has left
// the grip: the release check runs, the free rod sinks with its load unchanged, and the robot
// retracts. While the tracked hand stays at the grip the robot keeps waiting.
TEST(HandoverSkill, ALightRodIsReleasedOnceThePersonsTrackedHandHasLeftTheGrip) {
  Harness h;
  h.object_mass = 0.02;
  reach_and_touch(h);
  h.person_anchor = h.tool().p;
  h.person_stiffness = 400.0;
  const auto arm_at = [&](const Vector3& p) {
    for (ObjectPose* part :
         {&h.input_.person_hand, &h.input_.person_wrist, &h.input_.person_elbow}) {
      part->pose.p = p;
      part->valid = true;
    }
  };
  const Vector3 grip = h.object_.p - 0.12 * h.object_.R.col(2);  // the person's hand on the rod
  arm_at(grip);
  ASSERT_FALSE(h.run_until(1.0 + 1.0, State::retracting_full));  // closing, then held
  h.person_stiffness = 0.0;  // the person lets go; their hand stays there
  h.holding_object = true;
  ASSERT_FALSE(h.run_until(2.0, State::retracting_full));
  arm_at(grip + Vector3(0.2, 0.0, -0.1));  // and withdraws
  const double gone = h.t_;
  ASSERT_TRUE(h.run_until(1.5, State::retracting_full));
  EXPECT_EQ(h.skill_.transitions().back().reason, Reason::released);
  EXPECT_LT(h.t_ - gone, 0.6);  // withdraw_time, then the check's sink
}

TEST(HandoverSkill, TheMassIsEstimatedAfterTheLoadTransfers) {
  Harness h;
  h.object_mass = 1.0;  // five times the prior (0.2 kg)
  reach_and_touch(h);
  EXPECT_DOUBLE_EQ(h.skill_.object_mass(), 0.2);
  ASSERT_NO_FATAL_FAILURE(hold_then_let_go(h, 2.0, 1.5));
  EXPECT_NEAR(h.skill_.object_mass(), 1.0, 0.1);
  // With the estimate the held rod shows no contact force on the way back: below the 1 N contact
  // threshold (with the 0.2 kg prior it would be 7.8 N; what remains is the rod's inertia the skill
  // predicts, which this harness's wrench leaves out).
  double largest = 0.0;
  h.run(1.0, [&](const SkillOutput& o) {
    largest = std::max(largest, o.contact_force.norm());
    return false;
  });
  EXPECT_LT(largest, 1.0);
}

TEST(HandoverSkill, AResistedRetractionStopsAndHoldsAgain) {
  // A person who follows the lift without resisting (an unphysical, compliant grip, to get past
  // the release test) but holds on when the robot pulls away.
  Harness h;
  reach_and_touch(h);
  h.holding_object = true;
  ASSERT_TRUE(h.run_until(3.0, State::retracting_full));
  h.person_anchor = h.tool().p;
  h.person_stiffness = 400.0;
  h.holding_object = false;  // ... and carries the weight again
  double largest = 0.0;
  ASSERT_TRUE(h.run(1.0, [&](const SkillOutput& o) {
    largest = std::max(largest, (h.input_.wrench.force - h.free_wrench).norm());
    return o.state == State::passing_receive;
  }));
  EXPECT_EQ(h.skill_.transitions().back().reason, Reason::resisted);
  h.run(2.0, [&](const SkillOutput&) {
    largest = std::max(largest, (h.input_.wrench.force - h.free_wrench).norm());
    return false;
  });
  EXPECT_LT(largest, 20.0);
  EXPECT_LT((h.tool().p - h.person_anchor).norm(), 0.06);
  EXPECT_EQ(h.skill_.state(), State::passing_receive);
}

TEST(HandoverSkill, AnObjectWithdrawnDuringPassingOpensTheHandAndStartsOver) {
  Harness h;
  reach_and_touch(h);
  ASSERT_FALSE(h.run_until(0.3, State::idle));
  const Frame offer = h.object_;
  h.object_.p += Vector3(0.15, 0.0, -0.05);  // the person pulls it back (still in the workspace)
  ASSERT_TRUE(h.run_until(0.5, State::idle));
  EXPECT_EQ(h.skill_.transitions().back().reason, Reason::object_withdrawn);
  EXPECT_EQ(h.skill_.step(h.input_).hand, HandCommand::open);
  // The object held still where the person pulled it back is not offered (it is not reached
  // for); the person re-offers it: once the hand is open the robot reaches again.
  ASSERT_FALSE(h.run_until(1.0, State::reaching));
  h.object_ = offer;
  ASSERT_TRUE(h.run_until(2.0, State::reaching));
  EXPECT_EQ(h.input_.hand, HandState::open);
}

TEST(HandoverSkill, ADroppedObjectIsSeenWithinAThirdOfASecond) {
  Harness h;
  h.offer();
  ASSERT_TRUE(h.run_until(0.2, State::reaching));
  ASSERT_FALSE(h.run_until(0.5, State::idle));
  // The person lets go: free fall to the floor, seen by the tracker 22 ms late.
  const double z0 = h.object_.p.z(), t_drop = h.t_;
  double t_seen = -1.0;
  h.run(1.0, [&](const SkillOutput& o) {
    const double t = std::max(0.0, h.t_ - t_drop - 0.022);
    h.object_.p.z() = std::max(0.02, z0 - 0.5 * 9.81 * t * t);
    if (o.state == State::idle && t_seen < 0.0) t_seen = h.t_;
    return false;
  });
  ASSERT_GT(t_seen, 0.0);
  EXPECT_LT(t_seen - t_drop, 0.3);
  EXPECT_EQ(h.skill_.transitions().back().reason, Reason::object_dropped);
  EXPECT_TRUE(h.skill_.object_dropped());
  // The object on the floor is not reached for; lifted again, it is.
  ASSERT_FALSE(h.run_until(1.0, State::reaching));
  h.object_.p.z() = z0;
  ASSERT_TRUE(h.run_until(1.0, State::reaching));
}

TEST(HandoverSkill, ANoisyTrackerDoesNotChatter) {
  // 5 cm of tracker noise (σ per axis) around offers inside, at the edge of and outside the
  // workspace: the intent decisions switch at most once.
  const Workspace& w = Parameters().workspace;
  for (const double radius : {w.radius - 0.25, w.radius, w.radius + 0.2}) {
    Harness h;
    h.visible = true;
    std::mt19937 rng(5);
    std::normal_distribution<double> noise(0.0, 0.05);
    const Vector3 direction = Vector3(std::cos(0.3), std::sin(0.3), -0.05).normalized();
    h.run(5.0, [&](const SkillOutput&) {
      h.object_.p = w.center + radius * direction + Vector3(noise(rng), noise(rng), noise(rng));
      return false;
    });
    EXPECT_LE(h.skill_.transitions().size(), 2u) << "radius " << radius;
  }
}

// A bias far above the 1 N threshold is tared in idle, and the 5 Hz low-pass keeps the sensor
// noise (σ = 0.5 N, docs/conventions.md §5.1) from looking like contact.
TEST(HandoverSkill, BiasIsTaredAndNoiseIsFiltered) {
  Harness h;
  h.free_wrench = Vector3(4.0, -3.0, 5.0);
  h.offer();
  ASSERT_TRUE(h.run_until(0.1, State::reaching));
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 0.5);
  double largest = 0.0;
  ASSERT_FALSE(h.run(3.0, [&](const SkillOutput& o) {
    h.contact = Vector3(noise(rng), noise(rng), noise(rng));
    largest = std::max(largest, o.contact_force.norm());
    // (the hand closing ahead of the contact may start passing, reason grasped: not a contact)
    return o.state == State::passing_receive &&
           h.skill_.transitions().back().reason == Reason::contact;
  }));
  EXPECT_LT(largest, 0.5);
}

// The tare's rule (skill.cpp) in `workspace-0011`'s geometry: the hand's side met the rod 8.4 cm
// above the grasp and 4.3 cm from its axis, the tool 9.4 cm from the grasp point, beyond
// tare_distance (8 cm), so the grasp point's distance alone let the tare take the push for the
// sensor's bias (the skill read 1 N while the rod was pressed with 7.9 N, and the push peaked at
// 21.3 N). Near the rod's axis, between grip_far below and rod_top above the grasp, it is no
// longer tared; beyond the rod's ends the distance is to its end points.
TEST(Perception, TheToolBesideTheRodAwayFromTheGraspIsNotAwayFromTheRod) {
  const Parameters p;
  const Vector3 grasp(0.24, -0.02, 0.40);
  const Vector3 axis = Vector3(0.1, 0.2, 1.0).normalized();
  const Vector3 side = axis.cross(Vector3::UnitX()).normalized();
  const auto away = [&](const Vector3& tool, double axis_distance) {
    return away_from_rod(tool, grasp, axis, p.tare_distance, axis_distance, p.avoidance.grip_far,
                         p.avoidance.rod_top);
  };
  const Vector3 beside = grasp + 0.084 * axis + 0.043 * side;
  EXPECT_GT((beside - grasp).norm(), p.tare_distance);
  EXPECT_FALSE(away(beside, p.tare_axis_distance));
  EXPECT_TRUE(away(beside, 0.0));  // the grasp point's distance alone, as before
  EXPECT_TRUE(away(grasp + 0.084 * axis + 0.06 * side, p.tare_axis_distance));
  EXPECT_FALSE(away(grasp + 0.05 * side, p.tare_axis_distance));                // near the grasp
  EXPECT_FALSE(away(grasp - 0.15 * axis + 0.04 * side, p.tare_axis_distance));  // at the grip
  // Beyond the rod's top (rod_top, 0.20 m): 0.04 m past its end point, on the axis.
  EXPECT_TRUE(away(grasp + (p.avoidance.rod_top + 0.06) * axis, p.tare_axis_distance));
  EXPECT_FALSE(away(grasp + (p.avoidance.rod_top + 0.04) * axis, p.tare_axis_distance));
}

TEST(HandoverSkill, StepDoesNotAllocate) {
  Harness h;
  h.offer();
  h.run(0.05, [](const SkillOutput&) { return false; });
  std::uint64_t allocations = 0;
  for (int i = 0; i < 3000; ++i) {
    if (i == 1500) h.contact = h.palm(3.0);  // through a transition
    testing::AllocationCounter counter;
    h.run(kDt, [](const SkillOutput&) { return false; });
    allocations += counter.count();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(h.skill_.state(), State::passing_receive);
}

// The load monitor (perception.hpp): a tool rising 10 mm/s with a steady 2 N load carries a free
// object (transferred); the same rise while the tool turns 0.15 rad/s — swinging on a 6.7 cm lever
// about the person's grip, which holds the load without changing it — is not decided as
// transferred, nor is a load that grows with the rise like a 400 N/m spring; a rise with a
// small turn (0.01 rad/s) is.
TEST(LoadMonitor, ASteadyLoadOnARisingToolIsTransferredUnlessTheToolSwings) {
  const auto run = [](double turn_rate, double stiffness) {
    ReleaseParameters parameters;
    parameters.pivot_lever = 0.05;
    LoadMonitor monitor(parameters, 9.81);
    monitor.start(0.0);
    bool transferred = false;
    for (int k = 0; k <= 1000; ++k) {
      const double t = k * 1e-3;
      Frame tool;
      tool.p = Vector3(0.5, 0.0, 0.3 + 0.01 * t);
      tool.R = Eigen::AngleAxisd(turn_rate * t, Vector3::UnitY()).toRotationMatrix();
      transferred = monitor.update(t, Vector3(0.0, 0.0, 2.0 + stiffness * 0.01 * t), tool);
    }
    return transferred;
  };
  EXPECT_TRUE(run(0.0, 0.0));
  EXPECT_TRUE(run(0.01, 0.0));
  EXPECT_FALSE(run(0.15, 0.0));
  EXPECT_FALSE(run(0.0, 400.0));
  // A tool that does not move is still; with a steady load, steady too (nothing is decided).
  LoadMonitor monitor(ReleaseParameters{}, 9.81);
  monitor.start(0.0);
  Frame tool;
  for (int k = 0; k <= 400; ++k)
    monitor.update(k * 1e-3, Vector3(0.0, 0.0, 2.0), tool);
  EXPECT_TRUE(monitor.still());
  EXPECT_TRUE(monitor.steady());
  EXPECT_FALSE(monitor.transferred());
}

// A tool that rises 14 mm/s by turning 0.1 rad/s about a point of the person's grip segment (9–19
// cm along the rod from the grasp) moves the person's hand neither up nor down as a whole: one end
// of the segment rises, the other falls. With the grips the monitor sees no motion of the
// person's hand (still: nothing decided); taking the person's hand at the tool, it saw a steady
// load on a rising tool and decided transferred.
TEST(LoadMonitor, ATurnAboutThePersonsGripIsNoMotionOfTheirHand) {
  const auto run = [](bool with_grips) {
    LoadMonitor monitor(ReleaseParameters{}, 9.81);
    if (with_grips) {
      monitor.start(0.0, {Vector3(-0.09, 0.0, 0.0), Vector3(-0.19, 0.0, 0.0)});
    } else {
      monitor.start(0.0);
    }
    const Vector3 pivot(0.5, 0.0, 0.3);
    bool transferred = false;
    for (int k = 0; k <= 1000; ++k) {
      const double t = k * 1e-3;
      Frame tool;
      tool.R = Eigen::AngleAxisd(-0.1 * t, Vector3::UnitY()).toRotationMatrix();
      tool.p = pivot - tool.R * Vector3(-0.14, 0.0, 0.0);
      transferred = monitor.update(t, Vector3(0.0, 0.0, 2.0), tool);
    }
    return std::pair{transferred, monitor.still()};
  };
  EXPECT_EQ(run(false), std::pair(true, false));
  EXPECT_EQ(run(true), std::pair(false, true));
}

// The person letting go (`workspace-0028`: 0.62 kg, the load 5.6 N before): their force vanishes
// over 0.2 s, the robot's load rises by 1.2 N and the admittance lets the hand sag 2.8 mm, then
// the free rod's load stays put (±0.1 N of noise) while the hand creeps up 1 mm per 0.3 s, too
// slowly for the motion test: transferred, by the let-go. A person whose arm drifts down (the
// load and the hand moving against each other as in a release, at up to 2 N/s over a 5 s
// period) is never taken as letting go, nor a load that steps up and then goes on rising.
TEST(LoadMonitor, ALoadStepAgainstTheHandsSagThenASteadyLoadIsTheLetGo) {
  const auto run = [](const auto& load_at, double until) {
    LoadMonitor monitor(ReleaseParameters{}, 9.81);
    monitor.start(0.0);
    bool transferred = false;
    for (int k = 0; k <= static_cast<int>(until * 1e3) && !transferred; ++k) {
      const double t = k * 1e-3;
      const double load = load_at(t);
      Frame tool;
      // The admittance yields to the load's change (430 N/m), and a slow creep up.
      tool.p = Vector3(0.5, 0.0, 0.7 - (load - 5.6) / 430.0 + 0.0033 * t);
      transferred = monitor.update(t, Vector3(0.0, 0.0, load + 0.1 * std::sin(37.0 * t)), tool);
    }
    return std::pair{transferred, monitor.let_go()};
  };
  const auto step = [](double t) { return 5.6 + 1.2 * std::clamp((t - 1.0) / 0.2, 0.0, 1.0); };
  EXPECT_EQ(run(step, 3.0), std::pair(true, true));
  const auto drift = [](double t) {
    return 5.6 + 1.6 * std::sin(2.0 * std::numbers::pi * t / 5.0);
  };
  EXPECT_EQ(run(drift, 10.0), std::pair(false, false));
  const auto step_then_rise = [&](double t) { return step(t) + 1.5 * std::max(t - 1.2, 0.0); };
  EXPECT_EQ(run(step_then_rise, 3.0), std::pair(false, false));
}

// A person's reach as the world moves it: the hand from `from` to `to` by a minimum-jerk
// profile over `duration`, turning by `turn` about x, the rod's grasp point `above` along the
// rod's axis (z of the hand) above the grip; stopped at `stop` (share of the duration, 1: none).
struct Reach {
  Vector3 from = Vector3(1.0, 0.35, 0.15), to = Vector3(0.55, 0.10, 0.40);
  double t0 = 0.2, duration = 0.9, turn = 0.6, above = 0.14, stop = 1.0;
  double share(double t) const {
    const double x = std::clamp((t - t0) / duration, 0.0, stop);
    return x * x * x * (10.0 + x * (-15.0 + 6.0 * x));
  }
  Vector3 grip(double t) const { return from + share(t) * (to - from); }
  Frame object(double t) const {
    const expr::Matrix3 R = Eigen::AngleAxisd(turn * share(t), Vector3::UnitX()).toRotationMatrix();
    return Frame{R, grip(t) + above * R.col(2)};
  }
};

// Fed a reach (tracker noise 0.15 mm a sample), the prediction holds only after the reach's speed
// has peaked, and then puts the grasp point within 1.5 cm of where the reach ends (the rod turning
// by 0.6 rad as it comes: mirrored about the grip, not the tracked point) and the stop within
// 0.1 s of its time; at rest it ends and the lead fades.
TEST(TransferPointPredictor, PredictsWhereAMinimumJerkReachEndsOnceItsSpeedHasPeaked) {
  TransferPointPredictor predictor{TransferPredictionParameters{}};
  const Reach reach;
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 1.5e-4);
  bool before_peak = false, predicted = false;
  double worst = 0.0;
  for (double t = 0.0; t < 2.0; t += kDt) {
    Frame object = reach.object(t);
    object.p += Vector3(noise(rng), noise(rng), noise(rng));
    predictor.update(t, object, reach.grip(t), true);
    const double tau = (t - reach.t0) / reach.duration;
    if (tau < 0.5) before_peak = before_peak || predictor.valid();
    if (predictor.valid()) {
      predicted = true;
      worst = std::max(worst, (predictor.point() - reach.object(10.0).p).norm());
      EXPECT_NEAR(predictor.arrival(), reach.t0 + reach.duration, 0.1) << "t = " << t;
    }
  }
  EXPECT_FALSE(before_peak);
  EXPECT_TRUE(predicted);
  EXPECT_LT(worst, 0.015);
  EXPECT_FALSE(predictor.valid());
  EXPECT_LT(predictor.lead().norm(), 1e-3);
}

// A person who stops short (at 70 % of the reach's time): the prediction ends within 0.15 s and
// the lead is below 5 mm 0.5 s after the stop.
TEST(TransferPointPredictor, APersonWhoStopsShortEndsThePrediction) {
  TransferPointPredictor predictor{TransferPredictionParameters{}};
  Reach reach;
  reach.stop = 0.7;
  const double stopped = reach.t0 + reach.stop * reach.duration;
  bool predicted = false;
  for (double t = 0.0; t < stopped + 0.5; t += kDt) {
    predictor.update(t, reach.object(t), reach.grip(t), true);
    predicted = predicted || predictor.valid();
    if (t > stopped + 0.15) {
      EXPECT_FALSE(predictor.valid()) << "t = " << t;
    }
  }
  EXPECT_TRUE(predicted);
  EXPECT_LT(predictor.lead().norm(), 0.005);
}

// The skill aims ahead of a rod the person still brings (the prediction's lead, over 2 cm during
// the reach), and a person who stops short of the predicted point (at 70 % of their reach's time,
// 8 cm short) is still reached and touched where the rod is: the lead has faded (below 5 mm) by
// the contact, and passing starts with the tool within 1.5 cm of the rod.
TEST(HandoverSkill, APersonWhoStopsShortOfThePredictedPointIsStillGrasped) {
  Harness h;
  Reach reach;
  reach.stop = 0.7;
  ASSERT_GT((reach.object(10.0).p - Reach{}.object(10.0).p).norm(), 0.07);
  h.visible = true;
  h.object_ = reach.object(0.0);
  double most_lead = 0.0;
  ASSERT_TRUE(h.run(6.0, [&](const SkillOutput& o) {
    h.object_ = reach.object(h.t_);
    if (o.state == State::reaching) most_lead = std::max(most_lead, o.aim_lead.norm());
    if (h.t_ > 1.5 && (h.tool().p - h.object_.p).norm() < 0.015) h.contact = h.palm(2.0);
    return o.state == State::passing_receive;
  }));
  EXPECT_GT(most_lead, 0.02);
  EXPECT_LT(h.skill_.step(h.input_).aim_lead.norm(), 0.005);
  EXPECT_LT((h.tool().p - reach.object(10.0).p).norm(), 0.015);
}

TEST(Parameters, DefaultsAreThePapers) {
  const Parameters p;
  EXPECT_DOUBLE_EQ(p.reaching.gain_translation, 2.0);
  EXPECT_DOUBLE_EQ(p.reaching.gain_rotation, 2.0);
  EXPECT_DOUBLE_EQ(p.passing.gain_translation, 1.5);
  EXPECT_DOUBLE_EQ(p.passing.gain_rotation, 1.0);
  EXPECT_DOUBLE_EQ(p.passing.gain_force, 1.5);
  EXPECT_DOUBLE_EQ(p.passing.gain_moment, 1.0);
  EXPECT_EQ(p.passing.stiffness_force, Vector3(200, 70, 170));
  EXPECT_EQ(p.passing.stiffness_moment, Vector3(3, 3, 3));
  EXPECT_EQ(p.passing.desired_force, Vector3(0, 0, 4));  // the paper's 10 N pulls (phases.hpp)
  EXPECT_DOUBLE_EQ(p.retracting.gain, 3.0);
  EXPECT_DOUBLE_EQ(p.contact_threshold, 1.0);
  EXPECT_DOUBLE_EQ(p.release_threshold, 2.0);
  EXPECT_DOUBLE_EQ(p.filter_cutoff, 5.0);
  EXPECT_DOUBLE_EQ(p.workspace.radius, 0.85);  // the envelope's 0.8 m around the shoulder + 5 cm
}

TEST(Parameters, YamlOverridesAndErrorsNameTheKey) {
  const Parameters p = parse_parameters(
      "reaching: {profile: linear, gain_translation: 3}\nworkspace: {radius: 0.7}\n"
      "robot_to_human: false\n");
  EXPECT_EQ(p.reaching.profile, Profile::linear);
  EXPECT_DOUBLE_EQ(p.reaching.gain_translation, 3.0);
  EXPECT_DOUBLE_EQ(p.workspace.radius, 0.7);
  EXPECT_FALSE(p.robot_to_human);
  const auto error = [](const char* yaml) {
    try {
      parse_parameters(yaml, "params.yaml");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error("reaching: {gian: 2}").find("params.yaml: unknown key 'reaching.gian'"),
            std::string::npos);
  EXPECT_NE(error("speed: 2").find("unknown key 'speed'"), std::string::npos);
  EXPECT_NE(error("passing: {gain_force: -1}").find("'passing.gain_force' must be"),
            std::string::npos);
  EXPECT_NE(error("passing: {stiffness_force: [1, 2]}")
                .find("'passing.stiffness_force' needs a list of 3"),
            std::string::npos);
  EXPECT_NE(error("thresholds: {contact: abc}").find("'thresholds.contact' is not a number"),
            std::string::npos);
  EXPECT_NE(error("reaching: {profile: cubic}").find("'reaching.profile' must be"),
            std::string::npos);
  EXPECT_NE(error("idle: {rest_configuration: [0, 0, 0]}").find("needs a list of 7"),
            std::string::npos);
  EXPECT_NE(error("wrench: {filter_cutoff: 900}").find("'wrench.filter_cutoff'"),
            std::string::npos);
  EXPECT_NE(error("reaching: [1, 2").find("not valid YAML"), std::string::npos);
  // Magnitudes that cannot be meant: the key and the range are named.
  EXPECT_NE(error("reaching: {weight_translation: 1e308}")
                .find("'reaching.weight_translation' must be in (0, 1e+06]"),
            std::string::npos);
  EXPECT_NE(error("passing: {gain_force: 1e200}").find("'passing.gain_force' must be in"),
            std::string::npos);
  EXPECT_NE(error("passing: {timeout: 1e9}").find("'passing.timeout'"), std::string::npos);
  EXPECT_NE(error("thresholds: {contact: 1e6}").find("'thresholds.contact'"), std::string::npos);
  EXPECT_NE(error("release: {window: 0}").find("'release.window'"), std::string::npos);
  EXPECT_NE(error("prediction: {tolerance: 2}").find("'prediction.tolerance'"), std::string::npos);
  EXPECT_FALSE(parse_parameters("prediction: {enabled: false}").prediction.enabled);
}

TEST(Workspace, InFrontOfTheShoulderAndAboveTheFloor) {
  Workspace w;
  EXPECT_TRUE(w.contains(Vector3(0.5, 0.2, 0.3)));
  EXPECT_FALSE(w.contains(Vector3(-0.1, 0.2, 0.3)));  // behind
  EXPECT_FALSE(w.contains(Vector3(0.5, 0.2, 0.05)));  // on the table, below the 0.10 m floor
  EXPECT_FALSE(w.contains(Vector3(0.8, 0.4, 0.3)));   // beyond 0.85 m of the shoulder
  EXPECT_TRUE(w.contains(Vector3(0.8, 0.4, 0.3), 0.05));
  EXPECT_FALSE(w.contains(Vector3(0.5, 0.2, 0.08)));
  EXPECT_TRUE(w.contains(Vector3(0.5, 0.2, 0.08), 0.03));
}

// The intent workspace contains the handover envelope of docs/conventions.md §6 with its 5 cm
// margin: every point of the envelope (a grid over its bounding box) is inside the workspace
// shrunk by 5 cm, and points 5 cm beyond the envelope's outer faces are still inside.
TEST(Workspace, ContainsTheHandoverEnvelopeWithItsMargin) {
  const Workspace w;
  const Vector3 shoulder(0.0, 0.0, 0.333);
  const double max_azimuth = 75.0 * std::numbers::pi / 180.0;
  const auto in_envelope = [&](const Vector3& p) {
    const double d = (p - shoulder).norm();
    return d <= 0.8 && d >= 0.3 && std::hypot(p.x(), p.y()) >= 0.2 && p.z() >= 0.15 &&
           p.z() <= 0.95 && std::abs(std::atan2(p.y(), p.x())) <= max_azimuth;
  };
  int checked = 0;
  for (double x = -0.3; x <= 0.8; x += 0.02) {
    for (double y = -0.8; y <= 0.8; y += 0.02) {
      for (double z = 0.15; z <= 0.95; z += 0.02) {
        const Vector3 p(x, y, z);
        if (!in_envelope(p)) continue;
        ++checked;
        ASSERT_TRUE(w.contains(p, -0.05 + 1e-9)) << p.transpose();
      }
    }
  }
  EXPECT_GT(checked, 10000);
  // The envelope's farthest point (0.8 m from the shoulder, 1.08 m from the base) and its floor.
  EXPECT_TRUE(
      w.contains(shoulder + Vector3(0.8 * std::cos(0.5), 0.0, 0.8 * std::sin(0.5)), -0.05 + 1e-9));
  EXPECT_TRUE(w.contains(Vector3(0.6, 0.0, 0.15), -0.05 + 1e-9));
}

}  // namespace
}  // namespace baton::handover
