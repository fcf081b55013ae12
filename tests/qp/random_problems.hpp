#pragma once
// Seeded random QPs of the eTaSL form (and their degenerate variants) and a KKT checker, shared by
// the qp tests.

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "baton/qp/problem.hpp"
#include "baton/qp/result.hpp"

namespace baton::qp::testing {

/// Degenerate features a generated problem may have.
struct Flavor {
  bool rank_deficient = false;  ///< J has rank < n and μ = 0 (H only semidefinite)
  bool redundant_rows = false;  ///< duplicate soft rows and duplicate general rows
  bool equal_bounds = false;    ///< some lb == ub
  bool all_active = false;      ///< targets far outside the box: every bound active
  bool no_bounds = false;       ///< some sides absent (±1e20)
};

inline Problem random_problem(std::mt19937& rng, int n, int m, int ne, int ni, Flavor f = {}) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> unif(0.0, 1.0);
  Problem p;
  p.n = n;
  p.m = m;
  p.ne = ne;
  p.ni = ni;
  const auto un = static_cast<std::size_t>(n);
  const auto um = static_cast<std::size_t>(m);
  p.J.resize(um * un);
  if (f.rank_deficient && m > 0) {
    // J = U V with inner dimension < n.
    const int rank = std::max(1, std::min(m, n) - 1 - static_cast<int>(unif(rng) * 2.0));
    std::vector<double> U(um * static_cast<std::size_t>(rank)),
        V(static_cast<std::size_t>(rank) * un);
    for (double& v : U)
      v = gauss(rng);
    for (double& v : V)
      v = gauss(rng);
    for (int r = 0; r < m; ++r) {
      for (int c = 0; c < n; ++c) {
        double s = 0.0;
        for (int k = 0; k < rank; ++k) {
          s += U[static_cast<std::size_t>(r * rank + k)] * V[static_cast<std::size_t>(k * n + c)];
        }
        p.J[static_cast<std::size_t>(r * n + c)] = s;
      }
    }
  } else {
    for (double& v : p.J)
      v = gauss(rng);
  }
  p.b.resize(um);
  const double target_scale = f.all_active ? 50.0 : 1.5;
  for (double& v : p.b)
    v = target_scale * gauss(rng);
  p.w.resize(um);
  for (double& v : p.w)
    v = 0.1 + unif(rng);
  if (f.redundant_rows && m >= 2) {
    // Soft row 1 duplicates row 0 (with another weight and target).
    for (int c = 0; c < n; ++c)
      p.J[static_cast<std::size_t>(n + c)] = p.J[static_cast<std::size_t>(c)];
  }
  p.wq.resize(un);
  for (double& v : p.wq)
    v = 0.5 + unif(rng);
  p.mu = f.rank_deficient ? 0.0 : std::pow(10.0, -4.0 + 3.0 * unif(rng));
  p.lb.resize(un);
  p.ub.resize(un);
  for (std::size_t i = 0; i < un; ++i) {
    const double c = 0.3 * gauss(rng);
    const double h = 0.2 + unif(rng);
    p.lb[i] = c - h;
    p.ub[i] = c + h;
    if (f.equal_bounds && unif(rng) < 0.3) p.ub[i] = p.lb[i];
    if (f.no_bounds && unif(rng) < 0.3) p.lb[i] = -kInfinity;
    if (f.no_bounds && unif(rng) < 0.3) p.ub[i] = kInfinity;
  }
  const int mg = ne + ni;
  p.A.resize(static_cast<std::size_t>(mg) * un);
  for (double& v : p.A)
    v = gauss(rng);
  // A feasible point inside the box, to make the general rows consistent.
  std::vector<double> x0(un);
  for (std::size_t i = 0; i < un; ++i) {
    double lo = std::max(p.lb[i], -1.0);
    double hi = std::min(p.ub[i], 1.0);
    if (lo > hi) lo = hi = std::clamp(0.0, p.lb[i], p.ub[i]);
    x0[i] = lo + (hi - lo) * (0.2 + 0.6 * unif(rng));
  }
  if (f.redundant_rows && mg >= 2) {
    for (int c = 0; c < n; ++c) {
      p.A[static_cast<std::size_t>((mg - 1) * n + c)] = p.A[static_cast<std::size_t>(c)];
    }
  }
  p.lA.resize(static_cast<std::size_t>(mg));
  p.uA.resize(static_cast<std::size_t>(mg));
  for (int r = 0; r < mg; ++r) {
    double ax = 0.0;
    for (int c = 0; c < n; ++c)
      ax += p.A[static_cast<std::size_t>(r * n + c)] * x0[static_cast<std::size_t>(c)];
    const auto rs = static_cast<std::size_t>(r);
    if (r < ne) {
      p.lA[rs] = p.uA[rs] = ax;
    } else {
      const double kind = unif(rng);
      p.lA[rs] = kind < 0.33 ? -kInfinity : ax - 0.3 * unif(rng);
      p.uA[rs] = kind > 0.66 ? kInfinity : ax + 0.3 * unif(rng);
      if (kind >= 0.33 && kind <= 0.66 && unif(rng) < 0.2) p.lA[rs] = p.uA[rs] = ax;  // equality
    }
  }
  if (f.redundant_rows && mg >= 2) {
    // The duplicate keeps the same sides, so it is consistent.
    const auto last = static_cast<std::size_t>(mg - 1);
    if (ne > 0 && mg - 1 >= ne) {
      p.lA[last] = p.lA[0] - 0.1;
      p.uA[last] = p.uA[0] + 0.1;
    } else if (ne == 0) {
      p.lA[last] = p.lA[0];
      p.uA[last] = p.uA[0];
    }
  }
  return p;
}

/// H = JᵀWJ + μ diag(wq), g = −JᵀWb (row-major H).
inline void normal_equations(const Problem& p, std::vector<double>& H, std::vector<double>& g) {
  const auto n = static_cast<std::size_t>(p.n);
  H.assign(n * n, 0.0);
  g.assign(n, 0.0);
  for (int r = 0; r < p.m; ++r) {
    const auto rs = static_cast<std::size_t>(r);
    for (std::size_t i = 0; i < n; ++i) {
      const double ji = p.J[rs * n + i];
      g[i] -= p.w[rs] * p.b[rs] * ji;
      for (std::size_t k = 0; k < n; ++k)
        H[i * n + k] += p.w[rs] * ji * p.J[rs * n + k];
    }
  }
  for (std::size_t i = 0; i < n; ++i)
    H[i * n + i] += p.mu * p.wq[i];
}

inline double objective(const Problem& p, const std::vector<double>& x) {
  const auto n = static_cast<std::size_t>(p.n);
  double f = 0.0;
  for (int r = 0; r < p.m; ++r) {
    const auto rs = static_cast<std::size_t>(r);
    double e = -p.b[rs];
    for (std::size_t i = 0; i < n; ++i)
      e += p.J[rs * n + i] * x[i];
    f += 0.5 * p.w[rs] * e * e;
  }
  for (std::size_t i = 0; i < n; ++i)
    f += 0.5 * p.mu * p.wq[i] * x[i] * x[i];
  return f;
}

/// Checks the KKT conditions of `r` for `p`; returns an empty string when they hold, else what
/// failed. Tolerances are relative to the problem's scale.
inline std::string check_kkt(const Problem& p, const Result& r, double tol = 1e-8) {
  const auto n = static_cast<std::size_t>(p.n);
  const int mg = p.ne + p.ni;
  std::vector<double> H, g;
  normal_equations(p, H, g);
  double scale = 1.0;
  for (double v : H)
    scale = std::max(scale, std::abs(v));
  for (double v : g)
    scale = std::max(scale, std::abs(v));
  double xs = 1.0;
  for (std::size_t i = 0; i < n; ++i)
    xs = std::max(xs, std::abs(r.x[i]));
  double mult_scale = 1.0;
  for (std::size_t i = 0; i < n; ++i)
    mult_scale = std::max(mult_scale, std::abs(r.bound_multiplier[i]));
  for (int k = 0; k < mg; ++k)
    mult_scale = std::max(mult_scale, std::abs(r.row_multiplier[static_cast<std::size_t>(k)]));
  auto fail = [](const std::string& what, std::size_t i, double v) {
    return what + " at " + std::to_string(i) + ": " + std::to_string(v);
  };
  // Stationarity: H x + g − λ_b − Aᵀ λ_r = 0.
  for (std::size_t i = 0; i < n; ++i) {
    double s = g[i] - r.bound_multiplier[i];
    for (std::size_t k = 0; k < n; ++k)
      s += H[i * n + k] * r.x[k];
    for (int k = 0; k < mg; ++k) {
      s -= p.A[static_cast<std::size_t>(k) * n + i] * r.row_multiplier[static_cast<std::size_t>(k)];
    }
    if (!(std::abs(s) <= tol * scale * xs * mult_scale)) return fail("stationarity", i, s);
  }
  const double ftol = 1e-9;
  // Primal feasibility, dual feasibility (signs), complementarity.
  for (std::size_t i = 0; i < n; ++i) {
    const double x = r.x[i];
    const double lo = p.lb[i];
    const double hi = p.ub[i];
    if (x < lo - ftol * (1 + std::abs(lo)) || x > hi + ftol * (1 + std::abs(hi))) {
      return fail("bound violated", i, x);
    }
    const double l = r.bound_multiplier[i];
    const bool fixed = lo == hi;
    if (!fixed) {
      if (l > tol * mult_scale && std::abs(x - lo) > ftol * (1 + std::abs(lo))) {
        return fail("positive bound multiplier off the lower bound", i, l);
      }
      if (l < -tol * mult_scale && std::abs(x - hi) > ftol * (1 + std::abs(hi))) {
        return fail("negative bound multiplier off the upper bound", i, l);
      }
    }
  }
  for (int k = 0; k < mg; ++k) {
    const auto ks = static_cast<std::size_t>(k);
    double ax = 0.0;
    double an = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      ax += p.A[ks * n + i] * r.x[i];
      an += std::abs(p.A[ks * n + i]);
    }
    const double lo = p.lA[ks];
    const double hi = p.uA[ks];
    double side = 0.0;
    if (lo > -kInfinity) side = std::max(side, std::abs(lo));
    if (hi < kInfinity) side = std::max(side, std::abs(hi));
    const double t = ftol * (an * xs + side + 1.0);
    if (ax < lo - t || ax > hi + t) return fail("general row violated", ks, ax);
    const double l = r.row_multiplier[ks];
    if (lo != hi) {
      if (l > tol * mult_scale && std::abs(ax - lo) > t)
        return fail("positive row multiplier off lA", ks, l);
      if (l < -tol * mult_scale && std::abs(ax - hi) > t)
        return fail("negative row multiplier off uA", ks, l);
    }
  }
  return {};
}

}  // namespace baton::qp::testing
