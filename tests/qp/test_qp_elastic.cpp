// Elastic rows (soft inequalities) against the slack formulation of eq. 4 they replace: the same
// problem with one slack variable per elastic row (lE ≤ E x − s ≤ uE as general rows, ½ wE s² as
// soft rows), solved by the same solver with the extra variables. docs/qp.md, "Elastic rows".
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "baton/qp/solver.hpp"
#include "random_problems.hpp"
#include "support/allocation_counter.hpp"

namespace baton::qp {
namespace {

using testing::random_problem;

// Adds `me` elastic rows whose sides lie around their value at a random point of the box, so that
// about half of them are violated at the optimum; some two-sided, some one-sided, some with
// lE == uE (an elastic equality: a soft row).
void add_elastic(Problem& p, std::mt19937& rng, int me, double weight_scale = 1.0) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> unif(0.0, 1.0);
  const auto n = static_cast<std::size_t>(p.n);
  p.me = me;
  p.E.resize(static_cast<std::size_t>(me) * n);
  for (double& v : p.E)
    v = gauss(rng);
  p.lE.resize(static_cast<std::size_t>(me));
  p.uE.resize(static_cast<std::size_t>(me));
  p.wE.resize(static_cast<std::size_t>(me));
  for (int k = 0; k < me; ++k) {
    const auto ks = static_cast<std::size_t>(k);
    double v = 0.0;
    for (std::size_t i = 0; i < n; ++i)
      v += p.E[ks * n + i] * 0.3 * gauss(rng);
    const double kind = unif(rng);
    const double lo = v + 0.6 * gauss(rng);
    if (kind < 0.4) {
      p.lE[ks] = lo;
      p.uE[ks] = kInfinity;
    } else if (kind < 0.7) {
      p.lE[ks] = -kInfinity;
      p.uE[ks] = lo;
    } else if (kind < 0.9) {
      p.lE[ks] = lo;
      p.uE[ks] = lo + 0.5 * unif(rng);
    } else {
      p.lE[ks] = p.uE[ks] = lo;
    }
    p.wE[ks] = weight_scale * (0.05 + 3.0 * unif(rng));
  }
}

// The slack formulation: x' = (x, s), every elastic row a general inequality (or equality) row
// E x − s within [lE, uE] and a soft row s → 0 of weight wE; s is free and not regularised.
Problem slack_formulation(const Problem& p) {
  const int n = p.n;
  const int me = p.me;
  const int nx = n + me;
  const auto nxs = static_cast<std::size_t>(nx);
  Problem q;
  q.n = nx;
  q.m = p.m + me;
  q.mu = p.mu;
  q.J.assign(static_cast<std::size_t>(q.m) * nxs, 0.0);
  for (int r = 0; r < p.m; ++r) {
    for (int c = 0; c < n; ++c) {
      q.J[static_cast<std::size_t>(r) * nxs + static_cast<std::size_t>(c)] =
          p.J[static_cast<std::size_t>(r * n + c)];
    }
  }
  for (int k = 0; k < me; ++k)
    q.J[static_cast<std::size_t>(p.m + k) * nxs + static_cast<std::size_t>(n + k)] = 1.0;
  q.b = p.b;
  q.b.resize(static_cast<std::size_t>(q.m), 0.0);
  q.w = p.w;
  q.w.insert(q.w.end(), p.wE.begin(), p.wE.end());
  q.wq = p.wq;
  q.wq.resize(nxs, 0.0);
  q.lb = p.lb;
  q.lb.resize(nxs, -kInfinity);
  q.ub = p.ub;
  q.ub.resize(nxs, kInfinity);
  // Equalities first: the hard ones, then the elastic rows with lE == uE; then inequalities.
  std::vector<int> order_eq, order_in;  // elastic rows by kind
  for (int k = 0; k < me; ++k) {
    (p.lE[static_cast<std::size_t>(k)] == p.uE[static_cast<std::size_t>(k)] ? order_eq : order_in)
        .push_back(k);
  }
  q.ne = p.ne + static_cast<int>(order_eq.size());
  q.ni = p.ni + static_cast<int>(order_in.size());
  const auto hard_row = [&](int r) {
    std::vector<double> a(nxs, 0.0);
    for (int c = 0; c < n; ++c)
      a[static_cast<std::size_t>(c)] = p.A[static_cast<std::size_t>(r * n + c)];
    q.A.insert(q.A.end(), a.begin(), a.end());
    q.lA.push_back(p.lA[static_cast<std::size_t>(r)]);
    q.uA.push_back(p.uA[static_cast<std::size_t>(r)]);
  };
  const auto elastic_row = [&](int k) {
    std::vector<double> a(nxs, 0.0);
    for (int c = 0; c < n; ++c)
      a[static_cast<std::size_t>(c)] = p.E[static_cast<std::size_t>(k * n + c)];
    a[static_cast<std::size_t>(n + k)] = -1.0;
    q.A.insert(q.A.end(), a.begin(), a.end());
    q.lA.push_back(p.lE[static_cast<std::size_t>(k)]);
    q.uA.push_back(p.uE[static_cast<std::size_t>(k)]);
  };
  for (int r = 0; r < p.ne; ++r)
    hard_row(r);
  for (int k : order_eq)
    elastic_row(k);
  for (int r = p.ne; r < p.ne + p.ni; ++r)
    hard_row(r);
  for (int k : order_in)
    elastic_row(k);
  return q;
}

struct Case {
  int n, m, ne, ni, me;
};

TEST(Elastic, EqualsTheSlackFormulationOfEq4) {
  std::mt19937 rng(20261216);
  std::uniform_int_distribution<int> pick(0, 7);
  const Case cases[] = {{7, 5, 0, 0, 1}, {7, 5, 0, 0, 8},   {7, 12, 0, 2, 20}, {7, 6, 1, 2, 6},
                        {3, 2, 0, 1, 5}, {12, 8, 2, 3, 15}, {7, 3, 0, 0, 30},  {5, 5, 1, 0, 12}};
  int trials = 0, violated_rows = 0, multi_pass = 0;
  for (int trial = 0; trial < 2400; ++trial) {
    const Case c = cases[pick(rng)];
    Problem p = random_problem(rng, c.n, c.m, c.ne, c.ni);
    add_elastic(p, rng, c.me, trial % 5 == 0 ? 100.0 : 1.0);
    const Problem q = slack_formulation(p);
    Solver elastic({c.n, c.m, c.ne + c.ni, c.me});
    Solver slack({q.n, q.m, q.ne + q.ni});
    const Result& re = elastic.solve(p.view());
    const Result& rs = slack.solve(q.view());
    ASSERT_EQ(rs.status, SolveStatus::optimal) << "trial " << trial;
    ASSERT_EQ(re.status, SolveStatus::optimal)
        << "trial " << trial << " passes " << re.elastic_passes;
    ++trials;
    multi_pass += re.elastic_passes > 1 ? 1 : 0;
    for (int i = 0; i < c.n; ++i) {
      const auto is = static_cast<std::size_t>(i);
      ASSERT_NEAR(re.x[is], rs.x[is], 1e-9) << "trial " << trial << " x[" << i << "]";
    }
    ASSERT_NEAR(re.objective, rs.objective, 1e-9 * (1.0 + std::abs(rs.objective)))
        << "trial " << trial;
    const double mult_scale = 1.0 + std::abs(rs.objective);
    for (int k = 0; k < c.me; ++k) {
      const auto ks = static_cast<std::size_t>(k);
      ASSERT_NEAR(re.elastic_slack[ks], rs.x[static_cast<std::size_t>(c.n + k)], 1e-9)
          << "trial " << trial << " slack " << k;
      violated_rows += re.elastic_slack[ks] != 0.0 ? 1 : 0;
    }
    // Bound and hard-row multipliers agree too (the hard rows come first in both problems).
    for (int i = 0; i < c.n; ++i) {
      const auto is = static_cast<std::size_t>(i);
      ASSERT_NEAR(re.bound_multiplier[is], rs.bound_multiplier[is], 1e-7 * mult_scale)
          << "trial " << trial;
    }
    for (int r = 0; r < c.ne; ++r) {
      const auto rs_ = static_cast<std::size_t>(r);
      ASSERT_NEAR(re.row_multiplier[rs_], rs.row_multiplier[rs_], 1e-7 * mult_scale)
          << "trial " << trial;
    }
  }
  EXPECT_EQ(trials, 2400);
  // The comparison means something: many rows are violated, many solves need several passes.
  EXPECT_GT(violated_rows, 5000);
  EXPECT_GT(multi_pass, 500);
}

TEST(Elastic, DualMethodOnlyAgreesToo) {
  std::mt19937 rng(7);
  Settings dual;
  dual.box_fast_path = false;
  for (int trial = 0; trial < 400; ++trial) {
    Problem p = random_problem(rng, 7, 6, 0, 2);
    add_elastic(p, rng, 10);
    const Problem q = slack_formulation(p);
    Solver elastic({7, 6, 2, 10}, dual);
    Solver slack({q.n, q.m, q.ne + q.ni}, dual);
    const Result& re = elastic.solve(p.view());
    const Result& rs = slack.solve(q.view());
    ASSERT_EQ(re.status, SolveStatus::optimal);
    ASSERT_EQ(rs.status, SolveStatus::optimal);
    for (int i = 0; i < 7; ++i)
      ASSERT_NEAR(re.x[static_cast<std::size_t>(i)], rs.x[static_cast<std::size_t>(i)], 1e-9);
  }
}

// A soft inequality that holds costs what an inactive hard row costs: one pass, the same
// iterations and bit-identical x as the problem without it, still on n = 7.
TEST(Elastic, HoldingRowsChangeNothing) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 300; ++trial) {
    Problem p = random_problem(rng, 7, 5, 0, 0);
    Solver plain({7, 5, 0});
    const Result base = plain.solve(p.view());
    ASSERT_EQ(base.status, SolveStatus::optimal);
    add_elastic(p, rng, 20);
    for (int k = 0; k < 20; ++k) {
      // Sides that hold at the optimum, with room.
      double v = 0.0;
      for (int i = 0; i < 7; ++i)
        v += p.E[static_cast<std::size_t>(k * 7 + i)] * base.x[static_cast<std::size_t>(i)];
      p.lE[static_cast<std::size_t>(k)] = k % 2 == 0 ? v - 0.1 : -kInfinity;
      p.uE[static_cast<std::size_t>(k)] = k % 2 == 0 ? kInfinity : v + 0.1;
    }
    Solver elastic({7, 5, 0, 20});
    const Result& r = elastic.solve(p.view());
    ASSERT_EQ(r.status, SolveStatus::optimal);
    EXPECT_EQ(r.elastic_passes, 1);
    EXPECT_EQ(r.iterations, base.iterations);
    for (int i = 0; i < 7; ++i)
      ASSERT_EQ(r.x[static_cast<std::size_t>(i)], base.x[static_cast<std::size_t>(i)]);
    for (int k = 0; k < 20; ++k) {
      EXPECT_EQ(r.elastic_slack[static_cast<std::size_t>(k)], 0.0);
      EXPECT_EQ(r.working_set.elastic[static_cast<std::size_t>(k)], Activity::inactive);
    }
  }
}

// Along a drifting sequence the warm start (the elastic guess included) gives the cold answer
// with fewer passes and iterations.
TEST(Elastic, WarmStartGivesTheColdAnswerWithLessWork) {
  std::mt19937 rng(3);
  std::normal_distribution<double> gauss(0.0, 1.0);
  long cold_work = 0, warm_work = 0;
  for (int seq = 0; seq < 30; ++seq) {
    Problem p = random_problem(rng, 7, 6, 0, 2);
    add_elastic(p, rng, 15);
    Solver cold({7, 6, 2, 15});
    Solver warm({7, 6, 2, 15});
    for (int step = 0; step < 40; ++step) {
      for (double& b : p.b)
        b += 0.01 * gauss(rng);
      for (std::size_t k = 0; k < p.lE.size(); ++k) {
        const double drift = 0.01 * gauss(rng);
        if (p.lE[k] > -kInfinity) p.lE[k] += drift;
        if (p.uE[k] < kInfinity) p.uE[k] += drift;
      }
      const Result& rc = cold.solve(p.view());
      const Result& rw = warm.solve_warm(p.view());
      ASSERT_EQ(rc.status, SolveStatus::optimal);
      ASSERT_EQ(rw.status, SolveStatus::optimal);
      for (int i = 0; i < 7; ++i) {
        ASSERT_NEAR(rc.x[static_cast<std::size_t>(i)], rw.x[static_cast<std::size_t>(i)], 1e-9)
            << "seq " << seq << " step " << step;
      }
      if (step > 0) {
        cold_work += rc.iterations + rc.elastic_passes;
        warm_work += rw.iterations + rw.elastic_passes;
      }
    }
  }
  EXPECT_LT(warm_work, cold_work / 2) << "warm " << warm_work << " cold " << cold_work;
}

TEST(Elastic, InvalidElasticDataIsNamed) {
  std::mt19937 rng(5);
  Problem p = random_problem(rng, 7, 5, 0, 0);
  add_elastic(p, rng, 4);
  Solver solver({7, 5, 0, 4});
  {
    Problem bad = p;
    bad.E[9] = std::nan("");
    const Result& r = solver.solve(bad.view());
    EXPECT_EQ(r.status, SolveStatus::invalid_input);
    EXPECT_EQ(r.fault.field, Field::E);
    EXPECT_EQ(r.fault.row, 1);
    EXPECT_EQ(r.fault.column, 2);
  }
  {
    Problem bad = p;
    bad.wE[3] = -1.0;
    const Result& r = solver.solve(bad.view());
    EXPECT_EQ(r.fault.field, Field::wE);
    EXPECT_EQ(r.fault.reason, FaultReason::negative_weight);
    EXPECT_EQ(r.fault.row, 3);
  }
  {
    Problem bad = p;
    bad.lE[2] = 1.0;
    bad.uE[2] = 0.0;
    const Result& r = solver.solve(bad.view());
    EXPECT_EQ(r.fault.field, Field::lE);
    EXPECT_EQ(r.fault.reason, FaultReason::inverted_bounds);
    EXPECT_EQ(r.fault.row, 2);
  }
  {
    Problem bad = p;
    bad.me = 5;  // beyond the capacity
    const Result& r = solver.solve(bad.view());
    EXPECT_EQ(r.fault.field, Field::dimensions);
  }
}

TEST(Elastic, PassLimitGivesAFeasibleAnswer) {
  std::mt19937 rng(13);
  Settings one;
  one.elastic_passes = 1;
  int limited = 0;
  for (int trial = 0; trial < 100; ++trial) {
    Problem p = random_problem(rng, 7, 5, 0, 1);
    add_elastic(p, rng, 10);
    Solver solver({7, 5, 1, 10}, one);
    const Result& r = solver.solve(p.view());
    ASSERT_TRUE(r.status == SolveStatus::optimal || r.status == SolveStatus::iteration_limit);
    if (r.status == SolveStatus::iteration_limit) ++limited;
    for (int i = 0; i < 7; ++i) {
      const auto is = static_cast<std::size_t>(i);
      ASSERT_GE(r.x[is], p.lb[is]);
      ASSERT_LE(r.x[is], p.ub[is]);
    }
    EXPECT_LE(r.row_violation[0], 1e-9);
  }
  EXPECT_GT(limited, 50);  // a cold solve with violated rows needs a second pass
}

TEST(Elastic, SolveDoesNotAllocate) {
  std::mt19937 rng(17);
  Problem p = random_problem(rng, 7, 6, 1, 2);
  add_elastic(p, rng, 20);
  Problem p25 = random_problem(rng, 25, 20, 0, 3);
  add_elastic(p25, rng, 20);
  Solver s7({7, 6, 3, 20});
  Solver s25({25, 20, 3, 20});
  (void)s7.solve(p.view());
  const baton::testing::AllocationCounter counter;
  const Result& a = s7.solve(p.view());
  const Result& b = s7.solve_warm(p.view());
  const Result& c = s25.solve(p25.view());
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_EQ(a.status, SolveStatus::optimal);
  EXPECT_EQ(b.status, SolveStatus::optimal);
  EXPECT_EQ(c.status, SolveStatus::optimal);
}

}  // namespace
}  // namespace baton::qp
