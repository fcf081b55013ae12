// Subset evaluation: evaluate(OutputSet) runs only the instructions the chosen outputs depend on
// (counted), gives bitwise the values and Jacobians of a full evaluate(), leaves the other outputs
// untouched, and allocates nothing; evaluate_values(OutputSet) is the value-only pre-check.

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "baton/expr/expr.hpp"
#include "expr_test_support.hpp"
#include "support/allocation_counter.hpp"

namespace baton::expr {
namespace {

// Every link frame of the Panda-like chain (link i after joint i).
std::vector<FrameExpr> panda_links(const std::vector<ScalarExpr>& q) {
  std::vector<FrameExpr> links;
  FrameExpr T = constant(Frame{});
  const auto origins = test::panda_origins();
  for (std::size_t i = 0; i < origins.size(); ++i) {
    T = T * constant(origins[i]) * frame(rot_axis(Vector3::UnitZ(), q[i]));
    links.push_back(T);
  }
  return links;
}

TEST(Subset, RunsOnlyTheInstructionsOfItsOutputs) {
  auto columns = test::joint_variables(7);
  const ScalarExpr t = variable("t", VariableKind::time);
  columns.push_back(t);
  const auto q = std::vector<ScalarExpr>(columns.begin(), columns.begin() + 7);
  PlanBuilder pb(columns);
  const auto tool = pb.add(origin(test::panda_tool(q)));
  const auto clock = pb.add(sin(t) * cos(t));  // sin, cos, mul: shares nothing with the chain
  Plan plan = pb.compile();
  OutputSet set = plan.output_set();
  set.insert(clock);
  EXPECT_EQ(set.count(), 1);
  EXPECT_EQ(plan.num_instructions(set), 3);
  set.insert(tool);
  EXPECT_EQ(plan.num_instructions(set), plan.num_instructions());
  set.erase(tool);

  Eigen::VectorXd x = Eigen::VectorXd::Constant(8, 0.2);
  plan.set_variables(x);
  plan.evaluate();
  EXPECT_EQ(plan.instructions_executed(), static_cast<std::uint64_t>(plan.num_instructions()));
  const Vector3 tool_before = plan.value(tool);
  const Eigen::MatrixXd tool_jacobian_before = plan.jacobian(tool);

  x.setConstant(0.7);
  plan.set_variables(x);
  const std::uint64_t before = plan.instructions_executed();
  plan.evaluate(set);
  EXPECT_EQ(plan.instructions_executed() - before, 3u);  // the chain's instructions did not run
  EXPECT_DOUBLE_EQ(plan.value(clock), std::sin(0.7) * std::cos(0.7));
  EXPECT_DOUBLE_EQ(plan.jacobian(clock)(0, 7), std::cos(1.4));
  // The inactive output keeps what the last evaluation left.
  EXPECT_EQ(plan.value(tool), tool_before);
  EXPECT_EQ(Eigen::MatrixXd(plan.jacobian(tool)), tool_jacobian_before);

  set.clear();
  const std::uint64_t idle = plan.instructions_executed();
  plan.evaluate(set);
  EXPECT_EQ(plan.instructions_executed(), idle);
}

TEST(Subset, MatchesFullEvaluationBitwise) {
  // More than 64 outputs and instructions (several mask words), shared prefixes, inputs.
  const auto q = test::joint_variables(7);
  const auto links = panda_links(q);
  const VectorExpr obstacle = input_vector("obstacle");
  PlanBuilder pb(q);
  std::vector<Output<double>> scalars;
  std::vector<Output<Vector3>> vectors;
  std::vector<Output<Frame>> frames;
  for (std::size_t i = 0; i < links.size(); ++i)
    frames.push_back(pb.add(links[i]));
  for (int i = 0; i < 90; ++i) {
    const FrameExpr& L = links[static_cast<std::size_t>(i % 7)];
    const VectorExpr point = L * constant(Vector3(0.01 * i, 0.0, 0.05));
    vectors.push_back(pb.add(point - obstacle));
    scalars.push_back(
        pb.add(norm(point - obstacle) - 0.1 + sin(q[static_cast<std::size_t>(i % 5)])));
  }
  scalars.push_back(pb.add(q[3]));           // a leaf output
  scalars.push_back(pb.add(constant(2.5)));  // a constant output
  Plan subset = pb.compile();
  Plan full = subset;
  ASSERT_GT(subset.num_instructions(), 128);
  ASSERT_GT(subset.num_outputs(), 128);

  OutputSet set = subset.output_set();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(-2.0, 2.0);
  std::bernoulli_distribution pick(0.2);
  const auto obstacle_in = subset.input_vector("obstacle");
  for (int trial = 0; trial < 40; ++trial) {
    Eigen::VectorXd x(7);
    for (int j = 0; j < 7; ++j)
      x[j] = angle(rng);
    const Vector3 obs(angle(rng), angle(rng), angle(rng));
    for (Plan* p : {&subset, &full}) {
      p->set_variables(x);
      p->set_input(obstacle_in, obs);
    }
    set.clear();
    for (const auto o : scalars)
      set.set(o, pick(rng));
    for (const auto o : vectors)
      set.set(o, pick(rng));
    for (const auto o : frames)
      set.set(o, pick(rng));
    const std::uint64_t before = subset.instructions_executed();
    subset.evaluate(set);
    EXPECT_EQ(subset.instructions_executed() - before,
              static_cast<std::uint64_t>(subset.num_instructions(set)));
    full.evaluate();
    for (const auto o : scalars) {
      if (!set.contains(o)) continue;
      EXPECT_EQ(subset.value(o), full.value(o));
      EXPECT_EQ(Eigen::MatrixXd(subset.jacobian(o)), Eigen::MatrixXd(full.jacobian(o)));
    }
    for (const auto o : vectors) {
      if (!set.contains(o)) continue;
      EXPECT_EQ(subset.value(o), full.value(o));
      EXPECT_EQ(Eigen::MatrixXd(subset.jacobian(o)), Eigen::MatrixXd(full.jacobian(o)));
    }
    for (const auto o : frames) {
      if (!set.contains(o)) continue;
      EXPECT_EQ(subset.value(o).R, full.value(o).R);
      EXPECT_EQ(subset.value(o).p, full.value(o).p);
      EXPECT_EQ(Eigen::MatrixXd(subset.jacobian(o)), Eigen::MatrixXd(full.jacobian(o)));
    }
  }
}

// Kept instruction sets, one pass after the other with what an earlier pass ran taken out (a
// controller's unguarded rows, its guards' values, its guarded rows): bitwise the values and
// Jacobians of a full evaluation, each instruction run with derivatives at most once.
TEST(Subset, InstructionSetsInPassesMatchFullEvaluation) {
  const auto q = test::joint_variables(7);
  const auto links = panda_links(q);
  const VectorExpr obstacle = input_vector("obstacle");
  PlanBuilder pb(q);
  std::vector<Output<double>> rows, guards;
  for (int i = 0; i < 80; ++i) {
    const FrameExpr& L = links[static_cast<std::size_t>(i % 7)];
    const VectorExpr point = L * constant(Vector3(0.01 * i, 0.0, 0.05));
    rows.push_back(pb.add(norm(point - obstacle) + sin(q[static_cast<std::size_t>(i % 5)])));
    guards.push_back(pb.add(norm(origin(L) - obstacle) - 0.01 * i));
  }
  Plan plan = pb.compile();
  Plan full = plan;
  const auto obstacle_in = plan.input_vector("obstacle");
  OutputSet base = plan.output_set(), guarded = plan.output_set(), checks = plan.output_set();
  OutputSet both = plan.output_set();
  InstructionSet base_run = plan.instruction_set(), guard_run = plan.instruction_set();
  InstructionSet guarded_run = plan.instruction_set();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> angle(-2.0, 2.0);
  for (int trial = 0; trial < 40; ++trial) {
    Eigen::VectorXd x(7);
    for (int j = 0; j < 7; ++j)
      x[j] = angle(rng);
    const Vector3 obs(angle(rng), angle(rng), angle(rng));
    for (Plan* p : {&plan, &full}) {
      p->set_variables(x);
      p->set_input(obstacle_in, obs);
    }
    base.clear();
    guarded.clear();
    checks.clear();
    both.clear();
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const unsigned kind = rng() % 4;  // 0: base, 1: guarded, else out
      base.set(rows[i], kind == 0);
      guarded.set(rows[i], kind == 1);
      both.set(rows[i], kind <= 1);
      checks.set(guards[i], kind == 1);
    }
    plan.select(base, base_run);
    plan.select(checks, guard_run);
    guard_run.subtract(base_run);
    plan.select(guarded, guarded_run);
    guarded_run.subtract(base_run);
    EXPECT_EQ(base_run.count() + guarded_run.count(), plan.num_instructions(both));
    EXPECT_LE(guard_run.count(), plan.num_instructions(checks));
    const std::uint64_t before = plan.instructions_executed();
    plan.evaluate(base_run, base);
    plan.evaluate_values(guard_run);
    plan.evaluate(guarded_run, guarded);
    EXPECT_EQ(
        plan.instructions_executed() - before,
        static_cast<std::uint64_t>(base_run.count() + guard_run.count() + guarded_run.count()));
    full.evaluate();
    for (std::size_t i = 0; i < rows.size(); ++i) {
      if (checks.contains(guards[i])) {
        EXPECT_EQ(plan.value(guards[i]), full.value(guards[i]));
      }
      if (!both.contains(rows[i])) continue;
      EXPECT_EQ(plan.value(rows[i]), full.value(rows[i])) << trial << " " << i;
      EXPECT_EQ(Eigen::MatrixXd(plan.jacobian(rows[i])), Eigen::MatrixXd(full.jacobian(rows[i])))
          << trial << " " << i;
    }
  }
  InstructionSet empty = plan.instruction_set();
  EXPECT_EQ(empty.count(), 0);
  plan.select(both, empty);
  EXPECT_GT(empty.count(), 0);
  empty.clear();
  EXPECT_EQ(empty.count(), 0);
}

TEST(Subset, ValuesOnlyPreCheckSkipsARow) {
  // A row: the distance of a point on link 7 to an obstacle, with a (deliberately costly) shaping;
  // its pre-check: the bounding-sphere distance of link 4's origin (radius 0.6 m covers links 5–7).
  const auto q = test::joint_variables(7);
  const auto links = panda_links(q);
  const VectorExpr obstacle = input_vector("obstacle");
  const VectorExpr tip = links[6] * constant(Vector3(0.0, 0.0, 0.2));
  ScalarExpr row = norm(tip - obstacle);
  for (int i = 0; i < 10; ++i)
    row = row + 0.01 * sin(row);
  PlanBuilder pb(q);
  const auto guard_out = pb.add(norm(origin(links[3]) - obstacle) - 0.6);
  const auto row_out = pb.add(row);
  Plan plan = pb.compile();
  const auto obstacle_in = plan.input_vector("obstacle");
  OutputSet guards = plan.output_set();
  guards.insert(guard_out);
  OutputSet rows = plan.output_set();
  rows.insert(row_out);
  ASSERT_LT(plan.num_instructions(guards), plan.num_instructions(rows));

  const Eigen::VectorXd x = Eigen::VectorXd::Constant(7, 0.4);
  plan.set_variables(x);
  Plan reference = plan;
  for (const double far : {0.0, 5.0}) {
    const Vector3 obs(0.3 + far, 0.0, 0.5);
    plan.set_input(obstacle_in, obs);
    reference.set_input(obstacle_in, obs);
    reference.evaluate();
    const std::uint64_t before = plan.instructions_executed();
    plan.evaluate_values(guards);
    EXPECT_EQ(plan.instructions_executed() - before,
              static_cast<std::uint64_t>(plan.num_instructions(guards)));
    EXPECT_EQ(plan.value(guard_out), reference.value(guard_out));
    const bool near = plan.value(guard_out) < 0.1;
    EXPECT_EQ(near, far == 0.0);
    if (near) plan.evaluate(rows);
    EXPECT_EQ(plan.instructions_executed() - before,
              static_cast<std::uint64_t>(plan.num_instructions(guards) +
                                         (near ? plan.num_instructions(rows) : 0)));
    if (near) {
      EXPECT_EQ(plan.value(row_out), reference.value(row_out));
      EXPECT_EQ(Eigen::MatrixXd(plan.jacobian(row_out)),
                Eigen::MatrixXd(reference.jacobian(row_out)));
    }
  }
}

TEST(Subset, PerCycleCallsDoNotAllocate) {
  const auto q = test::joint_variables(7);
  const auto links = panda_links(q);
  PlanBuilder pb(q);
  std::vector<Output<double>> outs;
  for (int i = 0; i < 100; ++i) {
    outs.push_back(pb.add(norm(origin(links[static_cast<std::size_t>(i % 7)]) -
                               constant(Vector3(0.01 * i, 0.2, 0.3)))));
  }
  Plan plan = pb.compile();
  OutputSet set = plan.output_set();
  Eigen::VectorXd x = Eigen::VectorXd::Constant(7, 0.1);
  double sink = 0.0;
  testing::AllocationCounter counter;
  for (int cycle = 0; cycle < 50; ++cycle) {
    x[0] = 0.01 * cycle;
    plan.set_variables(x);
    set.clear();
    for (int i = cycle % 3; i < 100; i += 3)
      set.insert(outs[static_cast<std::size_t>(i)]);
    plan.evaluate_values(set);
    set.erase(outs[0]);
    plan.evaluate(set);
    sink += plan.value(outs[3]) + plan.jacobian(outs[3])(0, 0) + set.count();
  }
  set.insert_all();
  plan.evaluate(set);
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_TRUE(std::isfinite(sink));
  EXPECT_EQ(set.count(), 100);
}

TEST(Subset, PerCycleCallsAreNoexcept) {
  Plan plan;
  OutputSet set;
  static_assert(noexcept(plan.evaluate(set)));
  static_assert(noexcept(plan.evaluate_values(set)));
  static_assert(noexcept(set.insert(Output<double>{})));
  static_assert(noexcept(set.set(Output<Frame>{}, true)));
  static_assert(noexcept(set.clear()));
  SUCCEED();
}

}  // namespace
}  // namespace baton::expr
