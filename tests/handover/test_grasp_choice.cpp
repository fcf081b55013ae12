// The grasp choice (grasp_choice.hpp): its cost's terms, the hand turned about its approach axis
// when the other orientation is at a joint limit, and the hysteresis.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <numbers>

#include "baton/error.hpp"
#include "baton/handover/grasp_choice.hpp"
#include "baton/handover/parameters.hpp"
#include "baton/handover/phases.hpp"
#include "handover/offer_scene.hpp"
#include "support/allocation_counter.hpp"

namespace baton::handover {
namespace {

using expr::Frame;
using expr::Matrix3;
using expr::Vector3;

const std::filesystem::path kModels = std::filesystem::path(BATON_SOURCE_DIR) / "models";

const Vector3 kHigh(0.1911, 0.1059, 0.9026);  // workspace-0908 (seed 1): 0.22 m from the axis
const Vector3 kHighAxis(0.6881, 0.0526, 0.7237);

struct Chooser {
  model::RobotModel panda = model::RobotModel::panda(kModels);
  Eigen::VectorXd q = panda.description().ready;  // where the world's robot starts
  GraspChooser make(const GraspChoiceParameters& p = Parameters{}.grasp_choice) const {
    return GraspChooser(panda, panda.link_index("panda_grasp_centre"), p);
  }
};

// The candidate the approach-cone rule alone takes (the member evaluated first, not flipped).
const GraspCandidate& old_choice(const GraspChooser& c) {
  return c.candidates().front();
}

TEST(GraspChoice, TheFlippedHandIsChosenWhenTheOtherIsAtAJointLimit) {
  // A high offer close to the base, the rod tilted away: from the ready pose the approach-cone
  // rule's member's solution has joint 7 within 0.2 rad of its upper limit (2.8973 rad); in the
  // world the reach ran into the limit there, and the rod struck the back of the hand. The hand
  // turned by π about its approach axis holds the same rod with joint 7 π lower.
  const Chooser f;
  GraspChooser chooser = f.make();
  const double upper = f.panda.position_upper()[6];
  chooser.choose(offer_scene(f.panda, f.q, kHigh, kHighAxis), f.q);
  const GraspCandidate& old = old_choice(chooser);
  ASSERT_FALSE(old.flipped);
  EXPECT_GT(old.last_joint, upper - Parameters{}.grasp_choice.limit_margin)
      << "the old choice is not at the limit";
  EXPECT_GT(old.limit, 0.0);
  const GraspCandidate& chosen = chooser.chosen();
  EXPECT_TRUE(chosen.flipped);
  EXPECT_LT(chosen.last_joint, upper - Parameters{}.grasp_choice.limit_margin);
  EXPECT_LT(chosen.cost, old.cost);
  // Both hold the same rod: the flipped hand's last joint is the member's turned by π.
  const GraspCandidate& twin = chooser.candidates()[1];
  EXPECT_TRUE(twin.flipped);
  EXPECT_NEAR(std::abs(twin.last_joint - old.last_joint), std::numbers::pi, 1e-9);
  // The goal rotation: the rod's axis along −z of {tf}, the approach normal to it.
  const Matrix3 R = chooser.goal_rotation(offer_scene(f.panda, f.q, kHigh, kHighAxis).object.R);
  EXPECT_NEAR(R.col(2).dot(kHighAxis.normalized()), -1.0, 1e-9);
  EXPECT_NEAR(R.col(0).dot(kHighAxis.normalized()), 0.0, 1e-9);
}

TEST(GraspChoice, ANominalOfferKeepsTheApproachConeRulesGrasp) {
  // The default offer in front of the robot, a vertical rod: the rule's member is far from the
  // limits and costs least within the hysteresis of the best.
  const Chooser f;
  GraspChooser chooser = f.make();
  const GraspScene s = offer_scene(f.panda, f.q, Vector3(0.55, 0.0, 0.40), Vector3::UnitZ());
  chooser.choose(s, f.q);
  const GraspCandidate& old = old_choice(chooser);
  EXPECT_DOUBLE_EQ(old.limit, 0.0);
  EXPECT_LT(old.reach, 0.1);  // reachable: the solve converged
  EXPECT_LE(old.cost, chooser.chosen().cost + Parameters{}.grasp_choice.hysteresis);
  EXPECT_FALSE(chooser.chosen().flipped);
}

TEST(GraspChoice, HysteresisKeepsTheChoiceUntilAnotherIsMuchCheaper) {
  const Chooser f;
  GraspChoiceParameters p;
  const GraspScene nominal = offer_scene(f.panda, f.q, Vector3(0.55, 0.0, 0.40), Vector3::UnitZ());
  const GraspScene high = offer_scene(f.panda, f.q, kHigh, kHighAxis);
  // Evaluated again on the same offer, the choice stays (no chatter).
  GraspChooser chooser = f.make(p);
  EXPECT_TRUE(chooser.choose(nominal, f.q));
  EXPECT_FALSE(chooser.choose(nominal, f.q));
  // The offer moves to where the held (unflipped) hand is at the joint limit: with a hysteresis
  // above the difference the choice stays; with the default it changes to the flipped hand.
  p.hysteresis = 1e3;
  GraspChooser sticky = f.make(p);
  sticky.choose(nominal, f.q);
  EXPECT_FALSE(sticky.choose(high, f.q));
  EXPECT_FALSE(sticky.chosen().flipped);
  EXPECT_TRUE(chooser.choose(high, f.q));
  EXPECT_TRUE(chooser.chosen().flipped);
  // A small motion of the rod does not make the choice due; a large one does.
  Frame moved = high.object;
  moved.p.x() += 0.5 * p.replan_distance;
  EXPECT_FALSE(chooser.due(moved));
  moved.p.x() += p.replan_distance;
  EXPECT_TRUE(chooser.due(moved));
  chooser.reset();
  EXPECT_FALSE(chooser.has_choice());
  EXPECT_TRUE(chooser.due(high.object));
}

TEST(GraspChoice, EvaluatingAllocatesNothing) {
  const Chooser f;
  GraspChooser chooser = f.make();
  const GraspScene s = offer_scene(f.panda, f.q, kHigh, kHighAxis);
  chooser.choose(s, f.q);
  baton::testing::AllocationCounter counter;
  chooser.choose(s, f.q);
  (void)chooser.goal_rotation(s.object.R);
  EXPECT_EQ(counter.count(), 0u);
}

TEST(GraspChoice, ParametersOutOfRangeNameTheKey) {
  GraspChoiceParameters p;
  p.members = 0;
  try {
    p.validate("f.yaml");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("grasp_choice.members"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)parse_parameters("grasp_choice: {hysteresis: -1}", "p.yaml"), Error);
  EXPECT_THROW((void)parse_parameters("grasp_choice: {members: 2.5}", "p.yaml"), Error);
  EXPECT_EQ(
      parse_parameters("grasp_choice: {members: 7, enabled: false}", "p.yaml").grasp_choice.members,
      7);
}

}  // namespace
}  // namespace baton::handover
