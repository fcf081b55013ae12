// Plan compilation: sharing, folding, sparsity, input channels, setup errors, and the real-time
// guarantees of evaluate() (no heap allocation).

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "baton/error.hpp"
#include "baton/expr/expr.hpp"
#include "expr_test_support.hpp"
#include "support/allocation_counter.hpp"

namespace baton::expr {
namespace {

// Expects a baton::Error whose message contains `needle`.
template <class F>
void expect_error(F&& f, const std::string& needle) {
  try {
    f();
    ADD_FAILURE() << "no baton::Error thrown (expected one naming '" << needle << "')";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).rfind("baton: ", 0), 0u) << e.what();
  }
}

TEST(Plan, SharedSubExpressionsAreEvaluatedOnce) {
  const ScalarExpr q = variable("q", VariableKind::joint);
  const ScalarExpr s = sin(q);     // shared
  const ScalarExpr e = s * s + s;  // mul, add
  PlanBuilder pb({q});
  const auto o1 = pb.add(e);
  const auto o2 = pb.add(s);
  const auto o3 = pb.add(e * 2.0);  // mul with a constant
  Plan plan = pb.compile();
  EXPECT_EQ(plan.num_instructions(), 4);  // sin, mul, add, mul
  plan.set_variable(0, 0.3);
  plan.evaluate();
  const double sv = std::sin(0.3);
  EXPECT_DOUBLE_EQ(plan.value(o1), sv * sv + sv);
  EXPECT_DOUBLE_EQ(plan.value(o2), sv);
  EXPECT_DOUBLE_EQ(plan.value(o3), 2.0 * (sv * sv + sv));
  EXPECT_NEAR(plan.jacobian(o1)(0, 0), (2 * sv + 1) * std::cos(0.3), 1e-15);
}

TEST(Plan, SharedChainPrefixIsNotRecomputed) {
  const auto q = test::joint_variables(7);
  const FrameExpr tool = test::panda_tool(q);
  PlanBuilder pb(q);
  pb.add(tool);
  pb.add(origin(tool));
  pb.add(rotation(tool));
  pb.add(tool * constant(Vector3(0, 0, 0.1)));
  Plan plan = pb.compile();
  EXPECT_EQ(plan.num_instructions(), 8 + 3);
}

TEST(Plan, InverseTimesIsFusedUnlessShared) {
  const auto q = test::joint_variables(2);
  const RotationExpr A = rot_x(q[0]);
  const RotationExpr B = rot_y(q[1]);
  {
    PlanBuilder pb(q);
    pb.add(inverse(A) * B);
    pb.add(inverse(frame(A)) * frame(B));
    // rot_x, rot_y, AᵀB; frame(A), frame(B), F_Aᵀ F_B
    EXPECT_EQ(pb.compile().num_instructions(), 6);
  }
  {
    const RotationExpr Ai = inverse(A);
    PlanBuilder pb(q);
    pb.add(Ai * B);
    pb.add(Ai);
    EXPECT_EQ(pb.compile().num_instructions(), 4);  // rot_x, rot_y, inverse, product
  }
}

TEST(Plan, ConstantSubTreesAreFolded) {
  const ScalarExpr q = variable("q", VariableKind::joint);
  const ScalarExpr c = sin(constant(0.5)) * 3.0 + cos(constant(0.2));
  PlanBuilder pb({q});
  const auto o = pb.add(q * c);
  const auto k = pb.add(c);
  Plan plan = pb.compile();
  EXPECT_EQ(plan.num_instructions(), 1);
  EXPECT_EQ(plan.num_constant_instructions(), 4);
  plan.set_variable(0, 2.0);
  plan.evaluate();
  const double cv = std::sin(0.5) * 3.0 + std::cos(0.2);
  EXPECT_DOUBLE_EQ(plan.value(o), 2.0 * cv);
  EXPECT_DOUBLE_EQ(plan.value(k), cv);
  EXPECT_DOUBLE_EQ(plan.jacobian(o)(0, 0), cv);
  EXPECT_EQ(plan.jacobian(k)(0, 0), 0.0);
}

TEST(Plan, ColumnsFollowTheBuilderOrderAndAbsentColumnsAreZero) {
  const ScalarExpr a = variable("a", VariableKind::joint);
  const ScalarExpr b = variable("b", VariableKind::feature);
  const ScalarExpr t = variable("t", VariableKind::time);
  PlanBuilder pb({t, b, a});
  const auto o = pb.add(vector(a, 2.0 * a, a * b));
  Plan plan = pb.compile();
  ASSERT_EQ(plan.num_variables(), 3);
  EXPECT_EQ(plan.variable_names()[0], "t");
  EXPECT_EQ(plan.variable_kinds()[1], VariableKind::feature);
  EXPECT_EQ(plan.column(a), 2);
  EXPECT_EQ(plan.column(variable("a", VariableKind::joint)), -1);  // identity by node
  plan.set_variables(Eigen::Vector3d(5.0, 3.0, 2.0));
  plan.evaluate();
  Eigen::Matrix3d expected;
  expected << 0, 0, 1, 0, 0, 2, 0, 2, 3;
  EXPECT_EQ(Eigen::Matrix3d(plan.jacobian(o)), expected);
}

TEST(Plan, InputsWithTheSameNameAndTypeAreOneChannel) {
  const ScalarExpr q = variable("q", VariableKind::joint);
  PlanBuilder pb({q});
  const auto o = pb.add(input_scalar("gain") * q + input_scalar("gain"));
  const auto v = pb.add(input_vector("p") + q * input_vector("p"));
  Plan plan = pb.compile();
  EXPECT_TRUE(plan.has_input("gain"));
  EXPECT_TRUE(plan.has_input("p"));
  EXPECT_FALSE(plan.has_input("nope"));
  plan.set_input(plan.input_scalar("gain"), 4.0);
  plan.set_input(plan.input_vector("p"), Vector3(1, 2, 3));
  plan.set_variable(0, 0.5);
  plan.evaluate();
  EXPECT_DOUBLE_EQ(plan.value(o), 6.0);
  EXPECT_DOUBLE_EQ(plan.jacobian(o)(0, 0), 4.0);
  EXPECT_EQ(plan.value(v), Vector3(1.5, 3.0, 4.5));
  expect_error([&] { (void)plan.input_vector("gain"); }, "gain");
  expect_error([&] { (void)plan.input_frame("missing"); }, "missing");
}

TEST(Plan, CopiesAreIndependent) {
  const ScalarExpr q = variable("q", VariableKind::joint);
  PlanBuilder pb({q});
  const auto o = pb.add(square(q));
  Plan a = pb.compile();
  Plan b = a;
  a.set_variable(0, 2.0);
  b.set_variable(0, 3.0);
  a.evaluate();
  b.evaluate();
  EXPECT_EQ(a.value(o), 4.0);
  EXPECT_EQ(b.value(o), 9.0);
  EXPECT_EQ(b.jacobian(o)(0, 0), 6.0);
}

TEST(Errors, NonVariableColumn) {
  const ScalarExpr q = variable("q", VariableKind::joint);
  expect_error([&] { PlanBuilder pb({q, sin(q)}); }, "column 1");
  expect_error([&] { PlanBuilder pb({input_scalar("x")}); }, "not a variable");
}

TEST(Errors, DuplicateColumn) {
  const ScalarExpr q = variable("elbow", VariableKind::joint);
  expect_error([&] { PlanBuilder pb({q, variable("w", VariableKind::joint), q}); }, "'elbow'");
}

TEST(Errors, UnlistedVariable) {
  const ScalarExpr q = variable("q1", VariableKind::joint);
  const ScalarExpr hidden = variable("wrist_3", VariableKind::joint);
  PlanBuilder pb({q});
  pb.add(frame(rot_z(q)) * frame(rot_x(hidden)));
  expect_error([&] { (void)pb.compile(); }, "'wrist_3'");
}

TEST(Errors, NaNAndInfiniteConstants) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  expect_error([&] { (void)constant(nan); }, "NaN");
  expect_error([&] { (void)ScalarExpr(std::numeric_limits<double>::infinity()); }, "constant");
  expect_error([&] { (void)constant(Vector3(0, nan, 0)); }, "constant(Vector3)");
  Frame f;
  f.p.x() = nan;
  expect_error([&] { (void)constant(f); }, "constant(Frame)");
  expect_error([&] { (void)smooth_conditional(0.0, 1.0, 2.0, 0.0); }, "width");
  expect_error([&] { (void)coord(constant(Vector3(1, 2, 3)), 3); }, "coord");
}

TEST(Errors, ZeroAxis) {
  const ScalarExpr q = variable("q", VariableKind::joint);
  expect_error([&] { (void)rot_axis(Vector3::Zero(), q); }, "zero axis");
  expect_error([&] { (void)rot_axis(constant(Vector3(0, 0, 0)), q); }, "zero axis");
  expect_error([&] { (void)translate(Vector3::Zero(), q); }, "zero axis");
}

TEST(Errors, InputTypeClash) {
  const ScalarExpr q = variable("q", VariableKind::joint);
  PlanBuilder pb({q});
  pb.add(input_scalar("target") * q);
  pb.add(origin(input_frame("target")));
  expect_error([&] { (void)pb.compile(); }, "'target'");
}

TEST(RealTime, EvaluateDoesNotAllocate) {
  const auto q = test::joint_variables(7);
  std::vector<ScalarExpr> columns = q;
  const ScalarExpr t = variable("t", VariableKind::time);
  columns.push_back(t);
  PlanBuilder pb(columns);
  const FrameExpr tf = test::panda_tool(q);
  const FrameExpr object = input_frame("object");
  const ScalarExpr s = min_jerk(t, input_scalar("t0"), 2.0);
  const auto e = pb.add(origin(tf) - lerp(origin(input_frame("start")), origin(object), s));
  const auto w = pb.add(
      log(inverse(slerp(rotation(input_frame("start")), rotation(object), s)) * rotation(tf)));
  const auto pose = pb.add(tf);
  const auto n = pb.add(norm(normalized(origin(tf)) * 0.0));
  Plan plan = pb.compile();
  const auto obj_in = plan.input_frame("object");
  const auto t0_in = plan.input_scalar("t0");
  Eigen::VectorXd x = Eigen::VectorXd::Constant(8, 0.3);
  Frame obj;
  obj.p = Vector3(0.5, 0.1, 0.4);

  testing::AllocationCounter counter;
  double sink = 0.0;
  for (int i = 0; i < 100; ++i) {
    x[7] = 0.01 * i;
    plan.set_variables(x);
    plan.set_variable(0, 0.1 * i);
    plan.set_input(obj_in, obj);
    plan.set_input(t0_in, 0.0);
    plan.evaluate();
    sink += plan.value(e).x() + plan.value(w).y() + plan.value(pose).p.z() + plan.value(n);
    sink += plan.jacobian(e)(0, 0) + plan.jacobian(w)(1, 7) + plan.jacobian(pose)(5, 6);
  }
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_TRUE(std::isfinite(sink));
  // The counter does see setup-time allocations (a plan copy).
  testing::AllocationCounter setup_counter;
  Plan copy = plan;
  EXPECT_GT(setup_counter.count(), 0u);
}

TEST(RealTime, PerCycleCallsAreNoexcept) {
  Plan plan;
  const Frame f;
  static_assert(noexcept(plan.evaluate()));
  static_assert(noexcept(plan.set_variable(0, 1.0)));
  static_assert(noexcept(plan.set_input(Input<Frame>{}, f)));
  static_assert(noexcept(plan.value(Output<Frame>{})));
  static_assert(noexcept(plan.jacobian(Output<Frame>{})));
  SUCCEED();
}

}  // namespace
}  // namespace baton::expr
