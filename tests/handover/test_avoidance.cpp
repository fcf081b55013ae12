// The skill's collision-avoidance rows (avoidance.hpp): names, switching by what the skill knows
// of the person, a reach whose straight path crosses the person's forearm, allocation-free cycles.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <limits>

#include "baton/error.hpp"
#include "baton/expr/geometry.hpp"
#include "baton/handover/skill.hpp"
#include "support/allocation_counter.hpp"
#include "support/fingered_panda.hpp"

namespace baton::handover {
namespace {

using expr::Frame;
using expr::Vector3;

const std::filesystem::path kModels = std::filesystem::path(BATON_SOURCE_DIR) / "models";
constexpr double kDt = 1e-3;

// The arm as a tracker reports it in the robot's state.
void track_arm(RobotState& state, const TrackedArm& arm) {
  state.person_hand.pose.p = arm.hand;
  state.person_wrist.pose.p = arm.wrist;
  state.person_elbow.pose.p = arm.elbow;
  state.person_hand.valid = state.person_wrist.valid = state.person_elbow.valid = arm.valid;
}

// The body as a skeleton tracker reports it in the robot's state.
void track_body(RobotState& state, const TrackedBody& body) {
  state.person_shoulder.pose.p = body.shoulder;
  state.person_pelvis.pose.p = body.pelvis;
  state.person_head.pose.p = body.head;
  state.person_shoulder.valid = state.person_pelvis.valid = state.person_head.valid = body.valid;
}

bool has_constraint(const control::Controller& c, const std::string& name) {
  const auto& cs = c.spec().constraints();
  return std::any_of(cs.begin(), cs.end(), [&](const auto& k) { return k.name == name; });
}

TEST(Avoidance, TheRowsAreNamedPerLinkAndObject) {
  const model::RobotModel panda = model::RobotModel::panda(kModels);
  const HandoverSkill skill(panda, Parameters{});
  const control::Controller& c = skill.controller();
  for (const char* name :
       {"avoid.hand.person_hand", "avoid.hand.person_forearm", "avoid.link7.person_hand",
        "avoid.link6.person_forearm", "avoid.link5.person_forearm", "avoid.link5b.person_hand",
        "avoid.link3.person_forearm", "avoid.link7.rod", "avoid.link5b.rod", "self.link5.hand",
        "self.link5b.hand", "self.link2.link5", "self.link2.link5b", "self.link2.link7",
        "avoid.hand.person_torso", "avoid.link3.person_torso"}) {
    EXPECT_TRUE(has_constraint(c, name)) << name;
    EXPECT_GE(c.row(name), 0) << name;
  }
  // The base, the first link and the shoulder are not checked against the person.
  EXPECT_FALSE(has_constraint(c, "avoid.link1.person_hand"));
  EXPECT_FALSE(has_constraint(c, "avoid.link2.person_forearm"));
  // The palm grasps the rod: no hand–rod row.
  EXPECT_FALSE(has_constraint(c, "avoid.hand.rod"));
  // The upper arm's rows only with avoidance.upper_arm.
  EXPECT_FALSE(has_constraint(c, "avoid.link5.person_upper_arm"));
  Parameters with_upper_arm;
  with_upper_arm.avoidance.upper_arm = true;
  const HandoverSkill upper(panda, with_upper_arm);
  EXPECT_TRUE(has_constraint(upper.controller(), "avoid.link5.person_upper_arm"));
  EXPECT_TRUE(has_constraint(upper.controller(), "avoid.hand.person_upper_arm"));
  // Without avoidance there are none.
  Parameters off;
  off.avoidance.enabled = false;
  const HandoverSkill plain(panda, off);
  EXPECT_FALSE(has_constraint(plain.controller(), "avoid.hand.person_hand"));
  EXPECT_FALSE(has_constraint(plain.controller(), "self.link5.hand"));
}

// The fingers' envelope (the description's `fingers`) gets no rows (docs/handover.md, "Collision
// avoidance"), and the hand keeps its palm's rows: the same rows as the Panda without it.
TEST(Avoidance, TheFingersEnvelopeGetsNoRowsAndTheHandKeepsItsOwn) {
  const model::RobotModel fingered = model::RobotModel::panda(test::write_fingered_panda(
      kModels, std::filesystem::path(BATON_BINARY_DIR) / "tests" / "fingered_panda_avoidance"));
  ASSERT_EQ(fingered.description().fingers, "panda_fingers");
  const model::RobotModel panda = model::RobotModel::panda(kModels);
  task::TaskSpec with(fingered), without(panda);
  const AvoidanceConstraints a = add_avoidance(with, AvoidanceParameters{});
  const AvoidanceConstraints b = add_avoidance(without, AvoidanceParameters{});
  EXPECT_EQ(a.person_hand, b.person_hand);
  EXPECT_EQ(a.person_forearm, b.person_forearm);
  EXPECT_EQ(a.rod, b.rod);
  EXPECT_EQ(a.self, b.self);
  EXPECT_NE(std::find(a.person_hand.begin(), a.person_hand.end(), "avoid.hand.person_hand"),
            a.person_hand.end());
  EXPECT_EQ(std::find(a.rod.begin(), a.rod.end(), "avoid.hand.rod"), a.rod.end());
  // The fingers are kept above the table only.
  for (const auto& c : with.constraints()) {
    if (c.name.find("fingers") == std::string::npos) continue;
    EXPECT_NE(std::find(a.table.begin(), a.table.end(), c.name), a.table.end()) << c.name;
  }
  EXPECT_NE(std::find(a.table.begin(), a.table.end(), "avoid.fingers.table.a"), a.table.end());
}

// Every capsule from link 3 on has both ends' heights above the table's top as rows (their
// effect: Campaign.LowOffersAreReachedWithoutTouchingTheTable).
TEST(Avoidance, TheTableRowsKeepBothEndsOfEveryCapsuleAboveTheTable) {
  const model::RobotModel panda = model::RobotModel::panda(kModels);
  task::TaskSpec spec(panda);
  AvoidanceParameters p;
  p.table_height = -0.05;
  const AvoidanceConstraints a = add_avoidance(spec, p);
  EXPECT_NE(std::find(a.table.begin(), a.table.end(), "avoid.link7.table.b"), a.table.end());
  EXPECT_NE(std::find(a.table.begin(), a.table.end(), "avoid.hand.table.a"), a.table.end());
  EXPECT_EQ(std::find(a.table.begin(), a.table.end(), "avoid.link1.table.a"), a.table.end());
  for (const std::string& name : a.table) {
    const auto it = std::find_if(spec.constraints().begin(), spec.constraints().end(),
                                 [&](const task::Constraint& c) { return c.name == name; });
    ASSERT_NE(it, spec.constraints().end()) << name;
    EXPECT_EQ(it->form, task::RowForm::bounds) << name;
    EXPECT_DOUBLE_EQ(spec.rows()[static_cast<std::size_t>(it->first_row)].lower,
                     p.table_safe_distance)
        << name;
  }
  AvoidanceParameters off = p;
  off.table = false;
  task::TaskSpec none(panda);
  EXPECT_TRUE(add_avoidance(none, off).table.empty());
}

TEST(Avoidance, TheRowsAreVelocityDampersWithAGuard) {
  const model::RobotModel panda = model::RobotModel::panda(kModels);
  Parameters p;
  p.avoidance.safe_distance = 0.02;
  p.avoidance.influence_distance = 0.12;
  p.avoidance.approach_speed = 0.5;
  const HandoverSkill skill(panda, p);
  const task::TaskSpec& spec = skill.controller().spec();
  const task::Constraint& k = spec.constraints()[static_cast<std::size_t>(
      skill.controller().constraint("avoid.hand.person_forearm"))];
  EXPECT_EQ(k.form, task::RowForm::bounds);
  EXPECT_FALSE(k.options.hard);
  EXPECT_DOUBLE_EQ(k.options.gain, 0.5 / (0.12 - 0.02));  // ξ / (d_i − d_s)
  EXPECT_TRUE(k.options.guard.has_value());
  EXPECT_DOUBLE_EQ(k.options.guard_threshold, 0.12);
  const task::Row& row = spec.rows()[static_cast<std::size_t>(k.first_row)];
  EXPECT_DOUBLE_EQ(row.lower, 0.02);
  EXPECT_EQ(row.upper, task::kUnbounded);
}

TEST(Avoidance, ParametersAreReadAndChecked) {
  const Parameters p = parse_parameters(
      "avoidance: {enabled: false, safe_distance: 0.03, influence_distance: 0.2, weight: 50}");
  EXPECT_FALSE(p.avoidance.enabled);
  EXPECT_DOUBLE_EQ(p.avoidance.safe_distance, 0.03);
  EXPECT_DOUBLE_EQ(p.avoidance.influence_distance, 0.2);
  EXPECT_DOUBLE_EQ(p.avoidance.weight, 50.0);
  EXPECT_FALSE(p.avoidance.upper_arm);
  const Parameters q = parse_parameters(
      "avoidance: {upper_arm: true, person_torso_radius: 0.2, person_upper_arm_radius: 0.06}");
  EXPECT_TRUE(q.avoidance.upper_arm);
  EXPECT_DOUBLE_EQ(q.avoidance.person_torso_radius, 0.2);
  EXPECT_DOUBLE_EQ(q.avoidance.person_upper_arm_radius, 0.06);
  try {
    parse_parameters("avoidance: {safe_distance: 0.2, influence_distance: 0.1}", "p.yaml");
    FAIL() << "an influence distance below the safe distance was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("avoidance.influence_distance"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(parse_parameters("avoidance: {enabled: 3}"), Error);
  EXPECT_THROW(parse_parameters("avoidance: {radius: 1}"), Error);
}

// A kinematic Panda reaching for a rod offered 0.55 m out, while a tracked forearm lies across
// the straight line from the resting tool to the rod.
class ForearmAcrossThePath {
 public:
  explicit ForearmAcrossThePath(const Parameters& p)
      : panda_(model::RobotModel::panda(kModels)), skill_(panda_, with_harness(p)), p_(p) {
    input_.q = p.rest_configuration;
    poses_.resize(static_cast<std::size_t>(panda_.num_links()));
    tool_ = static_cast<std::size_t>(panda_.link_index(model::kPandaToolLink));
    panda_.forward_kinematics(input_.q, poses_);
    skill_.reset(input_.q, 0.0);
    object_.p = Vector3(0.60, 0.15, 0.36);
    object_.R = Eigen::AngleAxisd(0.3, Vector3::UnitX()).toRotationMatrix();
    // The forearm crosses the line from the tool to the rod halfway, horizontally and across it.
    const Vector3 start = poses_[tool_].p;
    const Vector3 mid = 0.5 * (start + object_.p);
    const Vector3 path = (object_.p - start).normalized();
    const Vector3 across = path.cross(Vector3::UnitZ()).normalized();
    arm_.wrist = mid + 0.10 * across;
    arm_.elbow = mid - 0.15 * across;
    arm_.hand = arm_.wrist + 0.08 * across;
    arm_.valid = true;
    obstacle_ = {arm_.wrist, arm_.elbow, p_.avoidance.person_forearm_radius};
  }

  // Instead of the arm, an upright torso (pelvis to head, tracked) whose axis passes `aside` [m]
  // from the midpoint of the line from the tool to the rod, across the line; the arm untracked.
  void torso_across(double aside) {
    const Vector3 start = poses_[tool_].p;
    const Vector3 mid = 0.5 * (start + object_.p);
    const Vector3 across = (object_.p - start).cross(Vector3::UnitZ()).normalized();
    body_.shoulder = mid + aside * across + Vector3(0.0, 0.0, 0.2);
    body_.pelvis = mid + aside * across - Vector3(0.0, 0.0, 0.3);
    body_.head = mid + aside * across + Vector3(0.0, 0.0, 0.4);
    body_.valid = true;
    arm_.valid = false;
    obstacle_ = {body_.pelvis, body_.head, p_.avoidance.person_torso_radius};
  }

  static Parameters with_harness(Parameters p) {
    p.hand_mass = 0.0;  // the harness's wrench has no inertial term
    return p;
  }

  // Smallest distance over the run between the robot's capsules from link 3 on and the person's
  // forearm capsule (the rows' radius) [m]; `cycle` is called after each step.
  template <typename Cycle>
  double run(double seconds, Cycle cycle) {
    double closest = std::numeric_limits<double>::infinity();
    const Frame rest_tool = poses_[tool_];
    for (long k = 0; k < static_cast<long>(seconds / kDt); ++k) {
      input_.time = static_cast<double>(k) * kDt;
      // Seen outside the workspace for the first 20 ms, then offered.
      input_.object.pose = object_;
      if (k < 20) input_.object.pose.p = Vector3(0.95, 0.2, 0.4);
      input_.object.valid = true;
      TrackedArm seen = arm_;
      seen.valid = arm_.valid && !(input_.time >= lost_from_ && input_.time < lost_until_);
      track_arm(input_, seen);
      track_body(input_, body_);
      panda_.forward_kinematics(input_.q, poses_);
      input_.wrench.force = poses_[tool_].R * rest_tool.R.transpose() * Vector3(0.0, 0.0, 5.0);
      input_.wrench.moment = Vector3::Zero();
      input_.hand = HandState::open;
      const SkillOutput& out = skill_.step(input_);
      cycle(out);
      input_.q += out.joint_velocity * kDt;
      panda_.forward_kinematics(input_.q, poses_);
      closest = std::min(closest, obstacle_distance());
    }
    return closest;
  }

  // The distance from the robot's capsules from link 3 on to the forearm (or the torso) [m].
  double obstacle_distance() const {
    double d = std::numeric_limits<double>::infinity();
    const std::vector<model::Capsule>& caps = panda_.collision_capsules();
    for (const model::Capsule& c : caps) {
      if (c.link == "panda_link0" || c.link == "panda_link1" || c.link == "panda_link2") continue;
      const Frame& pose = poses_[static_cast<std::size_t>(panda_.link_index(c.link))];
      const expr::Capsule robot{pose.R * c.a + pose.p, pose.R * c.b + pose.p, c.radius};
      d = std::min(d, expr::capsule_distance(robot, obstacle_));
    }
    return d;
  }

  HandoverSkill& skill() { return skill_; }
  State state() const { return skill_.state(); }
  // The arm tracker reports no arm from `from` until `until` [s] (a dropout, an occlusion).
  void lose_arm(double from, double until) {
    lost_from_ = from;
    lost_until_ = until;
  }

 private:
  model::RobotModel panda_;
  HandoverSkill skill_;
  Parameters p_;
  RobotState input_;
  std::vector<Frame> poses_;
  std::size_t tool_ = 0;
  Frame object_;
  TrackedArm arm_;
  TrackedBody body_;
  expr::Capsule obstacle_;
  double lost_from_ = 0.0, lost_until_ = 0.0;
};

// Runs `with` for 4 s: it reaches, the hand's forearm row takes part, and the robot keeps the
// safe distance from the forearm (discrete time and the damper's first-order approach: within
// 2 mm of d_s).
void expect_forearm_kept(ForearmAcrossThePath& with, const Parameters& p) {
  const int row = with.skill().controller().row("avoid.hand.person_forearm");
  bool took_part = false, reached = false;
  const double closest = with.run(4.0, [&](const SkillOutput& out) {
    took_part = took_part || with.skill().controller().diagnostics().row_active[row] != 0;
    reached = reached || out.state == State::reaching;
  });
  EXPECT_TRUE(reached);
  EXPECT_TRUE(took_part) << "the forearm row never took part";
  EXPECT_GE(closest, p.avoidance.safe_distance - 0.002);
}

TEST(Avoidance, AReachAcrossTheForearmKeepsTheSafeDistance) {
  const Parameters p;
  ForearmAcrossThePath with(p);
  expect_forearm_kept(with, p);

  // Without the rows the same reach goes through the forearm: the check above can fail.
  Parameters off;
  off.avoidance.enabled = false;
  ForearmAcrossThePath without(off);
  EXPECT_LT(without.run(4.0, [](const SkillOutput&) {}), 0.0);
}

// The arm tracker loses the arm just after the offer, for the whole reach: the arm is kept where
// it was last seen on the rod, and its rows keep the robot from it. Without it the forearm's rows
// went off and the hand's took the rod's generic held end, and the reach went through the forearm
// (as in `workspace-0016`, where a dropout let the searching hand touch the person's hand).
TEST(Avoidance, AnArmLostFromViewStaysWhereItWasLastSeenOnTheRod) {
  const Parameters p;
  ForearmAcrossThePath with(p);
  with.lose_arm(0.1, 10.0);
  expect_forearm_kept(with, p);
}

// A tracked torso standing across the straight path, its axis 16 cm beside it: the torso rows take
// part and the robot keeps the safe distance; without the rows the reach goes into the torso.
TEST(Avoidance, AReachPastATrackedTorsoKeepsTheSafeDistance) {
  const Parameters p;
  ForearmAcrossThePath with(p);
  with.torso_across(0.16);
  const control::Controller& c = with.skill().controller();
  bool took_part = false;
  const double closest = with.run(4.0, [&](const SkillOutput&) {
    for (const char* name : {"avoid.hand.person_torso", "avoid.link7.person_torso"})
      took_part = took_part || c.diagnostics().row_active[c.row(name)] != 0;
  });
  EXPECT_TRUE(took_part) << "no torso row took part";
  EXPECT_GE(closest, p.avoidance.safe_distance - 0.002);

  Parameters off;
  off.avoidance.enabled = false;
  ForearmAcrossThePath without(off);
  without.torso_across(0.16);
  EXPECT_LT(without.run(4.0, [](const SkillOutput&) {}), 0.0);
}

TEST(Avoidance, ACycleWithTheRowsTakingPartAllocatesNothing) {
  ForearmAcrossThePath with{Parameters{}};
  const control::Controller& c = with.skill().controller();
  const int row = c.row("avoid.hand.person_forearm");
  int active_cycles = 0;
  const testing::AllocationCounter counter;
  with.run(3.0, [&](const SkillOutput&) { active_cycles += c.diagnostics().row_active[row]; });
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_GT(active_cycles, 100);
}

TEST(Avoidance, WithoutATrackedArmThePersonsHandIsAtTheRodsHeldEnd) {
  const model::RobotModel panda = model::RobotModel::panda(kModels);
  Parameters p;
  p.hand_mass = 0.0;
  p.avoidance.upper_arm = true;
  HandoverSkill skill(panda, p);
  const control::Controller& c = skill.controller();
  RobotState in;
  in.q = p.rest_configuration;
  skill.reset(in.q, 0.0);
  const int hand_row = c.row("avoid.hand.person_hand");
  const int forearm_row = c.row("avoid.hand.person_forearm");
  const int rod_row = c.row("avoid.link7.rod");
  // Nothing tracked: no person or rod rows.
  skill.step(in);
  EXPECT_FALSE(c.row_switched_on(hand_row));
  EXPECT_FALSE(c.row_switched_on(forearm_row));
  EXPECT_FALSE(c.row_switched_on(rod_row));
  // The rod tracked, not the arm: the hand region on the rod's axis, no forearm.
  in.object.pose.p = Vector3(0.5, 0.0, 0.4);
  in.object.valid = true;
  in.time = 1e-3;
  skill.step(in);
  EXPECT_TRUE(c.row_switched_on(hand_row));
  EXPECT_FALSE(c.row_switched_on(forearm_row));
  EXPECT_TRUE(c.row_switched_on(rod_row));
  // The arm tracked too: both.
  track_arm(in,
            {Vector3(0.5, 0.0, 0.28), Vector3(0.55, 0.0, 0.25), Vector3(0.75, 0.0, 0.15), true});
  in.time = 2e-3;
  skill.step(in);
  EXPECT_TRUE(c.row_switched_on(hand_row));
  EXPECT_TRUE(c.row_switched_on(forearm_row));
  // The body: no upper arm or torso rows until it is tracked, then both; through a dropout the
  // body stays where it was last seen, its rows on.
  const int upper_arm_row = c.row("avoid.hand.person_upper_arm");
  const int torso_row = c.row("avoid.hand.person_torso");
  EXPECT_FALSE(c.row_switched_on(upper_arm_row));
  EXPECT_FALSE(c.row_switched_on(torso_row));
  track_body(in, {Vector3(0.95, 0.1, 0.5), Vector3(1.0, 0.0, 0.2), Vector3(1.0, 0.0, 0.9), true});
  in.time = 3e-3;
  skill.step(in);
  EXPECT_TRUE(c.row_switched_on(upper_arm_row));
  EXPECT_TRUE(c.row_switched_on(torso_row));
  in.person_pelvis.valid = false;
  in.time = 4e-3;
  skill.step(in);
  EXPECT_TRUE(c.row_switched_on(upper_arm_row));
  EXPECT_TRUE(c.row_switched_on(torso_row));
  // Reset forgets it.
  skill.reset(in.q, 0.0);
  track_body(in, {});
  in.time = 0.0;
  skill.step(in);
  EXPECT_FALSE(c.row_switched_on(torso_row));
}

}  // namespace
}  // namespace baton::handover
