// The solver's hard bound: finite but huge data are rejected or reported as a numerical
// failure naming the row, never a hang; every solve stays within Solver::iteration_bound(); the
// answer is finite and inside the box whatever the data.

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "baton/qp/solver.hpp"
#include "random_problems.hpp"
#include "support/allocation_counter.hpp"

namespace baton::qp {
namespace {

using testing::Flavor;
using testing::random_problem;

Solver make_solver(const Problem& p) {
  return Solver(Dimensions{p.n, p.m, p.ne + p.ni});
}

// x finite and inside [lb, ub] (the safe answer of every status except invalid_input).
void expect_safe(const Problem& p, const Result& r) {
  for (int i = 0; i < p.n; ++i) {
    const auto is = static_cast<std::size_t>(i);
    ASSERT_TRUE(std::isfinite(r.x[is])) << i;
    if (r.status == SolveStatus::invalid_input) continue;
    EXPECT_GE(r.x[is], p.lb[is]) << i;
    EXPECT_LE(r.x[is], p.ub[is]) << i;
  }
}

// Huge finite data: 1e300 anywhere in J, b, w, A is named, with out_of_range.
TEST(Bounded, HugeFiniteDataIsRejectedWithItsPlace) {
  std::mt19937 rng(16);
  const Problem base = random_problem(rng, 7, 6, 1, 2, {});
  struct Case {
    Field field;
    int row, column;
  };
  for (const Case c : {Case{Field::J, 2, 3}, Case{Field::b, 4, -1}, Case{Field::w, 1, -1},
                       Case{Field::A, 2, 5}, Case{Field::wq, 6, -1}}) {
    for (const double value : {1e300, -1e300, 1e151}) {
      Problem p = base;
      const auto at = static_cast<std::size_t>(c.column >= 0 ? c.row * 7 + c.column : c.row);
      switch (c.field) {
        case Field::J:
          p.J[at] = value;
          break;
        case Field::b:
          p.b[at] = value;
          break;
        case Field::w:
          p.w[at] = std::abs(value);
          break;
        case Field::A:
          p.A[at] = value;
          break;
        default:
          p.wq[at] = std::abs(value);
          break;
      }
      Solver solver = make_solver(p);
      const Result& r = solver.solve(p.view());
      EXPECT_EQ(r.status, SolveStatus::invalid_input) << to_string(c.field);
      EXPECT_EQ(r.fault.field, c.field);
      EXPECT_EQ(r.fault.reason, FaultReason::out_of_range);
      EXPECT_EQ(r.fault.row, c.row);
      EXPECT_EQ(r.fault.column, c.column);
      char buf[160];
      describe(r, buf, sizeof buf);
      EXPECT_NE(std::string(buf).find("1e150"), std::string::npos) << buf;
    }
  }
  Problem p = base;
  p.mu = 1e300;
  EXPECT_EQ(make_solver(p).solve(p.view()).fault.reason, FaultReason::out_of_range);
  // Sides may be any finite number (beyond kInfinity: absent).
  p = base;
  p.ub[0] = 1e300;
  p.uA[2] = 1e300;
  EXPECT_NE(make_solver(p).solve(p.view()).status, SolveStatus::invalid_input);
}

// Data within range whose products overflow H: numerical_failure naming the soft row, x the box
// point nearest to 0, in bounded time (this hung in the regularisation loop before).
TEST(Bounded, OverflowInTheNormalEquationsNamesTheRow) {
  std::mt19937 rng(17);
  for (const int n : {7, 9}) {
    Problem p = random_problem(rng, n, 5, 0, 2, {});
    p.w[3] = 1e150;
    for (int i = 0; i < n; ++i)
      p.J[static_cast<std::size_t>(3 * n + i)] = 1e100;
    Solver solver = make_solver(p);
    for (int pass = 0; pass < 2; ++pass) {
      const Result& r = pass == 0 ? solver.solve(p.view()) : solver.solve_warm(p.view());
      EXPECT_EQ(r.status, SolveStatus::numerical_failure) << n;
      EXPECT_EQ(r.fault.field, Field::J);
      EXPECT_EQ(r.fault.reason, FaultReason::overflow);
      EXPECT_EQ(r.fault.row, 3);
      expect_safe(p, r);
      for (int i = 0; i < n; ++i) {
        const auto is = static_cast<std::size_t>(i);
        EXPECT_EQ(r.x[is], std::clamp(0.0, p.lb[is], p.ub[is]));
      }
      char buf[160];
      describe(r, buf, sizeof buf);
      EXPECT_STREQ(buf, "numerical failure: J[3]: overflows the normal equations");
    }
  }
}

// Adversarial families (huge, tiny, degenerate, all bounds active, mixed scales): each solve
// within iteration_bound() (the deterministic guarantee), a finite answer inside the box, and no
// single solve slower than 1 s: that catches a hang or a runaway loop, not slowness (typical solves
// take about a microsecond; on a shared VM a thread's clock also counts the hypervisor's steal,
// and spikes of 110 ms were seen). bench_control_adversarial measures the worst case.
TEST(Bounded, AdversarialProblemsStayWithinTheIterationBound) {
  std::mt19937 rng(1616);
  std::uniform_real_distribution<double> unif(0.0, 1.0);
  int numerical = 0, solved = 0;
  double worst_ms = 0.0;
  for (int trial = 0; trial < 3000; ++trial) {
    const int n = trial % 4 == 0 ? 12 : 7;
    const int m = 1 + trial % 9;
    const int ne = trial % 5 == 0 ? 1 : 0;
    const int ni = trial % 7;
    Flavor f;
    f.rank_deficient = trial % 3 == 0;
    f.redundant_rows = trial % 4 == 1;
    f.all_active = trial % 2 == 0;
    f.equal_bounds = trial % 6 == 5;
    Problem p = random_problem(rng, n, m, ne, ni, f);
    // Scale whole arrays (and single entries) by huge or tiny factors within kMaxMagnitude.
    const double scales[] = {1e145, 1e100, 1e-100, 1e-300, 0.0, 1e75};
    const double s = scales[trial % 6];
    switch ((trial / 6) % 5) {
      case 0:
        for (double& v : p.J)
          v *= s;
        break;
      case 1:
        for (double& v : p.b)
          v *= s;
        break;
      case 2:
        for (double& v : p.w)
          v *= s;
        break;
      case 3:
        for (double& v : p.A)
          v *= s;
        break;
      default:
        p.J[static_cast<std::size_t>(trial) % p.J.size()] = trial % 2 ? 1e150 : -1e150;
        p.w[static_cast<std::size_t>(trial) % p.w.size()] = 1e150;
        break;
    }
    if (trial % 11 == 0) p.mu = 0.0;
    Solver solver = make_solver(p);
    for (int pass = 0; pass < 2; ++pass) {
      const auto t0 = std::chrono::steady_clock::now();
      const Result& r = pass == 0 ? solver.solve(p.view()) : solver.solve_warm(p.view());
      const double ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      worst_ms = std::max(worst_ms, ms);
      ASSERT_LE(r.iterations, solver.iteration_bound()) << "trial " << trial;
      ASSERT_NE(r.status, SolveStatus::invalid_input) << "trial " << trial;
      expect_safe(p, r);
      if (r.status == SolveStatus::numerical_failure) ++numerical;
      if (r.status == SolveStatus::optimal) ++solved;
    }
  }
  EXPECT_LT(worst_ms, 1000.0);
  EXPECT_GT(numerical, 0);  // the overflow cases are among them
  EXPECT_GT(solved, 3000);
}

TEST(Bounded, IterationBoundHolds) {
  std::mt19937 rng(5);
  Flavor f;
  f.all_active = true;
  for (const int max_iterations : {1, 3, 0}) {
    Settings s;
    s.max_iterations = max_iterations;
    const Problem p = random_problem(rng, 7, 7, 1, 4, f);
    Solver solver(Dimensions{7, 7, 5}, s);
    const Result& r = solver.solve(p.view());
    EXPECT_LE(r.iterations, solver.iteration_bound());
    expect_safe(p, r);
  }
  Settings s;
  s.max_iterations = 10;
  s.refinement_passes = 2;
  EXPECT_EQ(Solver(Dimensions{7, 3, 2}, s).iteration_bound(), 2 * 10 + 3 * 7 * 4);
}

TEST(Bounded, FailuresDoNotAllocate) {
  std::mt19937 rng(12);
  Problem overflow = random_problem(rng, 7, 6, 1, 2, {});
  overflow.w[0] = 1e150;
  overflow.J[0] = 1e150;
  Problem huge = random_problem(rng, 7, 6, 1, 2, {});
  huge.A[3] = 1e300;
  Solver solver(Dimensions{7, 6, 3});
  for (const Problem* p : {&overflow, &huge}) {
    solver.solve(p->view());
    baton::testing::AllocationCounter counter;
    solver.solve(p->view());
    solver.solve_warm(p->view());
    EXPECT_EQ(counter.count(), 0u);
  }
}

}  // namespace
}  // namespace baton::qp
