// Correctness of baton::qp::Solver on generated problems: KKT conditions on thousands of seeded
// random problems (degenerate ones included), brute-force agreement on small problems, infeasible
// and invalid inputs, warm start, and zero allocations per solve.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "baton/error.hpp"
#include "baton/qp/solver.hpp"
#include "random_problems.hpp"
#include "support/allocation_counter.hpp"

namespace baton::qp {
namespace {

using testing::check_kkt;
using testing::Flavor;
using testing::random_problem;

Solver make_solver(const Problem& p) {
  return Solver(Dimensions{p.n, p.m, p.ne + p.ni});
}

bool all_finite(const Result& r, int n) {
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(r.x[static_cast<std::size_t>(i)])) return false;
  }
  return std::isfinite(r.objective);
}

// ---------------------------------------------------------------------------------------------
// KKT on random problems.

struct KktCase {
  const char* name;
  Flavor flavor;
  bool general_rows;
};

class KktTest : public ::testing::TestWithParam<KktCase> {};

TEST_P(KktTest, EverySolutionSatisfiesKkt) {
  const KktCase& c = GetParam();
  std::mt19937 rng(20261214u + static_cast<unsigned>(std::string(c.name).size()));
  std::uniform_int_distribution<int> dn(1, 12);
  int solved = 0;
  for (int trial = 0; trial < 600; ++trial) {
    const int n = trial % 50 == 0 ? 25 : (trial % 3 == 0 ? 7 : dn(rng));
    const int m = std::uniform_int_distribution<int>(1, n + 4)(rng);
    int ne = 0;
    int ni = 0;
    if (c.general_rows) {
      ne = std::uniform_int_distribution<int>(0, std::max(0, n / 3))(rng);
      ni = std::uniform_int_distribution<int>(0, std::min(10, n))(rng);
    }
    const Problem p = random_problem(rng, n, m, ne, ni, c.flavor);
    // Both paths: the primal–dual box iterations (default) and the dual method alone.
    Settings dual_only;
    dual_only.box_fast_path = false;
    Solver reference(Dimensions{p.n, p.m, p.ne + p.ni}, dual_only);
    const Result& rd = reference.solve(p.view());
    ASSERT_EQ(rd.status, SolveStatus::optimal) << c.name << " trial " << trial << " (dual only)";
    const std::string kkt_dual = check_kkt(p, rd);
    ASSERT_TRUE(kkt_dual.empty()) << c.name << " trial " << trial << " (dual only): " << kkt_dual;
    Solver solver = make_solver(p);
    const Result& r = solver.solve(p.view());
    ASSERT_TRUE(all_finite(r, n)) << c.name << " trial " << trial;
    ASSERT_EQ(r.status, SolveStatus::optimal)
        << c.name << " trial " << trial << ": " << to_string(r.status) << " "
        << to_string(r.fault.field) << " " << r.fault.row << " " << to_string(r.fault.reason);
    const std::string kkt = check_kkt(p, r);
    ASSERT_TRUE(kkt.empty()) << c.name << " trial " << trial << " n " << n << ": " << kkt;
    EXPECT_NEAR(r.objective, testing::objective(p, r.x), 1e-12 * (1.0 + std::abs(r.objective)));
    EXPECT_NEAR(r.objective, rd.objective, 1e-9 * (1.0 + std::abs(rd.objective)));
    if (c.flavor.rank_deficient && n >= 2) {
      EXPECT_TRUE(r.regularized);
    }
    ++solved;
  }
  EXPECT_EQ(solved, 600);
}

INSTANTIATE_TEST_SUITE_P(
    Random, KktTest,
    ::testing::Values(KktCase{"box", {}, false}, KktCase{"general", {}, true},
                      KktCase{"rank_deficient", {true, false, false, false, false}, false},
                      KktCase{"rank_deficient_rows", {true, true, false, false, false}, true},
                      KktCase{"redundant_rows", {false, true, false, false, false}, true},
                      KktCase{"equal_bounds", {false, false, true, false, false}, true},
                      KktCase{"all_active", {false, false, false, true, false}, false},
                      KktCase{"all_active_rows", {false, false, false, true, false}, true},
                      KktCase{"absent_sides", {false, false, false, false, true}, true},
                      KktCase{"everything", {true, true, true, true, true}, true}),
    [](const ::testing::TestParamInfo<KktCase>& param_info) {
      return std::string(param_info.param.name);
    });

TEST(Solver, EveryBoundActiveIsReported) {
  std::mt19937 rng(7);
  Flavor f;
  f.all_active = true;
  int all = 0;
  for (int trial = 0; trial < 200; ++trial) {
    Problem p = random_problem(rng, 7, 7, 0, 0, f);
    // Targets far outside the box along every axis.
    for (int r = 0; r < 7; ++r) {
      for (int c = 0; c < 7; ++c)
        p.J[static_cast<std::size_t>(r * 7 + c)] = r == c ? 1.0 : 0.01;
      p.b[static_cast<std::size_t>(r)] = (r % 2 == 0 ? 1.0 : -1.0) * 100.0;
    }
    Solver solver = make_solver(p);
    const Result& r = solver.solve(p.view());
    ASSERT_EQ(r.status, SolveStatus::optimal);
    ASSERT_TRUE(check_kkt(p, r).empty()) << check_kkt(p, r);
    int active = 0;
    for (Activity a : r.working_set.bounds)
      active += a != Activity::inactive ? 1 : 0;
    all += active == 7 ? 1 : 0;
  }
  EXPECT_EQ(all, 200);
}

TEST(Solver, DuplicateAndOppositeRows) {
  // x0 + x1 ≤ 1 twice, x0 + x1 ≥ 1 (so the row is an equality in disguise), target far beyond.
  Problem p;
  p.n = 2;
  p.m = 2;
  p.ne = 0;
  p.ni = 3;
  p.J = {1, 0, 0, 1};
  p.b = {5, 5};
  p.w = {1, 1};
  p.wq = {1, 1};
  p.mu = 1e-3;
  p.lb = {-10, -10};
  p.ub = {10, 10};
  p.A = {1, 1, 1, 1, 1, 1};
  p.lA = {-kInfinity, -kInfinity, 1};
  p.uA = {1, 1, kInfinity};
  Solver solver = make_solver(p);
  const Result& r = solver.solve(p.view());
  ASSERT_EQ(r.status, SolveStatus::optimal);
  EXPECT_TRUE(check_kkt(p, r).empty()) << check_kkt(p, r);
  EXPECT_NEAR(r.x[0], 0.5, 1e-9);
  EXPECT_NEAR(r.x[1], 0.5, 1e-9);
}

// ---------------------------------------------------------------------------------------------
// Brute force: enumerate every active set of a small problem, solve its KKT system, keep the
// feasible stationary point with the least objective (the optimum of a strictly convex QP).

struct Brute {
  double f = std::numeric_limits<double>::infinity();
  std::vector<double> x;
};

/// Solves the dense system K y = rhs (row-major, size s) by Gaussian elimination with complete
/// pivoting; false when K is singular (relative pivot below 1e-12).
bool solve_dense(std::vector<double> K, std::vector<double>& rhs, int s) {
  std::vector<int> col(static_cast<std::size_t>(s));
  for (int i = 0; i < s; ++i)
    col[static_cast<std::size_t>(i)] = i;
  auto at = [&](int r, int c) -> double& { return K[static_cast<std::size_t>(r * s + c)]; };
  double scale = 0.0;
  for (double v : K)
    scale = std::max(scale, std::abs(v));
  for (int k = 0; k < s; ++k) {
    int pr = k, pc = k;
    for (int r = k; r < s; ++r) {
      for (int c = k; c < s; ++c) {
        if (std::abs(at(r, c)) > std::abs(at(pr, pc))) {
          pr = r;
          pc = c;
        }
      }
    }
    if (!(std::abs(at(pr, pc)) > 1e-12 * scale)) return false;
    for (int c = 0; c < s; ++c)
      std::swap(at(k, c), at(pr, c));
    std::swap(rhs[static_cast<std::size_t>(k)], rhs[static_cast<std::size_t>(pr)]);
    for (int r = 0; r < s; ++r)
      std::swap(at(r, k), at(r, pc));
    std::swap(col[static_cast<std::size_t>(k)], col[static_cast<std::size_t>(pc)]);
    for (int r = k + 1; r < s; ++r) {
      const double f = at(r, k) / at(k, k);
      for (int c = k; c < s; ++c)
        at(r, c) -= f * at(k, c);
      rhs[static_cast<std::size_t>(r)] -= f * rhs[static_cast<std::size_t>(k)];
    }
  }
  std::vector<double> y(static_cast<std::size_t>(s));
  for (int k = s - 1; k >= 0; --k) {
    double v = rhs[static_cast<std::size_t>(k)];
    for (int c = k + 1; c < s; ++c)
      v -= at(k, c) * y[static_cast<std::size_t>(c)];
    y[static_cast<std::size_t>(k)] = v / at(k, k);
  }
  for (int k = 0; k < s; ++k)
    rhs[static_cast<std::size_t>(col[static_cast<std::size_t>(k)])] =
        y[static_cast<std::size_t>(k)];
  return true;
}

/// Enumerates every active set (each bound and row inactive, at its lower or at its upper side),
/// solves its KKT system and keeps the feasible stationary point with the least objective.
Brute brute_force(const Problem& p) {
  const int n = p.n;
  const int mg = p.ne + p.ni;
  std::vector<double> H, g;
  testing::normal_equations(p, H, g);
  const int total = n + mg;
  int combos = 1;
  for (int k = 0; k < total; ++k)
    combos *= 3;
  Brute best;
  for (int code = 0; code < combos; ++code) {
    std::vector<std::vector<double>> normals;
    std::vector<double> rhs;
    int c = code;
    bool ok = true;
    for (int k = 0; k < total && ok; ++k) {
      const int side = c % 3;
      c /= 3;
      if (side == 0) continue;
      std::vector<double> a(static_cast<std::size_t>(n), 0.0);
      double lo, hi;
      if (k < n) {
        a[static_cast<std::size_t>(k)] = 1.0;
        lo = p.lb[static_cast<std::size_t>(k)];
        hi = p.ub[static_cast<std::size_t>(k)];
      } else {
        for (int i = 0; i < n; ++i)
          a[static_cast<std::size_t>(i)] = p.A[static_cast<std::size_t>((k - n) * n + i)];
        lo = p.lA[static_cast<std::size_t>(k - n)];
        hi = p.uA[static_cast<std::size_t>(k - n)];
      }
      const double v = side == 1 ? lo : hi;
      if (!(std::abs(v) < kInfinity)) ok = false;
      normals.push_back(a);
      rhs.push_back(v);
    }
    if (!ok) continue;
    const int q = static_cast<int>(normals.size());
    if (q > n) continue;
    const int s = n + q;
    std::vector<double> K(static_cast<std::size_t>(s * s), 0.0);
    std::vector<double> y(static_cast<std::size_t>(s), 0.0);
    for (int i = 0; i < n; ++i) {
      for (int k = 0; k < n; ++k)
        K[static_cast<std::size_t>(i * s + k)] = H[static_cast<std::size_t>(i * n + k)];
      y[static_cast<std::size_t>(i)] = -g[static_cast<std::size_t>(i)];
    }
    for (int j = 0; j < q; ++j) {
      for (int i = 0; i < n; ++i) {
        const double a = normals[static_cast<std::size_t>(j)][static_cast<std::size_t>(i)];
        K[static_cast<std::size_t>(i * s + n + j)] = a;
        K[static_cast<std::size_t>((n + j) * s + i)] = a;
      }
      y[static_cast<std::size_t>(n + j)] = rhs[static_cast<std::size_t>(j)];
    }
    if (!solve_dense(K, y, s)) continue;
    std::vector<double> x(y.begin(), y.begin() + n);
    bool feasible = true;
    for (int i = 0; i < n && feasible; ++i) {
      const auto is = static_cast<std::size_t>(i);
      feasible = x[is] >= p.lb[is] - 1e-10 && x[is] <= p.ub[is] + 1e-10;
    }
    for (int r = 0; r < mg && feasible; ++r) {
      double ax = 0.0;
      for (int i = 0; i < n; ++i)
        ax += p.A[static_cast<std::size_t>(r * n + i)] * x[static_cast<std::size_t>(i)];
      feasible = ax >= p.lA[static_cast<std::size_t>(r)] - 1e-10 &&
                 ax <= p.uA[static_cast<std::size_t>(r)] + 1e-10;
    }
    if (!feasible) continue;
    double f = 0.0;
    for (int i = 0; i < n; ++i) {
      f += g[static_cast<std::size_t>(i)] * x[static_cast<std::size_t>(i)];
      for (int k = 0; k < n; ++k) {
        f += 0.5 * x[static_cast<std::size_t>(i)] * H[static_cast<std::size_t>(i * n + k)] *
             x[static_cast<std::size_t>(k)];
      }
    }
    if (f < best.f) {
      best.f = f;
      best.x = x;
    }
  }
  return best;
}

TEST(Solver, AgreesWithBruteForceEnumeration) {
  std::mt19937 rng(424242);
  int compared = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const int n = 1 + trial % 4;
    const int m = std::uniform_int_distribution<int>(1, n + 2)(rng);
    const int ne = trial % 5 == 0 ? 1 : 0;
    const int ni = std::uniform_int_distribution<int>(0, 2)(rng);
    Flavor f;
    f.all_active = trial % 7 == 0;
    f.equal_bounds = trial % 11 == 0;
    const Problem p = random_problem(rng, n, m, ne, ni, f);
    const Brute b = brute_force(p);
    ASSERT_TRUE(std::isfinite(b.f)) << "trial " << trial;
    Solver solver = make_solver(p);
    const Result& r = solver.solve(p.view());
    ASSERT_EQ(r.status, SolveStatus::optimal) << "trial " << trial;
    // Compare ½xᵀHx + gᵀx (the constant c cancels).
    std::vector<double> Hv, gv;
    testing::normal_equations(p, Hv, gv);
    double f_ours = 0.0;
    for (int i = 0; i < n; ++i) {
      f_ours += gv[static_cast<std::size_t>(i)] * r.x[static_cast<std::size_t>(i)];
      for (int k = 0; k < n; ++k) {
        f_ours += 0.5 * r.x[static_cast<std::size_t>(i)] * Hv[static_cast<std::size_t>(i * n + k)] *
                  r.x[static_cast<std::size_t>(k)];
      }
    }
    EXPECT_NEAR(f_ours, b.f, 1e-9 * (1.0 + std::abs(b.f))) << "trial " << trial;
    for (int i = 0; i < n; ++i) {
      EXPECT_NEAR(r.x[static_cast<std::size_t>(i)], b.x[static_cast<std::size_t>(i)], 1e-9)
          << "trial " << trial << " x" << i;
    }
    ++compared;
  }
  EXPECT_EQ(compared, 400);
}

// ---------------------------------------------------------------------------------------------
// Infeasible hard constraints.

Problem two_var_problem() {
  Problem p;
  p.n = 2;
  p.m = 2;
  p.J = {1, 0, 0, 1};
  p.b = {0.3, -0.2};
  p.w = {1, 1};
  p.wq = {1, 1};
  p.mu = 1e-3;
  p.lb = {-1, -1};
  p.ub = {1, 1};
  return p;
}

TEST(Solver, EqualityInconsistentWithBoundsIsInfeasible) {
  Problem p = two_var_problem();
  p.ne = 1;
  p.A = {1, 1};
  p.lA = {10};
  p.uA = {10};
  Solver solver = make_solver(p);
  const Result& r = solver.solve(p.view());
  EXPECT_EQ(r.status, SolveStatus::infeasible);
  EXPECT_EQ(r.fault.reason, FaultReason::conflicting_constraint);
  // Safe answer: the box-only solution, inside the bounds, finite.
  ASSERT_TRUE(all_finite(r, 2));
  EXPECT_NEAR(r.x[0], 0.3 / 1.001, 1e-12);
  EXPECT_NEAR(r.x[1], -0.2 / 1.001, 1e-12);
  EXPECT_GT(r.row_violation[0], 9.0);
  EXPECT_EQ(r.bound_violation[0], 0.0);
  char buf[160];
  describe(r, buf, sizeof buf);
  EXPECT_NE(std::string(buf).find("infeasible"), std::string::npos) << buf;
}

TEST(Solver, InconsistentEqualitiesAreInfeasible) {
  Problem p = two_var_problem();
  p.ne = 2;
  p.A = {1, 1, 2, 2};
  p.lA = {0.5, 3};
  p.uA = {0.5, 3};
  Solver solver = make_solver(p);
  const Result& r = solver.solve(p.view());
  EXPECT_EQ(r.status, SolveStatus::infeasible);
  EXPECT_EQ(r.fault.field, Field::A);
  EXPECT_EQ(r.fault.row, 1);
  EXPECT_TRUE(all_finite(r, 2));
}

TEST(Solver, ConflictingInequalitiesAreInfeasible) {
  Problem p = two_var_problem();
  p.ni = 2;
  p.A = {1, 1, 1, 1};
  p.lA = {1.5, -kInfinity};
  p.uA = {kInfinity, 0.5};
  Solver solver = make_solver(p);
  const Result& r = solver.solve(p.view());
  EXPECT_EQ(r.status, SolveStatus::infeasible);
  EXPECT_TRUE(r.fault.field == Field::lA || r.fault.field == Field::uA);
  EXPECT_TRUE(all_finite(r, 2));
  EXPECT_LE(r.x[0], 1.0);
  EXPECT_GE(r.x[0], -1.0);
}

// Regression (controller, fast motion with a hard equality): n = 7, a hard equality row with
// round-off entries (~1e-13) on structural zeros, narrow velocity boxes not containing 0. It was
// reported as a false "infeasible", but the problem IS infeasible: the inequality row
// a₁·x ≥ lA₁ cannot hold inside the box (max over the box of a₁·x is −0.56789 < −0.56419), which
// is exactly the certificate the dual step finds (a₁ = −0.313 e₁ + 0.471 e₃ + 0.083 e₅ with
// x₁ ≥ lb₁, x₃ ≤ ub₃, x₅ ≤ ub₅). The numbers are the reproducer's, bit for bit (%.17g).
Problem fast_motion_problem() {
  Problem p;
  p.n = 7;
  p.m = 3;
  p.ne = 1;
  p.ni = 1;
  p.mu = 1e-3;
  p.wq.assign(7, 1.0);
  p.J = {-1.1734576106718795e-15, 0.129837613334676,       -4.1012996635357171e-13,
         0.15601765894356334,     -3.6710103852141328e-13, 0.21253052102955758,
         1.5489280010184249e-29,  0.31344485788676285,     5.9398026408001252e-13,
         0.31662171685834761,     -1.0119928650324537e-12, 0.20649221338309276,
         2.2703001655407814e-13,  4.7040345966231333e-19,  0,
         -0.31344485788676285,    9.8707429576345455e-13,  0.47139742453489819,
         3.7652923492195225e-13,  0.082722050451525864,    1.7556871415703612e-31};
  p.b = {0.40966542633971148, 0.29999999999999649, -1.0885128400040283};
  p.w = {1, 1, 1};
  p.lb = {-0.0074999996764193262, 0.61499999938499472, -0.0050000002716725006, -1.0312499989687445,
          -0.0075000000562373487, 1.2963062009154191,  -0.0099999999900000011};
  p.ub = {0.0075000003085806746, 0.61874999938124509, 0.0049999997183275005, -1.0249999989749945,
          0.0074999999287626521, 1.3063062009054192,  0.0099999999900000011};
  p.A = {
      0.31344485788676285,  5.9398026408001252e-13, 0.31662171685834761,    -1.0119928650324537e-12,
      0.20649221338309276,  2.2703001655407814e-13, 4.7040345966231333e-19, 0,
      -0.31344485788676285, 9.8707429576345455e-13, 0.47139742453489819,    3.7652923492195225e-13,
      0.082722050451525864, 1.7556871415703612e-31};
  p.lA = {-1.1734576106718795e-15, -0.56418806667338062};
  p.uA = {-1.1734576106718795e-15, 1e+20};
  return p;
}

// max over the box of a_r·x (exact enough: 7 terms, no cancellation in the bound).
double row_max_over_box(const Problem& p, int r) {
  double s = 0.0;
  for (int i = 0; i < p.n; ++i) {
    const double a = p.A[static_cast<std::size_t>(r * p.n + i)];
    s += a * (a > 0.0 ? p.ub[static_cast<std::size_t>(i)] : p.lb[static_cast<std::size_t>(i)]);
  }
  return s;
}

TEST(Solver, FastMotionReproducerIsReallyInfeasible) {
  const Problem p = fast_motion_problem();
  // Independent certificate: the inequality row cannot reach its lower side inside the box.
  ASSERT_LT(row_max_over_box(p, 1), p.lA[1] - 3e-3);
  for (bool fast_path : {true, false}) {
    Settings s;
    s.box_fast_path = fast_path;
    Solver solver(Dimensions{p.n, p.m, p.ne + p.ni}, s);
    const Result& r = solver.solve(p.view());
    EXPECT_EQ(r.status, SolveStatus::infeasible);
    EXPECT_EQ(r.fault.reason, FaultReason::conflicting_constraint);
    // The fault names the row that cannot be met inside the box, not the bound that closed the
    // certificate (bounds alone are always consistent).
    EXPECT_EQ(r.fault.field, Field::lA);
    EXPECT_EQ(r.fault.row, 1);
    char buf[160];
    describe(r, buf, sizeof buf);
    EXPECT_NE(std::string(buf).find("lA[1]"), std::string::npos) << buf;
    ASSERT_TRUE(all_finite(r, p.n));
    for (int i = 0; i < p.n; ++i) {
      const auto is = static_cast<std::size_t>(i);
      EXPECT_GE(r.x[is], p.lb[is]);
      EXPECT_LE(r.x[is], p.ub[is]);
    }
    // The safe answer misses the inequality row by at least what the box forces.
    EXPECT_GE(r.row_violation[1], p.lA[1] - row_max_over_box(p, 1) - 1e-12);
  }
}

TEST(Solver, FastMotionReproducerFeasibleVariantsSolve) {
  // The same data made feasible: (a) the inequality row relaxed below its box minimum range,
  // (b) the inequality row removed, (c) the inequality row just feasible (active at the optimum).
  for (int variant = 0; variant < 3; ++variant) {
    Problem p = fast_motion_problem();
    if (variant == 0) p.lA[1] = -0.58;
    if (variant == 1) {
      p.ni = 0;
      p.A.resize(7);
      p.lA.resize(1);
      p.uA.resize(1);
    }
    if (variant == 2) p.lA[1] = row_max_over_box(p, 1) - 1e-3;
    Settings dual_only;
    dual_only.box_fast_path = false;
    Solver reference(Dimensions{p.n, p.m, p.ne + p.ni}, dual_only);
    const Result& rd = reference.solve(p.view());
    ASSERT_EQ(rd.status, SolveStatus::optimal) << "variant " << variant;
    EXPECT_TRUE(check_kkt(p, rd).empty()) << "variant " << variant << ": " << check_kkt(p, rd);
    Solver solver = make_solver(p);
    const Result& r = solver.solve(p.view());
    ASSERT_EQ(r.status, SolveStatus::optimal) << "variant " << variant;
    EXPECT_TRUE(check_kkt(p, r).empty()) << "variant " << variant << ": " << check_kkt(p, r);
    EXPECT_NEAR(r.objective, rd.objective, 1e-9 * (1.0 + std::abs(rd.objective)));
    const Result& rw = solver.solve_warm(p.view());
    ASSERT_EQ(rw.status, SolveStatus::optimal) << "variant " << variant << " (warm)";
    EXPECT_NEAR(rw.objective, rd.objective, 1e-9 * (1.0 + std::abs(rd.objective)));
  }
}

// The near-degenerate class of the reproducer, feasible by construction: equality rows with O(1)
// entries on some columns and ~1e-13 round-off on the others (nearly parallel to a combination of
// bounds), narrow boxes (width 0.004–0.02) that do not contain 0 on the tiny-entry columns, soft
// rows pulling far outside the box (many active bounds), inequality rows satisfied (some tightly)
// at a known interior point x0. Every solve must be optimal and satisfy the KKT conditions, on
// both paths, cold and warm.
TEST(Solver, NearDependentEqualitiesWithNarrowBoxesAreSolved) {
  std::mt19937 rng(20261215u);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  int trials = 0;
  int determined_trials = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const int n = trial % 4 == 0 ? 7 : std::uniform_int_distribution<int>(2, 10)(rng);
    const int ne = std::uniform_int_distribution<int>(1, std::max(1, n / 3))(rng);
    const int ni = std::uniform_int_distribution<int>(0, std::min(3, n - 1 - ne))(rng);
    const int m = std::uniform_int_distribution<int>(1, n + 2)(rng);
    Problem p;
    p.n = n;
    p.m = m;
    p.ne = ne;
    p.ni = ni;
    p.mu = trial % 5 == 0 ? 0.0 : 1e-3;
    p.wq.assign(static_cast<std::size_t>(n), 1.0);
    // Which columns carry only round-off in the hard rows (at least one big column stays).
    std::vector<bool> tiny(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i)
      tiny[static_cast<std::size_t>(i)] = i % 2 == 1 || u01(rng) < 0.2;
    // The hard rows' O(1) parts stay well conditioned among themselves (more O(1) columns than
    // hard rows): two rows nearly parallel to each other would make the feasible set itself
    // ill-posed (its intersection known only to round-off / 1e-13), not just near-dependent on
    // the bounds.
    for (int i = 0, big = 0; i < n; ++i) {
      const auto is = static_cast<std::size_t>(i);
      if (big <= ne + ni) tiny[is] = tiny[is] && n - i > ne + ni + 1 - big;
      big += tiny[is] ? 0 : 1;
    }
    std::vector<double> x0(static_cast<std::size_t>(n));
    p.lb.resize(static_cast<std::size_t>(n));
    p.ub.resize(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      const auto is = static_cast<std::size_t>(i);
      const double width = 0.004 + 0.016 * u01(rng);
      double centre = 0.0;
      if (tiny[is]) {
        centre = (0.3 + 1.2 * u01(rng)) * (u01(rng) < 0.5 ? -1.0 : 1.0);  // 0 outside the box
      } else if (u01(rng) < 0.5) {
        centre = 0.01 * gauss(rng);
      }
      p.lb[is] = centre - 0.5 * width;
      p.ub[is] = centre + 0.5 * width;
      if (u01(rng) < 0.05) p.ub[is] = p.lb[is];  // fixed variable now and then
      x0[is] = p.lb[is] + (p.ub[is] - p.lb[is]) * u01(rng);
    }
    const int mg = ne + ni;
    p.A.resize(static_cast<std::size_t>(mg * n));
    p.lA.resize(static_cast<std::size_t>(mg));
    p.uA.resize(static_cast<std::size_t>(mg));
    for (int r = 0; r < mg; ++r) {
      double ax0 = 0.0;
      for (int i = 0; i < n; ++i) {
        const auto is = static_cast<std::size_t>(i);
        const double big = 0.3 * gauss(rng);
        const double v = tiny[is] ? (u01(rng) < 0.8 ? 1e-13 * gauss(rng) : 0.0) : big;
        p.A[static_cast<std::size_t>(r * n + i)] = v;
        ax0 += v * x0[is];
      }
      const auto rs = static_cast<std::size_t>(r);
      if (r < ne) {
        p.lA[rs] = ax0;
        p.uA[rs] = ax0;
      } else {
        const double slack = u01(rng) < 0.5 ? 0.0 : 0.01 * u01(rng);
        p.lA[rs] = u01(rng) < 0.7 ? ax0 - slack : -kInfinity;
        p.uA[rs] = u01(rng) < 0.7 ? ax0 + slack : kInfinity;
      }
    }
    p.J.resize(static_cast<std::size_t>(m * n));
    p.b.resize(static_cast<std::size_t>(m));
    p.w.resize(static_cast<std::size_t>(m));
    for (int r = 0; r < m; ++r) {
      for (int i = 0; i < n; ++i)
        p.J[static_cast<std::size_t>(r * n + i)] = 0.3 * gauss(rng);
      p.b[static_cast<std::size_t>(r)] = 2.0 * gauss(rng);  // far outside the narrow box
      p.w[static_cast<std::size_t>(r)] = 1.0;
    }
    Settings dual_only;
    dual_only.box_fast_path = false;
    Solver reference(Dimensions{n, m, mg}, dual_only);
    const Result& rd = reference.solve(p.view());
    ASSERT_EQ(rd.status, SolveStatus::optimal)
        << "trial " << trial << " n " << n << " (dual only): " << to_string(rd.status) << " "
        << to_string(rd.fault.field) << " " << rd.fault.row;
    const std::string kd = check_kkt(p, rd);
    ASSERT_TRUE(kd.empty()) << "trial " << trial << " (dual only): " << kd;
    Solver solver = make_solver(p);
    const Result& r = solver.solve(p.view());
    ASSERT_EQ(r.status, SolveStatus::optimal) << "trial " << trial << " n " << n;
    const std::string k = check_kkt(p, r);
    ASSERT_TRUE(k.empty()) << "trial " << trial << ": " << k;
    // When the optimum rests on the round-off entries (an equality pinning a variable through a
    // ~1e-13 coefficient: multipliers ~1e12), that variable is determined only to the feasibility
    // tolerance / 1e-13, i.e. not at all: any point of that segment is a correct answer, and the
    // paths may pick different ones. Objectives are compared only when the solution is determined.
    double mult = 0.0;
    for (double v : rd.bound_multiplier)
      mult = std::max(mult, std::abs(v));
    for (double v : rd.row_multiplier)
      mult = std::max(mult, std::abs(v));
    const bool determined = mult < 1e6;
    if (determined) {
      EXPECT_NEAR(r.objective, rd.objective, 1e-9 * (1.0 + std::abs(rd.objective)))
          << "trial " << trial;
    }
    const Result& rw = solver.solve_warm(p.view());
    ASSERT_EQ(rw.status, SolveStatus::optimal) << "trial " << trial << " (warm)";
    const std::string kw = check_kkt(p, rw);
    ASSERT_TRUE(kw.empty()) << "trial " << trial << " (warm): " << kw;
    if (determined) {
      EXPECT_NEAR(rw.objective, rd.objective, 1e-9 * (1.0 + std::abs(rd.objective)))
          << "trial " << trial << " (warm)";
      ++determined_trials;
    }
    ++trials;
  }
  EXPECT_EQ(trials, 2000);
  EXPECT_GT(determined_trials, 1000);
}

TEST(Solver, RandomConflictsNeverGiveNaN) {
  std::mt19937 rng(99);
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 2 + trial % 6;
    Problem p = random_problem(rng, n, n, 1 + trial % 3, 2, {});
    // Make the first equality unreachable inside the box.
    double an = 0.0;
    for (int i = 0; i < n; ++i)
      an += std::abs(p.A[static_cast<std::size_t>(i)]);
    p.lA[0] = p.uA[0] = 10.0 * (an + 1.0);
    Solver solver = make_solver(p);
    const Result& r = solver.solve(p.view());
    ASSERT_EQ(r.status, SolveStatus::infeasible) << trial;
    ASSERT_TRUE(all_finite(r, n));
    for (int i = 0; i < n; ++i) {
      EXPECT_EQ(r.bound_violation[static_cast<std::size_t>(i)], 0.0);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Invalid input.

TEST(Solver, NaNAndInfAreRejectedWithTheirPlace) {
  Problem p = two_var_problem();
  Solver solver = make_solver(p);
  p.J[3] = std::numeric_limits<double>::quiet_NaN();
  const Result& r1 = solver.solve(p.view());
  EXPECT_EQ(r1.status, SolveStatus::invalid_input);
  EXPECT_EQ(r1.fault.field, Field::J);
  EXPECT_EQ(r1.fault.reason, FaultReason::not_finite);
  EXPECT_EQ(r1.fault.row, 1);
  EXPECT_EQ(r1.fault.column, 1);
  EXPECT_EQ(r1.x[0], 0.0);
  EXPECT_EQ(r1.x[1], 0.0);
  p = two_var_problem();
  p.b[0] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(solver.solve(p.view()).fault.field, Field::b);
  p = two_var_problem();
  p.ub[1] = std::numeric_limits<double>::quiet_NaN();
  const Result& r2 = solver.solve(p.view());
  EXPECT_EQ(r2.fault.field, Field::ub);
  EXPECT_EQ(r2.fault.row, 1);
  p = two_var_problem();
  p.mu = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(solver.solve(p.view()).fault.field, Field::mu);
}

TEST(Solver, InvertedBoundsAreRejected) {
  Problem p = two_var_problem();
  p.lb[1] = 2.0;
  Solver solver = make_solver(p);
  const Result& r = solver.solve(p.view());
  EXPECT_EQ(r.status, SolveStatus::invalid_input);
  EXPECT_EQ(r.fault.field, Field::lb);
  EXPECT_EQ(r.fault.reason, FaultReason::inverted_bounds);
  EXPECT_EQ(r.fault.row, 1);
  char buf[160];
  describe(r, buf, sizeof buf);
  EXPECT_EQ(std::string(buf), "invalid input: lb[1]: lower side above upper side");

  Problem q = two_var_problem();
  q.ni = 1;
  q.A = {1, 0};
  q.lA = {1};
  q.uA = {0};
  Solver s2 = make_solver(q);
  EXPECT_EQ(s2.solve(q.view()).fault.field, Field::lA);
  EXPECT_EQ(s2.result().fault.reason, FaultReason::inverted_bounds);
}

TEST(Solver, OtherInvalidInputs) {
  Problem p = two_var_problem();
  Solver solver(Dimensions{2, 2, 1});
  p.w[1] = -1.0;
  EXPECT_EQ(solver.solve(p.view()).fault.reason, FaultReason::negative_weight);
  EXPECT_EQ(solver.result().fault.field, Field::w);
  p = two_var_problem();
  p.ne = 1;
  p.A = {1, 0};
  p.lA = {0};
  p.uA = {1};
  EXPECT_EQ(solver.solve(p.view()).fault.reason, FaultReason::equality_not_equal);
  p = two_var_problem();
  p.n = 3;
  EXPECT_EQ(solver.solve(p.view()).fault.reason, FaultReason::bad_dimensions);
  p = two_var_problem();
  p.b.pop_back();
  EXPECT_EQ(solver.solve(p.view()).fault.field, Field::b);
  EXPECT_EQ(solver.validate(two_var_problem().view()), SolveStatus::optimal);
  EXPECT_THROW(Solver(Dimensions{0, 1, 1}), Error);
  Settings bad;
  bad.feasibility_tolerance = -1.0;
  EXPECT_THROW(Solver(Dimensions{2, 1, 1}, bad), Error);
}

TEST(Solver, StatusMessages) {
  EXPECT_EQ(to_string(SolveStatus::optimal), "optimal");
  EXPECT_EQ(to_string(SolveStatus::iteration_limit), "iteration limit reached");
  EXPECT_EQ(to_string(SolveStatus::infeasible), "hard constraints are infeasible");
  EXPECT_EQ(to_string(SolveStatus::invalid_input), "invalid input");
  EXPECT_EQ(to_string(Field::uA), "uA");
  EXPECT_EQ(to_string(FaultReason::not_finite), "not a finite number");
}

TEST(Solver, IterationLimitGivesAClampedAnswer) {
  std::mt19937 rng(5);
  Flavor f;
  f.all_active = true;
  const Problem p = random_problem(rng, 7, 7, 0, 0, f);
  Settings s;
  s.max_iterations = 1;
  Solver solver(Dimensions{7, 7, 0}, s);
  const Result& r = solver.solve(p.view());
  EXPECT_EQ(r.status, SolveStatus::iteration_limit);
  ASSERT_TRUE(all_finite(r, 7));
  for (int i = 0; i < 7; ++i)
    EXPECT_EQ(r.bound_violation[static_cast<std::size_t>(i)], 0.0);
}

// ---------------------------------------------------------------------------------------------
// Warm start.

TEST(Solver, WarmStartGivesTheColdAnswer) {
  std::mt19937 rng(31337);
  std::normal_distribution<double> gauss(0.0, 1.0);
  for (int seq = 0; seq < 40; ++seq) {
    const int n = seq % 2 == 0 ? 7 : 4 + seq % 9;
    const int ne = seq % 3 == 0 ? 1 : 0;
    const int ni = seq % 4;
    Problem p = random_problem(rng, n, n - 1, ne, ni, {});
    Solver cold = make_solver(p);
    Solver warm = make_solver(p);
    for (int step = 0; step < 50; ++step) {
      // A smooth drift of the targets and the box.
      for (double& v : p.b)
        v += 0.05 * gauss(rng);
      for (std::size_t i = 0; i < p.lb.size(); ++i) {
        const double d = 0.02 * gauss(rng);
        p.lb[i] += d;
        p.ub[i] += d;
      }
      const Result& rc = cold.solve(p.view());
      const Result& rw = warm.solve_warm(p.view());
      ASSERT_EQ(rc.status, SolveStatus::optimal);
      ASSERT_EQ(rw.status, SolveStatus::optimal);
      for (int i = 0; i < n; ++i) {
        ASSERT_NEAR(rw.x[static_cast<std::size_t>(i)], rc.x[static_cast<std::size_t>(i)], 1e-9)
            << "seq " << seq << " step " << step;
      }
      ASSERT_TRUE(check_kkt(p, rw).empty()) << check_kkt(p, rw);
    }
  }
}

TEST(Solver, AnyInitialWorkingSetGivesTheSameAnswer) {
  std::mt19937 rng(2718);
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 2 + trial % 9;
    const Problem p = random_problem(rng, n, n, trial % 2, trial % 4, {});
    Solver solver = make_solver(p);
    const Result& rc = solver.solve(p.view());
    ASSERT_EQ(rc.status, SolveStatus::optimal);
    const std::vector<double> x = std::vector<double>(rc.x.begin(), rc.x.begin() + n);
    WorkingSet guess = solver.make_working_set();
    for (Activity& a : guess.bounds)
      a = static_cast<Activity>(std::uniform_int_distribution<int>(0, 3)(rng));
    for (Activity& a : guess.rows)
      a = static_cast<Activity>(std::uniform_int_distribution<int>(0, 2)(rng));
    const Result& rw = solver.solve(p.view(), guess);
    ASSERT_EQ(rw.status, SolveStatus::optimal);
    for (int i = 0; i < n; ++i)
      ASSERT_NEAR(rw.x[static_cast<std::size_t>(i)], x[static_cast<std::size_t>(i)], 1e-9);
    // From its own solution's working set: no further changes needed beyond re-adding it.
    const WorkingSet own = solver.working_set();
    const Result& rs = solver.solve(p.view(), own);
    ASSERT_EQ(rs.status, SolveStatus::optimal);
    for (int i = 0; i < n; ++i)
      ASSERT_NEAR(rs.x[static_cast<std::size_t>(i)], x[static_cast<std::size_t>(i)], 1e-9);
  }
}

// ---------------------------------------------------------------------------------------------
// Real time: no heap allocation in any solve path.

// A narrow box far from the unconstrained minimiser (the joint-limit box of a jerk-limited cycle):
// the optimum is a vertex. Warm-started from the opposite vertex, every bound's multiplier has
// the wrong sign; the fast path guesses the opposite side for a bound whose one-variable Newton
// step crosses the box, so it reaches the vertex in one iteration (releasing them would take at
// least two: all free, then all back at their other sides), with the dual method's answer.
TEST(Solver, NarrowBoxWarmStartedFromTheOppositeVertex) {
  std::mt19937 rng(21);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> unif(0.002, 0.02);
  for (const int n : {7, 9}) {
    Settings dual_only;
    dual_only.box_fast_path = false;
    for (int trial = 0; trial < 200; ++trial) {
      Problem p;
      p.n = n;
      p.m = n;
      p.mu = 1e-3;
      p.wq.assign(static_cast<std::size_t>(n), 1.0);
      std::vector<double> sign(static_cast<std::size_t>(n));
      for (int r = 0; r < n; ++r) {
        for (int c = 0; c < n; ++c)
          p.J.push_back(r == c ? 1.0 + 0.2 * std::abs(gauss(rng)) : 0.05 * gauss(rng));
        sign[static_cast<std::size_t>(r)] = rng() % 2 == 0 ? 1.0 : -1.0;
        p.w.push_back(1.0);
      }
      for (int r = 0; r < n; ++r)
        p.b.push_back(sign[static_cast<std::size_t>(r)] * (1.0 + std::abs(gauss(rng))));
      WorkingSet opposite(n, 0);
      for (int i = 0; i < n; ++i) {
        const double centre = 0.1 * gauss(rng), half = unif(rng);
        p.lb.push_back(centre - half);
        p.ub.push_back(centre + half);
        opposite.bounds[static_cast<std::size_t>(i)] =
            sign[static_cast<std::size_t>(i)] > 0 ? Activity::lower : Activity::upper;
      }
      Solver fast(Dimensions{n, n, 0});
      Solver dual(Dimensions{n, n, 0}, dual_only);
      const Result& r = fast.solve(p.view(), opposite);
      ASSERT_EQ(r.status, SolveStatus::optimal);
      EXPECT_EQ(r.iterations, 1) << "n " << n << ", trial " << trial;
      const Result& d = dual.solve(p.view());
      ASSERT_EQ(d.status, SolveStatus::optimal);
      for (int i = 0; i < n; ++i) {
        const auto is = static_cast<std::size_t>(i);
        EXPECT_NEAR(r.x[is], d.x[is], 1e-12);
        EXPECT_EQ(r.working_set.bounds[is], sign[is] > 0 ? Activity::upper : Activity::lower);
      }
    }
  }
}

TEST(Solver, SolveDoesNotAllocate) {
  std::mt19937 rng(11);
  Flavor deg;
  deg.rank_deficient = true;
  deg.redundant_rows = true;
  deg.equal_bounds = true;
  std::vector<Problem> problems;
  problems.push_back(random_problem(rng, 7, 6, 1, 2, {}));
  problems.push_back(random_problem(rng, 7, 6, 1, 2, deg));
  Problem infeasible = random_problem(rng, 7, 6, 1, 2, {});
  infeasible.lA[0] = infeasible.uA[0] = 1e3;
  problems.push_back(infeasible);
  Problem invalid = random_problem(rng, 7, 6, 1, 2, {});
  invalid.J[5] = std::numeric_limits<double>::quiet_NaN();
  problems.push_back(invalid);
  Solver solver(Dimensions{7, 6, 3});
  WorkingSet guess = solver.make_working_set();
  guess.bounds[2] = Activity::upper;
  for (int pass = 0; pass < 3; ++pass) {
    for (const Problem& p : problems) {
      const ProblemView v = p.view();
      char buf[128];
      baton::testing::AllocationCounter counter;
      const Result& a = solver.solve(v);
      const Result& b = solver.solve_warm(v);
      const Result& c = solver.solve(v, guess);
      describe(c, buf, sizeof buf);
      EXPECT_EQ(counter.count(), 0u) << to_string(a.status) << to_string(b.status);
    }
  }
  // Same for the run-time-size core.
  const Problem big = random_problem(rng, 25, 20, 2, 5, {});
  Solver s25 = make_solver(big);
  baton::testing::AllocationCounter counter;
  s25.solve(big.view());
  s25.solve_warm(big.view());
  EXPECT_EQ(counter.count(), 0u);
}

// One unbounded value across layers: ±kUnbounded (±inf, task::kUnbounded) on a side means the
// same as ±kInfinity (the files' 1e20); +inf as a lower side or −inf as an upper one is rejected.
TEST(Solver, UnboundedSidesAreAccepted) {
  std::mt19937 rng(99);
  for (int trial = 0; trial < 200; ++trial) {
    testing::Flavor f;
    f.no_bounds = true;
    Problem p = testing::random_problem(rng, 7, 6, 0, 3, f);
    Problem q = p;
    for (double& v : q.lb)
      if (v <= -kInfinity) v = -kUnbounded;
    for (double& v : q.ub)
      if (v >= kInfinity) v = kUnbounded;
    for (double& v : q.lA)
      if (v <= -kInfinity) v = -kUnbounded;
    for (double& v : q.uA)
      if (v >= kInfinity) v = kUnbounded;
    Solver a({7, 6, 3});
    Solver b({7, 6, 3});
    const Result& ra = a.solve(p.view());
    const Result& rb = b.solve(q.view());
    ASSERT_EQ(ra.status, SolveStatus::optimal);
    ASSERT_EQ(rb.status, SolveStatus::optimal);
    for (int i = 0; i < 7; ++i)
      ASSERT_EQ(ra.x[static_cast<std::size_t>(i)], rb.x[static_cast<std::size_t>(i)]);
  }
  Problem p = two_var_problem();
  Solver solver = make_solver(p);
  p.lb[1] = kUnbounded;
  p.ub[1] = kUnbounded;
  EXPECT_EQ(solver.solve(p.view()).fault.field, Field::lb);
  EXPECT_EQ(solver.result().fault.reason, FaultReason::not_finite);
  p = two_var_problem();
  p.ub[0] = -kUnbounded;
  p.lb[0] = -kUnbounded;
  EXPECT_EQ(solver.solve(p.view()).fault.field, Field::ub);
}

}  // namespace
}  // namespace baton::qp
