// The Panda-like chain tool pose and the reaching task functions of the paper (eq. 5–8): values
// against numeric forward kinematics, Jacobians w.r.t. 7 joints and time against central finite
// differences at many seeded random configurations.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "baton/expr/expr.hpp"
#include "expr_test_support.hpp"

namespace baton::expr {
namespace {

constexpr double kPi = std::numbers::pi;

Eigen::VectorXd random_q(std::mt19937& rng, int n) {
  std::uniform_real_distribution<double> u(-2.8, 2.8);
  Eigen::VectorXd q(n);
  for (int i = 0; i < n; ++i)
    q[i] = u(rng);
  return q;
}

TEST(Chain, PandaToolPoseAndGeometricJacobian) {
  const auto q = test::joint_variables(7);
  PlanBuilder pb(q);
  const auto tool = pb.add(test::panda_tool(q));
  Plan plan = pb.compile();
  // 1 revolute joint after a folded constant, 6 fused origin+joint, 1 flange offset.
  EXPECT_EQ(plan.num_instructions(), 8);
  // Sparsity: link k carries k derivative columns (6 rows each), the flange offset 7; plus the
  // zero block (6) and the variables' unit blocks (7). The tool's block is its dense Jacobian.
  EXPECT_EQ(plan.derivative_arena_size(), 6 + 7 + 6 * (1 + 2 + 3 + 4 + 5 + 6 + 7) + 6 * 7);
  std::mt19937 rng(61);
  for (int trial = 0; trial < 300; ++trial) {
    const Eigen::VectorXd x = random_q(rng, 7);
    plan.set_variables(x);
    plan.evaluate();
    const Frame ref = test::panda_fk(x);
    ASSERT_NEAR((plan.value(tool).p - ref.p).norm(), 0.0, 1e-14);
    ASSERT_NEAR((plan.value(tool).R - ref.R).norm(), 0.0, 1e-14);
    ASSERT_LT(test::jacobian_error(plan, tool, x), 1e-6);
  }
}

TEST(Chain, LinkKDependsOnKJoints) {
  const auto q = test::joint_variables(7);
  PlanBuilder pb(q);
  std::vector<Output<Frame>> links;
  FrameExpr T = constant(Frame{});
  const auto origins = test::panda_origins();
  for (int i = 0; i < 7; ++i) {
    T = T * constant(origins[static_cast<std::size_t>(i)]) *
        frame(rot_axis(Vector3::UnitZ(), q[static_cast<std::size_t>(i)]));
    links.push_back(pb.add(T));
  }
  Plan plan = pb.compile();
  // Every link pose is an output, so the intermediate T·Origin is not shared and still fused.
  EXPECT_EQ(plan.num_instructions(), 7);
  // Derivative storage: Σ_k 6·k doubles for the links (+ header and dense output copies).
  std::mt19937 rng(62);
  const Eigen::VectorXd x = random_q(rng, 7);
  plan.set_variables(x);
  plan.evaluate();
  for (int k = 0; k < 7; ++k) {
    const auto J = plan.jacobian(links[static_cast<std::size_t>(k)]);
    for (int j = k + 1; j < 7; ++j)
      EXPECT_EQ(J.col(j).norm(), 0.0) << k << " " << j;
    EXPECT_NEAR(J.col(k).tail<3>().norm(), 1.0, 1e-14);  // the joint's own axis
    EXPECT_LT(test::jacobian_error(plan, links[static_cast<std::size_t>(k)], x), 1e-6);
  }
}

struct Reaching {
  std::vector<ScalarExpr> q = test::joint_variables(7);
  ScalarExpr t = variable("time", VariableKind::time);
  Output<Vector3> e_transl;
  Output<Vector3> e_rot;
  Output<double> e_rot_x, e_rot_y;
  Output<Frame> tool;
  Plan plan;

  Reaching() {
    std::vector<ScalarExpr> columns = q;
    columns.push_back(t);
    PlanBuilder pb(columns);
    const FrameExpr tf = test::panda_tool(q);
    const FrameExpr start = input_frame("start");
    const FrameExpr object = input_frame("object");
    const ScalarExpr s = min_jerk(t, input_scalar("t0"), input_scalar("duration"));
    const VectorExpr p_traj = lerp(origin(start), origin(object), s);
    const RotationExpr R_traj = slerp(rotation(start), rotation(object), s);
    const VectorExpr w_err = log(inverse(R_traj) * rotation(tf));  // eq. 6
    const VectorExpr w_obj = inverse(rotation(object)) * w_err;    // eq. 7–8
    e_transl = pb.add(origin(tf) - p_traj);                        // eq. 5
    e_rot = pb.add(w_err);
    e_rot_x = pb.add(x(w_obj));
    e_rot_y = pb.add(y(w_obj));
    tool = pb.add(tf);
    plan = pb.compile();
  }
};

TEST(Chain, ReachingTaskFunctionsEq5To8) {
  Reaching r;
  Plan& plan = r.plan;
  const auto start = plan.input_frame("start");
  const auto object = plan.input_frame("object");
  const auto t0 = plan.input_scalar("t0");
  const auto duration = plan.input_scalar("duration");
  std::mt19937 rng(71);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Frame obj;
  for (int trial = 0; trial < 300; ++trial) {
    Eigen::VectorXd x(8);
    x.head<7>() = random_q(rng, 7);
    const Frame tf = test::panda_fk(x.head<7>());
    // The object moves (every 10 trials a new measured pose; re-planned from the current pose).
    if (trial % 10 == 0) {
      obj.R = test::random_rotation(rng);
      obj.p = Vector3(0.5 + 0.2 * u(rng), 0.3 * u(rng), 0.4 + 0.2 * u(rng));
    }
    const double T0 = 2.0 + u(rng), D = 1.5;
    x[7] = T0 - 0.2 + (D + 0.4) * 0.5 * (u(rng) + 1.0);
    plan.set_input(start, tf);
    plan.set_input(object, obj);
    plan.set_input(t0, T0);
    plan.set_input(duration, D);
    plan.set_variables(x);
    plan.evaluate();

    // Values by hand.
    const double tau = std::clamp((x[7] - T0) / D, 0.0, 1.0);
    const double s = tau * tau * tau * (10 - 15 * tau + 6 * tau * tau);
    const Vector3 p_traj = tf.p + s * (obj.p - tf.p);
    EXPECT_NEAR((plan.value(r.e_transl) - (tf.p - p_traj)).norm(), 0.0, 1e-13);
    const Eigen::AngleAxisd rel(tf.R.transpose() * obj.R);
    const Matrix3 R_traj = tf.R * Eigen::AngleAxisd(s * rel.angle(), rel.axis()).toRotationMatrix();
    const Eigen::AngleAxisd err(R_traj.transpose() * tf.R);
    const Vector3 w_err = err.angle() * err.axis();
    EXPECT_NEAR((plan.value(r.e_rot) - w_err).norm(), 0.0, 1e-9);
    EXPECT_NEAR(plan.value(r.e_rot_x), (obj.R.transpose() * w_err).x(), 1e-9);

    // Jacobians w.r.t. the 7 joints and time.
    ASSERT_LT(test::jacobian_error(plan, r.e_transl, x), 1e-6);
    ASSERT_LT(test::jacobian_error(plan, r.e_rot, x), 1e-6);
    ASSERT_LT(test::jacobian_error(plan, r.e_rot_x, x), 1e-6);
    ASSERT_LT(test::jacobian_error(plan, r.e_rot_y, x), 1e-6);
    // The tool pose does not depend on time; the translation error's joint part is J_p.
    plan.set_variables(x);
    plan.evaluate();
    EXPECT_EQ(plan.jacobian(r.tool).col(7).norm(), 0.0);
    EXPECT_EQ(
        (plan.jacobian(r.e_transl).leftCols<7>() - plan.jacobian(r.tool).topRows<3>().leftCols<7>())
            .norm(),
        0.0);
  }
}

TEST(Chain, ReachingNearConvergedAndNearHalfTurn) {
  // e_rot near 0 (tool at the set point) and near π (object turned half around).
  Reaching r;
  Plan& plan = r.plan;
  std::mt19937 rng(72);
  for (double angle : {1e-9, 1e-6, 1e-3, kPi / 2, kPi - 0.01, kPi - 0.002}) {
    for (int trial = 0; trial < 20; ++trial) {
      Eigen::VectorXd x(8);
      x.head<7>() = random_q(rng, 7);
      x[7] = 10.0;  // after the trajectory: set point = object
      const Frame tf = test::panda_fk(x.head<7>());
      Frame obj = tf;
      obj.R = tf.R * Eigen::AngleAxisd(angle, test::random_unit(rng)).toRotationMatrix();
      plan.set_input(plan.input_frame("start"), tf);
      plan.set_input(plan.input_frame("object"), obj);
      plan.set_input(plan.input_scalar("t0"), 0.0);
      plan.set_input(plan.input_scalar("duration"), 1.0);
      plan.set_variables(x);
      plan.evaluate();
      EXPECT_NEAR(plan.value(r.e_rot).norm(), angle, 1e-9);
      const double h = std::min(1e-6, 0.1 * (kPi - angle));
      ASSERT_LT(test::jacobian_error(plan, r.e_rot, x, h), 1e-6) << angle;
      ASSERT_LT(test::jacobian_error(plan, r.e_rot_x, x, h), 1e-6) << angle;
    }
  }
}

}  // namespace
}  // namespace baton::expr
