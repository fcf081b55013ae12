// The handover phases (eq. 5–12, §3.4) as specs, run on the kinematic Panda.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <numbers>
#include <random>

#include "baton/handover/phase_benchmark.hpp"
#include "baton/handover/phases.hpp"
#include "support/allocation_counter.hpp"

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

// Reaching a rod: the grasp centre ends on the rod's axis point with z_tf along the rod's axis;
// the rotation about that axis is left to the controller (rod symmetry, eq. 7–8).
TEST_F(PhaseTest, ReachingAlignsWithTheRodAndLeavesItsAxisFree) {
  for (const Profile profile : {Profile::minimum_jerk, Profile::linear}) {
    task::TaskSpec spec(panda);
    spec.add_group("reach");
    add_reaching(spec, tool, {.profile = profile}, "reach");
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
  controller.reset();
  for (int step = 0; step < 30000; ++step) {
    controller.update(q, step * kDt);
    q += controller.command() * kDt;
  }
  // eq. 13 (with DESIGN.md's sign): F_meas − F_des = K_eq,f (p_target − p_tf).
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

}  // namespace
}  // namespace baton::handover
