#pragma once
// Elastic rows (soft inequalities): ½ wE_k · dist(E_k x, [lE_k, uE_k])² in the objective, the
// slack formulation lE ≤ E x − s ≤ uE, ½ Σ wE s² with s eliminated. The penalty is piecewise
// quadratic: zero while a row holds, ½ wE (E_k x − side)² — a soft row aimed at the side — while it
// is violated. A pass solves the QP (box and hard rows, warm) with the penalties of the rows
// guessed violated added to H and g (rank-1 updates), then re-guesses from the new point; an exact
// line search on the true objective between the passes' points keeps the objective decreasing
// (a globalised semismooth Newton method; Mangasarian's finite Newton method with constraints).
// When the guess repeats at the pass's own solution, that point satisfies the KKT conditions of
// the slack formulation exactly. docs/qp.md, "Elastic rows".

#include <cmath>

#include "qp/core.hpp"

namespace baton::qp::detail {

// Overflow of an elastic row's penalty (w·‖e‖² or w·|side|·‖e‖): names the row in fault_.
template <int N>
bool Core<N>::check_elastic_overflow() noexcept {
  const int nn = n();
  for (int k = 0; k < me_; ++k) {
    const auto ks = static_cast<std::size_t>(k);
    const double* __restrict e = p_.E.data() + k * nn;
    double s = 0.0;
    for (int i = 0; i < nn; ++i)
      s += e[i] * e[i];
    const double norm = std::sqrt(s);
    e_norm_[ks] = norm;
    const double w = p_.wE[ks];
    double side = 0.0;
    if (std::abs(p_.lE[ks]) < kInfinity) side = max2(side, std::abs(p_.lE[ks]));
    if (std::abs(p_.uE[ks]) < kInfinity) side = max2(side, std::abs(p_.uE[ks]));
    if (!std::isfinite(w * s) || !std::isfinite(w * side * norm)) {
      fault_ = Fault{Field::E, FaultReason::overflow, k, -1};
      return true;
    }
  }
  return false;
}

// Keeps H and g without the penalties; the first guess is the caller's (warm) or none (cold).
template <int N>
void Core<N>::start_elastic(const WorkingSet* initial) noexcept {
  const int l = ld();
  const int nn = n();
  for (int i = 0; i < l * nn; ++i)
    H0_[static_cast<std::size_t>(i)] = H_[static_cast<std::size_t>(i)];
  for (int i = 0; i < l; ++i)
    g0_[static_cast<std::size_t>(i)] = g_[static_cast<std::size_t>(i)];
  const int known = initial != nullptr ? static_cast<int>(initial->elastic.size()) : 0;
  for (int k = 0; k < me_; ++k) {
    const auto ks = static_cast<std::size_t>(k);
    Activity a = k < known ? initial->elastic[ks] : Activity::inactive;
    if ((a == Activity::lower && !(p_.lE[ks] > -kInfinity)) ||
        (a == Activity::upper && !(p_.uE[ks] < kInfinity)) || a == Activity::equal) {
      a = Activity::inactive;
    }
    estate_[ks] = a;
  }
}

// H = H0 + Σ_S w e eᵀ, g = g0 − Σ_S w·side·e over the rows guessed violated.
template <int N>
void Core<N>::apply_elastic() noexcept {
  const int nn = n();
  const int l = ld();
  double* __restrict H = H_.data();
  double* __restrict g = g_.data();
  for (int i = 0; i < l * nn; ++i)
    H[i] = H0_[static_cast<std::size_t>(i)];
  for (int i = 0; i < l; ++i)
    g[i] = g0_[static_cast<std::size_t>(i)];
  for (int k = 0; k < me_; ++k) {
    const auto ks = static_cast<std::size_t>(k);
    const Activity a = estate_[ks];
    if (a == Activity::inactive) continue;
    const double* __restrict e = p_.E.data() + k * nn;
    const double w = p_.wE[ks];
    const double side = a == Activity::lower ? p_.lE[ks] : p_.uE[ks];
    for (int c = 0; c < nn; ++c) {
      const double t = w * e[c];
      g[c] -= t * side;
      double* __restrict col = H + c * l;
      for (int i = 0; i < nn; ++i)
        col[i] += t * e[i];
    }
  }
}

template <int N>
void Core<N>::elastic_values(const double* x, double* v) const noexcept {
  const int nn = n();
  for (int k = 0; k < me_; ++k) {
    const double* __restrict e = p_.E.data() + k * nn;
    double s = 0.0;
    for (int i = 0; i < nn; ++i)
      s += e[i] * x[i];
    v[k] = s;
  }
}

// The guess at x_: a row violated beyond the feasibility tolerance is penalised at that side; a
// row within the tolerance band of a side keeps its guess (no flip-flop on round-off). Returns
// whether any guess changed.
template <int N>
bool Core<N>::update_elastic_state() noexcept {
  elastic_values(x_.data(), e_val_.data());
  const double tol = settings_.feasibility_tolerance;
  bool changed = false;
  for (int k = 0; k < me_; ++k) {
    const auto ks = static_cast<std::size_t>(k);
    const double v = e_val_[ks];
    const double lo = p_.lE[ks];
    const double hi = p_.uE[ks];
    const double tl = tol * (e_norm_[ks] + std::abs(lo));
    const double tu = tol * (e_norm_[ks] + std::abs(hi));
    const bool has_lo = lo > -kInfinity;
    const bool has_hi = hi < kInfinity;
    const Activity old = estate_[ks];
    Activity a = Activity::inactive;
    if (has_lo && v < lo - tl) {
      a = Activity::lower;
    } else if (has_hi && v > hi + tu) {
      a = Activity::upper;
    } else if ((old == Activity::lower && v <= lo + tl) ||
               (old == Activity::upper && v >= hi - tu)) {
      a = old;
    }
    if (a != old) {
      estate_[ks] = a;
      changed = true;
    }
  }
  return changed;
}

// The guess at the line search's point xk + t d (t < 1): the rows violated just beyond it along d,
// so a row the search stopped at (its side reached, d leading into violation) is penalised in the
// next pass. Without it the next pass would ignore that row, run into it, and the search would
// stall at t ≈ 0. Uses the values line_search() left (at xk and along d).
template <int N>
void Core<N>::elastic_state_along(double t) noexcept {
  const double tol = settings_.feasibility_tolerance;
  for (int k = 0; k < me_; ++k) {
    const auto ks = static_cast<std::size_t>(k);
    const double vd = e_dir_[ks];
    const double v = e_val_[ks] + t * vd;
    const double lo = p_.lE[ks];
    const double hi = p_.uE[ks];
    const double tl = tol * (e_norm_[ks] + std::abs(lo));
    const double tu = tol * (e_norm_[ks] + std::abs(hi));
    Activity a = Activity::inactive;
    if (lo > -kInfinity && (v < lo - tl || (v <= lo + tl && vd < 0.0))) {
      a = Activity::lower;
    } else if (hi < kInfinity && (v > hi + tu || (v >= hi - tu && vd > 0.0))) {
      a = Activity::upper;
    }
    estate_[ks] = a;
  }
}

// Exact line search on the true objective F between the previous pass's point xk_ and this pass's
// solution x_ (both feasible, so every point between is): the t ∈ [0, 1] where
// φ'(t) = ∇F(xk + t d)ᵀd (piecewise linear, nondecreasing) crosses zero, by safeguarded Newton
// steps on its pieces. Returns 1 when φ'(1) ≤ 0.
template <int N>
double Core<N>::line_search() noexcept {
  const int nn = n();
  const int l = ld();
  const double* __restrict H0 = H0_.data();
  const double* __restrict xk = xk_.data();
  double* __restrict d = dir_.data();
  double* __restrict hd = hd_.data();
  for (int i = 0; i < nn; ++i)
    d[i] = x_[static_cast<std::size_t>(i)] - xk[i];
  for (int i = 0; i < nn; ++i)
    hd[i] = 0.0;
  for (int c = 0; c < nn; ++c) {
    const double* __restrict col = H0 + c * l;
    for (int i = 0; i < nn; ++i)
      hd[i] += col[i] * d[c];
  }
  double a0 = 0.0, b0 = 0.0;
  for (int i = 0; i < nn; ++i) {
    a0 += (xk[i] * hd[i]) + g0_[static_cast<std::size_t>(i)] * d[i];
    b0 += d[i] * hd[i];
  }
  elastic_values(xk, e_val_.data());
  elastic_values(d, e_dir_.data());
  // φ'(t) and its slope on the piece containing t.
  const auto derivative = [&](double t, double& slope) {
    double f = a0 + t * b0;
    slope = b0;
    for (int k = 0; k < me_; ++k) {
      const auto ks = static_cast<std::size_t>(k);
      const double vd = e_dir_[ks];
      if (vd == 0.0) continue;
      const double v = e_val_[ks] + t * vd;
      const double w = p_.wE[ks];
      double viol = 0.0;
      if (p_.uE[ks] < kInfinity && v > p_.uE[ks]) viol = v - p_.uE[ks];
      if (p_.lE[ks] > -kInfinity && v < p_.lE[ks]) viol = v - p_.lE[ks];
      if (viol != 0.0) {
        f += w * viol * vd;
        slope += w * vd * vd;
      }
    }
    return f;
  };
  double slope = 0.0;
  double f = derivative(1.0, slope);
  if (!(f > 0.0)) return 1.0;
  double lo = 0.0, hi = 1.0, t = 1.0;
  for (int it = 0; it < 64; ++it) {
    if (f > 0.0) {
      hi = t;
    } else {
      lo = t;
    }
    double next = slope > 0.0 ? t - f / slope : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (std::abs(next - t) <= 1e-15) break;
    t = next;
    f = derivative(t, slope);
    if (f == 0.0) break;
  }
  return t;
}

}  // namespace baton::qp::detail
