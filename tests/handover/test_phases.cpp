// The handover phases (eq. 5–12, §3.4) as specs, run on the kinematic Panda.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <numbers>
#include <random>

#include "baton/error.hpp"
#include "baton/handover/phases.hpp"
#include "handover/phase_benchmark.hpp"
#include "support/allocation_counter.hpp"
#include "support/renamed_panda.hpp"

namespace baton::handover {
namespace {

using expr::Frame;
using expr::Matrix3;
using expr::Vector3;

const std::filesystem::path kModels = std::filesystem::path(BATON_SOURCE_DIR) / "models";
constexpr double kDt = 1e-3;

TEST(ClosestSymmetricRotation, KeepsTheAxisAndMaximisesTheTrace) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const Matrix3 R_obj =
        Eigen::AngleAxisd(3.0 * u(rng), Vector3(u(rng), u(rng), u(rng)).normalized())
            .toRotationMatrix();
    const Matrix3 R_tf =
        Eigen::AngleAxisd(3.0 * u(rng), Vector3(u(rng), u(rng), u(rng)).normalized())
            .toRotationMatrix();
    const Matrix3 R = closest_symmetric_rotation(R_obj, R_tf);
    EXPECT_LT((R.col(2) - R_obj.col(2)).norm(), 1e-12);
    EXPECT_LT((R.transpose() * R - Matrix3::Identity()).norm(), 1e-12);
    const double best = (R_tf.transpose() * R).trace();
    for (int k = 0; k < 36; ++k) {
      const Matrix3 other =
          R_obj * Eigen::AngleAxisd(k * std::numbers::pi / 18, Vector3::UnitZ()).toRotationMatrix();
      EXPECT_LE((R_tf.transpose() * other).trace(), best + 1e-12);
    }
  }
}

class PhaseTest : public ::testing::Test {
 protected:
  model::RobotModel panda = model::RobotModel::panda(kModels);
  expr::FrameExpr tool = panda.pose("panda_grasp_centre");
};

// Reaching a rod as in the paper (eq. 7–8, no standoff): the grasp centre ends on the rod's axis
// point with z_tf along the rod's axis; the rotation about that axis is left to the controller.
TEST_F(PhaseTest, ReachingAlignsWithTheRodAndLeavesItsAxisFree) {
  for (const Profile profile : {Profile::minimum_jerk, Profile::linear}) {
    task::TaskSpec spec(panda);
    spec.add_group("reach");
    ReachingParameters parameters = ReachingParameters::paper();
    parameters.profile = profile;
    add_reaching(spec, tool, parameters, "reach");
    control::Controller controller(spec);
    Eigen::VectorXd q = model::panda_ready_configuration();
    const Frame start = panda.link_pose("panda_grasp_centre", q);
    Frame object;
    object.p = Vector3(0.5, 0.2, 0.40);
    object.R = Eigen::AngleAxisd(0.5, Vector3(1, 1, 0).normalized()).toRotationMatrix();
    const Frame goal{closest_symmetric_rotation(object.R, start.R), object.p};
    controller.set_input(controller.input_frame(ReachingInputs::start), start);
    controller.set_input(controller.input_frame(ReachingInputs::goal), goal);
    controller.set_input(controller.input_rotation(ReachingInputs::object), object.R);
    controller.set_input(controller.input_scalar(ReachingInputs::t0), 0.0);
    controller.set_input(controller.input_scalar(ReachingInputs::duration), 1.5);
    controller.reset();
    double max_path_error = 0.0;
    for (int step = 0; step < 4000; ++step) {
      ASSERT_EQ(controller.update(q, step * kDt), control::Status::ok);
      q += controller.command() * kDt;
      max_path_error = std::max(max_path_error, std::abs(controller.diagnostics().error[0]));
    }
    const Frame end = panda.link_pose("panda_grasp_centre", q);
    EXPECT_LT((end.p - object.p).norm(), 1e-3);
    EXPECT_LT(end.R.col(2).cross(object.R.col(2)).norm(), 1e-3);
    EXPECT_GT(end.R.col(2).dot(object.R.col(2)), 0.0);
    EXPECT_LT(max_path_error, 0.05);    // the set point is followed closely
    ASSERT_EQ(spec.rows().size(), 5u);  // 3 position rows, rotation x and y only
  }
}

// The default reaching: the goal's approach direction within the cone around the direction of
// travel, the set point turning on the way to the pre-grasp point (standoff behind the goal along
// x_goal), then straight along x_goal; the axis rotation row follows at its low weight.
TEST_F(PhaseTest, ReachingTurnsFirstThenApproachesAlongThePalm) {
  const ReachingParameters parameters;  // standoff 0.1 m, approach share 0.35, cone 20°
  task::TaskSpec spec(panda);
  spec.add_group("reach");
  add_reaching(spec, tool, parameters, "reach");
  ASSERT_EQ(spec.rows().size(), 6u);
  EXPECT_EQ(spec.rows().back().name, "reach.axis_rotation.z");
  control::Controller controller(spec);
  Eigen::VectorXd q = model::panda_ready_configuration();
  const Frame start = panda.link_pose("panda_grasp_centre", q);
  Frame object;
  object.p = Vector3(0.55, -0.05, 0.42);
  object.R = Eigen::AngleAxisd(0.2, Vector3::UnitX()).toRotationMatrix();
  const Vector3 travel = object.p - start.p;
  const Frame goal{closest_symmetric_rotation(object.R, start.R, travel, parameters.approach_cone),
                   object.p};
  // The closest member would turn the back of the hand to the rod (x_tf points down at the ready
  // pose, y_tf to −y); the cone turns the palm to the direction of travel.
  const Vector3 along = (travel - travel.dot(object.R.col(2)) * object.R.col(2)).normalized();
  EXPECT_LT(closest_symmetric_rotation(object.R, start.R).col(0).dot(along), 0.0);
  EXPECT_GE(goal.R.col(0).dot(along), std::cos(parameters.approach_cone) - 1e-12);
  const double duration = 2.0;
  controller.set_input(controller.input_frame(ReachingInputs::start), start);
  controller.set_input(controller.input_frame(ReachingInputs::goal), goal);
  controller.set_input(controller.input_rotation(ReachingInputs::object), object.R);
  controller.set_input(controller.input_scalar(ReachingInputs::t0), 0.0);
  controller.set_input(controller.input_scalar(ReachingInputs::duration), duration);
  controller.reset();
  const double turn_end = (1.0 - parameters.approach_share) * duration;
  double worst_off_axis = 0.0;
  for (int step = 0; step < 4000; ++step) {
    const double t = step * kDt;
    ASSERT_EQ(controller.update(q, t), control::Status::ok);
    q += controller.command() * kDt;
    const Frame now = panda.link_pose("panda_grasp_centre", q);
    if (t > turn_end + 0.1 && t < duration) {
      // On the final segment the tool stays on the approach line through the goal.
      const Vector3 d = now.p - goal.p;
      worst_off_axis = std::max(worst_off_axis, (d - d.dot(goal.R.col(0)) * goal.R.col(0)).norm());
    }
    if (step == static_cast<int>(turn_end / kDt)) {
      EXPECT_LT((now.p - (goal.p - parameters.standoff * goal.R.col(0))).norm(), 0.02);
    }
  }
  EXPECT_LT(worst_off_axis, 0.01);
  const Frame end = panda.link_pose("panda_grasp_centre", q);
  EXPECT_LT((end.p - goal.p).norm(), 1e-3);
  EXPECT_LT((end.R - goal.R).norm(), 5e-3);  // the axis rotation followed too
}

TEST_F(PhaseTest, PassingHasTheStiffnessOfEquation15) {
  const PassingParameters parameters;
  const Vector3 k_f = parameters.equivalent_stiffness_force();
  EXPECT_NEAR(k_f.x(), 200.0, 1e-12);
  EXPECT_NEAR(k_f.y(), 70.0, 1e-12);
  EXPECT_NEAR(k_f.z(), 170.0, 1e-12);
  task::TaskSpec spec(panda);
  spec.add_group("pass");
  add_passing(spec, tool, parameters, "pass");
  control::Controller controller(spec);
  Eigen::VectorXd q = model::panda_ready_configuration();
  const Frame start = panda.link_pose("panda_grasp_centre", q);
  const Vector3 force(3.0, -2.0, 12.0);  // what the robot exerts on the person [N]
  controller.set_input(controller.input_vector(PassingInputs::target_position), start.p);
  controller.set_input(controller.input_rotation(PassingInputs::target_rotation), start.R);
  controller.set_input(controller.input_vector(PassingInputs::force), force);
  controller.set_input(controller.input_vector(PassingInputs::moment), Vector3::Zero());
  controller.set_input(controller.input_scalar(PassingInputs::desired_share), 1.0);
  controller.reset();
  for (int step = 0; step < 30000; ++step) {
    controller.update(q, step * kDt);
    q += controller.command() * kDt;
  }
  // eq. 13 (with docs/conventions.md's sign): F_meas − F_des = K_eq,f (p_target − p_tf).
  const Vector3 deflection = start.p - panda.link_pose("panda_grasp_centre", q).p;
  const Vector3 predicted = (force - parameters.desired_force).cwiseQuotient(k_f);
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(deflection[i], predicted[i], 0.01 * std::abs(predicted[i]));
}

TEST_F(PhaseTest, RetractingReachesTheJointGoal) {
  task::TaskSpec spec(panda);
  spec.add_group("retract");
  add_retracting(spec, {}, "retract");
  control::Controller controller(spec);
  Eigen::VectorXd q = model::panda_ready_configuration();
  Eigen::VectorXd goal(7);
  goal << 0.4, -0.2, -0.3, -2.0, 0.3, 1.9, 0.2;
  for (int i = 0; i < 7; ++i) {
    controller.set_input(controller.input_scalar(RetractingInputs::q_start(i)), q[i]);
    controller.set_input(controller.input_scalar(RetractingInputs::q_goal(i)), goal[i]);
  }
  controller.set_input(controller.input_scalar(RetractingInputs::t0), 0.0);
  controller.set_input(controller.input_scalar(RetractingInputs::duration), 2.0);
  controller.reset();
  for (int step = 0; step < 4000; ++step) {
    ASSERT_EQ(controller.update(q, step * kDt), control::Status::ok);
    q += controller.command() * kDt;
  }
  EXPECT_LT((q - goal).norm(), 1e-4);
}

TEST(PhaseBenchmarkWorkloads, RunWithoutAllocationOrFailure) {
  for (const auto phase : {PhaseBenchmark::Phase::reaching, PhaseBenchmark::Phase::passing}) {
    PhaseBenchmark workload(kModels, phase);
    std::uint64_t allocations = 0;
    for (int i = 0; i < 7000; ++i) {
      testing::AllocationCounter counter;
      ASSERT_EQ(workload.step(), control::Status::ok) << "cycle " << i;
      allocations += counter.count();
    }
    EXPECT_EQ(allocations, 0u);
  }
}

// The workloads take the tool, the wrist, the elbow and the start from the robot's description,
// no link by name: a copy of the Panda with every name changed (tests/support/renamed_panda.hpp)
// runs the same motion as the Panda, also with the scaling workload's clearance rows.
TEST(PhaseBenchmarkWorkloads, ARenamedPandaRunsThePandasMotion) {
  const test::RenamedPanda files = test::write_renamed_panda(
      kModels, std::filesystem::path(BATON_BINARY_DIR) / "tests" / "renamed_panda_handover");
  model::LoadOptions options;
  options.description = files.description;
  const model::RobotModel renamed = model::RobotModel::load(files.urdf, files.limits, options);
  ASSERT_EQ(renamed.description().tool, "gripper_tcp");
  const auto clearance = PhaseBenchmark::clearance_rows(30);
  for (const auto phase : {PhaseBenchmark::Phase::reaching, PhaseBenchmark::Phase::passing}) {
    for (const bool extended : {false, true}) {
      const PhaseBenchmark::Extend extend = extended ? clearance : PhaseBenchmark::Extend{};
      PhaseBenchmark panda(kModels, phase, extend);
      PhaseBenchmark arm(renamed, phase, extend);
      ASSERT_EQ(arm.controller().num_rows(), panda.controller().num_rows());
      for (int i = 0; i < 3500; ++i) {
        ASSERT_EQ(panda.step(), control::Status::ok) << "cycle " << i;
        ASSERT_EQ(arm.step(), control::Status::ok) << "cycle " << i;
      }
      EXPECT_GT((panda.q() - model::panda_ready_configuration()).norm(), 0.05);
      EXPECT_LT((arm.q() - panda.q()).norm(), 1e-9) << "extended " << extended;
    }
  }
}

TEST(PhaseBenchmarkWorkloads, NeedARobotDescription) {
  const model::RobotModel bare = model::RobotModel::load(kModels / "panda" / "panda.urdf",
                                                         kModels / "panda" / "panda_limits.yaml");
  EXPECT_THROW(PhaseBenchmark(bare, PhaseBenchmark::Phase::reaching), Error);
}

}  // namespace
}  // namespace baton::handover
