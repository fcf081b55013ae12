// Nothing in the simulated world, the trial or the skill's avoidance rows depends on the Panda's
// link names: a copy of the Panda with every name changed (generated from the shipped URDF,
// limits and robot description, tests/support/renamed_panda.hpp) runs the same trial, and the
// world's self-collision pairs follow its description.

#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "baton/error.hpp"
#include "baton/handover/avoidance.hpp"
#include "baton/handover/parameters.hpp"
#include "baton/model/robot_model.hpp"
#include "baton/sim/trial.hpp"
#include "baton/sim/world.hpp"
#include "baton/task/task_spec.hpp"
#include "support/renamed_panda.hpp"

namespace baton::sim {
namespace {

const std::filesystem::path kModels = std::filesystem::path(BATON_SOURCE_DIR) / "models";

const model::RobotModel& panda() {
  static const model::RobotModel model = model::RobotModel::panda(kModels);
  return model;
}

const test::RenamedPanda& renamed_files() {
  static const test::RenamedPanda files = test::write_renamed_panda(
      kModels, std::filesystem::path(BATON_BINARY_DIR) / "tests" / "renamed_panda_sim");
  return files;
}

model::RobotModel load_renamed(const std::string& description_text = {}) {
  const test::RenamedPanda& f = renamed_files();
  model::LoadOptions options;
  options.description = f.description;
  if (description_text.empty()) return model::RobotModel::load(f.urdf, f.limits, options);
  model::RobotModel m = model::RobotModel::load(f.urdf, f.limits);
  m.set_description(model::RobotDescription::parse(description_text, m, "edited"));
  return m;
}

const model::RobotModel& renamed() {
  static const model::RobotModel model = load_renamed();
  return model;
}

TEST(RenamedRobot, RunsTheSameTrialAsThePanda) {
  const TrialSpec spec = load_trial(kModels / "scenarios" / "demo_fig7.yaml");
  handover::Parameters params;
  params.robot_to_human = true;
  const TrialSummary a = run_trial(panda(), spec, params);
  const TrialSummary b = run_trial(renamed(), spec, params);
  ASSERT_TRUE(a.success) << a.failure.value_or("");
  ASSERT_TRUE(b.success) << b.failure.value_or("");
  EXPECT_TRUE(b.collisions.empty());
  EXPECT_EQ(b.violations.total(), 0u);
  EXPECT_EQ(b.cycles, a.cycles);
  ASSERT_EQ(b.transitions.size(), a.transitions.size());
  for (std::size_t i = 0; i < a.transitions.size(); ++i) {
    EXPECT_EQ(b.transitions[i].to, a.transitions[i].to) << i;
    EXPECT_NEAR(b.transitions[i].t, a.transitions[i].t, 1e-9) << i;
  }
  ASSERT_TRUE(a.handover_time_s && b.handover_time_s);
  EXPECT_NEAR(*b.handover_time_s, *a.handover_time_s, 1e-9);
  EXPECT_NEAR(b.max_contact_force_n, a.max_contact_force_n, 1e-6);
}

TEST(RenamedRobot, TheAvoidanceRowsTakeTheDescriptionsNames) {
  handover::AvoidanceParameters p;
  task::TaskSpec panda_spec(panda()), arm_spec(renamed());
  const handover::AvoidanceConstraints a = handover::add_avoidance(panda_spec, p);
  const handover::AvoidanceConstraints b = handover::add_avoidance(arm_spec, p);
  // Link 5 carries two capsules (the second one's rows end in "b").
  EXPECT_EQ(a.self,
            (std::vector<std::string>{"self.link5.hand", "self.link5b.hand", "self.link2.link5",
                                      "self.link2.link5b", "self.link2.link7"}));
  EXPECT_EQ(b.self, (std::vector<std::string>{"self.segment5.palm", "self.segment5b.palm",
                                              "self.segment2.segment5", "self.segment2.segment5b",
                                              "self.segment2.segment7"}));
  EXPECT_EQ(b.person_hand.size(), a.person_hand.size());
  EXPECT_EQ(b.person_forearm.size(), a.person_forearm.size());
  EXPECT_EQ(b.rod.size(), a.rod.size());
  EXPECT_EQ(arm_spec.constraints().size(), panda_spec.constraints().size());
}

// Joint 2 at 1.5 rad with the elbow stretched: only links 1 and 3's capsules overlap (their
// distance depends on q2 alone, test World.PandaLink1AndLink3NeverCollide). The world reports
// the overlap as a self-collision unless the description lists the pair in never_collide.
std::vector<std::string> self_collisions(const model::RobotModel& m) {
  Scenario s;
  s.q0 = m.description().ready;
  s.q0[1] = 1.5;
  s.q0[3] = -0.5;
  s.human.start_time = 100.0;
  s.world.table_height = -2.0;
  World world(m, s);
  const Eigen::VectorXd still = Eigen::VectorXd::Zero(7);
  for (int k = 0; k < 10; ++k)
    world.step(still, handover::HandCommand::open);
  std::vector<std::string> pairs;
  for (const CollisionEvent& e : world.collisions()) {
    pairs.push_back(std::string(to_string(e.kind)) + " " + std::string(e.link) + " " +
                    std::string(e.other));
  }
  return pairs;
}

TEST(RenamedRobot, TheWorldsSelfCollisionPairsFollowTheDescription) {
  EXPECT_TRUE(self_collisions(renamed()).empty());
  std::string text = test::read_text(renamed_files().description);
  const std::string pair = "  - [arm_segment1, arm_segment3]\n";
  const auto at = text.find(pair);
  ASSERT_NE(at, std::string::npos);
  text.erase(at, pair.size());
  const std::vector<std::string> found = self_collisions(load_renamed(text));
  ASSERT_EQ(found.size(), 1u);
  EXPECT_TRUE(found[0] == "self arm_segment1 arm_segment3" ||
              found[0] == "self arm_segment3 arm_segment1")
      << found[0];
}

TEST(RenamedRobot, AWorldNeedsADescription) {
  const test::RenamedPanda& f = renamed_files();
  const auto bare =
      std::make_shared<const model::RobotModel>(model::RobotModel::load(f.urdf, f.limits));
  try {
    World world(bare, Scenario{});
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("robot 'renamed_arm' has no robot description"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace baton::sim
