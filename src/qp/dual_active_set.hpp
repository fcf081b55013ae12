#pragma once
// Step 5: the Goldfarb–Idnani iteration — equalities first, then the warm-start working set (closed
// form on that set, negative multipliers dropped), then add the most violated constraint until none
// is violated. The dual iterate is feasible throughout, so the first primal-feasible x is optimal.

#include <cmath>
#include <limits>

#include "qp/add_constraint.hpp"
#include "qp/core.hpp"
#include "qp/drop_constraint.hpp"

namespace baton::qp::detail {

namespace {
/// ‖d₂‖² below this times ‖d‖² means the normal lies in the span of the active normals.
constexpr double kDependentRatio = 1e-22;
/// Same, stricter, for the warm-start working set (keeps R well conditioned).
constexpr double kWarmDependentRatio = 1e-12;
}  // namespace

template <int N>
SolveStatus Core<N>::run(const WorkingSet* initial) noexcept {
  const int nn = n();
  q_ = 0;
  drops_ = 0;
  for (int i = 0; i < nn; ++i) {
    bstate_[static_cast<std::size_t>(i)] = Activity::inactive;
    skip_[static_cast<std::size_t>(i)] = 0;
  }
  for (int r = 0; r < mg_; ++r) {
    rstate_[static_cast<std::size_t>(r)] = Activity::inactive;
    skip_[static_cast<std::size_t>(nn + r)] = 0;
  }
  solve_unconstrained();
  // Fast exit: nothing to add, the unconstrained minimiser is feasible (𝒥 not needed).
  if (!has_equalities_ && initial == nullptr) {
    int sign = 0;
    if (most_violated(sign) < 0) return SolveStatus::optimal;
  }
  reset_factorization();
  const SolveStatus eq = add_equalities();
  if (eq != SolveStatus::optimal) return eq;
  if (initial != nullptr) {
    add_working_set(*initial);
    if (q_ > 0) {
      closed_form();
      // Drop the most negative inequality multiplier until the dual iterate is feasible.
      for (;;) {
        int worst = -1;
        double umin = 0.0;
        double umax = 0.0;
        for (int j = 0; j < q_; ++j)
          umax = max2(umax, std::abs(u_[static_cast<std::size_t>(j)]));
        const double floor = -1e-14 * (1.0 + umax);
        for (int j = 0; j < q_; ++j) {
          const auto js = static_cast<std::size_t>(j);
          if (act_eq_[js]) continue;
          if (u_[js] < umin) {
            umin = u_[js];
            worst = j;
          }
        }
        if (worst < 0 || umin >= floor) {
          for (int j = 0; j < q_; ++j) {
            const auto js = static_cast<std::size_t>(j);
            if (!act_eq_[js] && u_[js] < 0.0) u_[js] = 0.0;
          }
          break;
        }
        drop_from_factorization(worst);
        ++iterations_;
        closed_form();
      }
    }
  }
  for (;;) {
    int sign = 0;
    const int k = most_violated(sign);
    if (k < 0) return SolveStatus::optimal;
    switch (add_violated(k, sign)) {
      case AddOutcome::added:
      case AddOutcome::skipped:
        break;
      case AddOutcome::infeasible:
        return SolveStatus::infeasible;
      case AddOutcome::iteration_limit:
        return SolveStatus::iteration_limit;
    }
  }
}

template <int N>
SolveStatus Core<N>::add_equalities() noexcept {
  const int nn = n();
  const int total = nn + (use_rows_ ? mg_ : 0);
  // Rows first (the hard equalities of the task), then fixed variables (lb == ub).
  for (int pass = 0; pass < 2; ++pass) {
    const int begin = pass == 0 ? nn : 0;
    const int end = pass == 0 ? total : nn;
    for (int k = begin; k < end; ++k) {
      double lo, hi, scale;
      if (k < nn) {
        lo = p_.lb[static_cast<std::size_t>(k)];
        hi = p_.ub[static_cast<std::size_t>(k)];
        scale = 1.0;
      } else {
        lo = p_.lA[static_cast<std::size_t>(k - nn)];
        hi = p_.uA[static_cast<std::size_t>(k - nn)];
        scale = row_norm_[static_cast<std::size_t>(k - nn)];
      }
      if (lo != hi || !(std::abs(lo) < kInfinity)) continue;
      if (q_ >= nn) {
        // No room: the equality must already hold (it is dependent on the active ones).
        const double s = constraint_value(k, 1) - lo;
        if (std::abs(s) <= settings_.dependency_tolerance * (scale + std::abs(lo))) {
          set_state(k, Activity::equal);
          skip_[static_cast<std::size_t>(k)] = drops_ + 1;
          continue;
        }
        fault_ = Fault{k < nn ? Field::lb : Field::A, FaultReason::conflicting_constraint,
                       k < nn ? k : k - nn, -1};
        return SolveStatus::infeasible;
      }
      double s = constraint_value(k, 1) - lo;
      const int sign = s > 0.0 ? -1 : 1;
      s = -std::abs(s);
      compute_d(k, sign);
      double dn2 = 0.0;
      for (int j = 0; j < nn; ++j)
        dn2 += d_[static_cast<std::size_t>(j)] * d_[static_cast<std::size_t>(j)];
      const double dd2 = compute_z_r();
      if (!(dd2 > kDependentRatio * dn2)) {
        if (-s <= settings_.dependency_tolerance * (scale + std::abs(lo))) {
          set_state(k, Activity::equal);
          skip_[static_cast<std::size_t>(k)] = drops_ + 1;
          continue;
        }
        fault_ = k < nn ? conflict_fault(k, sign)
                        : Fault{Field::A, FaultReason::conflicting_constraint, k - nn, -1};
        return SolveStatus::infeasible;
      }
      const double t = -s / dd2;
      for (int i = 0; i < nn; ++i)
        x_[static_cast<std::size_t>(i)] += t * z_[static_cast<std::size_t>(i)];
      for (int j = 0; j < q_; ++j)
        u_[static_cast<std::size_t>(j)] -= t * r_[static_cast<std::size_t>(j)];
      add_to_factorization(k, sign, true, constraint_rhs(k, sign), t);
      if (k < nn) x_[static_cast<std::size_t>(k)] = lo;
      ++iterations_;
    }
  }
  return SolveStatus::optimal;
}

template <int N>
void Core<N>::add_working_set(const WorkingSet& initial) noexcept {
  const int nn = n();
  auto try_add = [&](int k, int sign) {
    if (q_ >= nn) return;
    compute_d(k, sign);
    double dn2 = 0.0;
    double dd2 = 0.0;
    for (int j = 0; j < nn; ++j) {
      const double v = d_[static_cast<std::size_t>(j)];
      dn2 += v * v;
      if (j >= q_) dd2 += v * v;
    }
    if (!(dd2 > kWarmDependentRatio * dn2)) return;
    add_to_factorization(k, sign, false, constraint_rhs(k, sign), 0.0);
    ++iterations_;
  };
  const int nb = std::min(nn, static_cast<int>(initial.bounds.size()));
  for (int i = 0; i < nb; ++i) {
    const auto is = static_cast<std::size_t>(i);
    if (bstate_[is] != Activity::inactive) continue;
    const Activity a = initial.bounds[is];
    if (a == Activity::lower && p_.lb[is] > -kInfinity) try_add(i, 1);
    if (a == Activity::upper && p_.ub[is] < kInfinity) try_add(i, -1);
  }
  if (!use_rows_) return;
  const int nr = std::min(mg_, static_cast<int>(initial.rows.size()));
  for (int r = 0; r < nr; ++r) {
    const auto rs = static_cast<std::size_t>(r);
    if (rstate_[rs] != Activity::inactive) continue;
    const Activity a = initial.rows[rs];
    if (a == Activity::lower && p_.lA[rs] > -kInfinity) try_add(nn + r, 1);
    if (a == Activity::upper && p_.uA[rs] < kInfinity) try_add(nn + r, -1);
  }
}

/// Minimiser on the working set (as equalities) and its multipliers:
/// x = −𝒥₂𝒥₂ᵀg + 𝒥₁R⁻ᵀb_A, u = R⁻¹(R⁻ᵀb_A + 𝒥₁ᵀg).
template <int N>
void Core<N>::closed_form() noexcept {
  const int nn = n();
  const int l = ld();
  const int q = q_;
  const double* __restrict Jm = Jm_.data();
  const double* __restrict R = R_.data();
  const double* __restrict g = gcur_.data();
  const double* __restrict rhs = rhs_.data();
  double* __restrict w = tmp_.data();
  double* __restrict y = d_.data();
  double* __restrict x = x_.data();
  double* __restrict u = u_.data();
  for (int j = 0; j < nn; ++j) {
    const double* __restrict c = Jm + j * l;
    double s = 0.0;
    for (int i = 0; i < l; ++i)
      s += c[i] * g[i];
    w[j] = s;
  }
  for (int i = 0; i < q; ++i) {
    const double* __restrict ci = R + i * l;
    double s = rhs[i];
    for (int j = 0; j < i; ++j)
      s -= ci[j] * y[j];
    y[i] = s / ci[i];
  }
  for (int i = 0; i < l; ++i)
    x[i] = 0.0;
  for (int j = 0; j < nn; ++j) {
    const double* __restrict c = Jm + j * l;
    const double f = j < q ? y[j] : -w[j];
    for (int i = 0; i < l; ++i)
      x[i] += c[i] * f;
  }
  for (int i = q - 1; i >= 0; --i) {
    double s = y[i] + w[i];
    for (int j = i + 1; j < q; ++j)
      s -= R[j * l + i] * u[j];
    u[i] = s / R[i * l + i];
  }
}

template <int N>
int Core<N>::most_violated(int& sign) const noexcept {
  const int nn = n();
  const double tol = settings_.feasibility_tolerance;
  const double* __restrict x = x_.data();
  const double* __restrict lb = p_.lb.data();
  const double* __restrict ub = p_.ub.data();
  double best = 0.0;
  int k = -1;
  for (int i = 0; i < nn; ++i) {
    const auto is = static_cast<std::size_t>(i);
    if (bstate_[is] != Activity::inactive || skip_[is] == drops_ + 1) continue;
    const double lo = lb[i];
    const double hi = ub[i];
    const double vl = lo - x[i];
    const double vu = x[i] - hi;
    if (vl > best && vl > tol * (1.0 + std::abs(lo)) && lo > -kInfinity) {
      best = vl;
      k = i;
      sign = 1;
    }
    if (vu > best && vu > tol * (1.0 + std::abs(hi)) && hi < kInfinity) {
      best = vu;
      k = i;
      sign = -1;
    }
  }
  if (!use_rows_) return k;
  for (int r = 0; r < mg_; ++r) {
    const auto rs = static_cast<std::size_t>(r);
    if (rstate_[rs] != Activity::inactive ||
        skip_[static_cast<std::size_t>(nn + r)] == drops_ + 1) {
      continue;
    }
    const double* __restrict a = p_.A.data() + r * nn;
    double ax = 0.0;
    for (int i = 0; i < nn; ++i)
      ax += a[i] * x[i];
    const double nrm = row_norm_[rs];
    const double lo = p_.lA[rs];
    const double hi = p_.uA[rs];
    const double vl = lo - ax;
    const double vu = ax - hi;
    if (vl > tol * (nrm + std::abs(lo)) && lo > -kInfinity && vl > best * nrm) {
      best = vl / max2(nrm, 1e-300);
      k = nn + r;
      sign = 1;
    }
    if (vu > tol * (nrm + std::abs(hi)) && hi < kInfinity && vu > best * nrm) {
      best = vu / max2(nrm, 1e-300);
      k = nn + r;
      sign = -1;
    }
  }
  return k;
}

/// The fault for a constraint (k, sign) that is violated, dependent on the active set and cannot
/// be reached by dropping an active inequality: n = Σ r_j n_j (r from compute_z_r) is the
/// certificate. Bounds alone are always consistent, so when k is a bound the conflict involves an
/// active general row: the one contributing most to the certificate (|r_j|·‖a_j‖) is named —
/// "lb[i]" would point at the box when the row is what cannot be met inside it.
template <int N>
Fault Core<N>::conflict_fault(int k, int sign) const noexcept {
  const int nn = n();
  if (k >= nn) {
    return Fault{sign > 0 ? Field::lA : Field::uA, FaultReason::conflicting_constraint, k - nn, -1};
  }
  int best = -1;
  double weight = 0.0;
  for (int j = 0; j < q_; ++j) {
    const auto js = static_cast<std::size_t>(j);
    if (act_[js] < nn) continue;
    const double v = std::abs(r_[js]) * row_norm_[static_cast<std::size_t>(act_[js] - nn)];
    if (v > weight) {
      weight = v;
      best = j;
    }
  }
  if (best < 0) {
    return Fault{sign > 0 ? Field::lb : Field::ub, FaultReason::conflicting_constraint, k, -1};
  }
  const auto bs = static_cast<std::size_t>(best);
  const Field field = act_eq_[bs] ? Field::A : (act_sign_[bs] > 0 ? Field::lA : Field::uA);
  return Fault{field, FaultReason::conflicting_constraint, act_[bs] - nn, -1};
}

template <int N>
AddOutcome Core<N>::add_violated(int k, int sign) noexcept {
  const int nn = n();
  const double rhs = constraint_rhs(k, sign);
  const double scale = k < nn ? 1.0 : row_norm_[static_cast<std::size_t>(k - nn)];
  double uplus = 0.0;
  double* __restrict x = x_.data();
  double* __restrict u = u_.data();
  const double* __restrict z = z_.data();
  const double* __restrict r = r_.data();
  for (;;) {
    if (iterations_ >= max_iterations_) return AddOutcome::iteration_limit;
    compute_d(k, sign);
    double dn2 = 0.0;
    for (int j = 0; j < nn; ++j)
      dn2 += d_[static_cast<std::size_t>(j)] * d_[static_cast<std::size_t>(j)];
    const double dd2 = compute_z_r();
    const double s = constraint_value(k, sign) - rhs;
    // Dual step length: the first active inequality whose multiplier reaches zero.
    double t1 = std::numeric_limits<double>::infinity();
    int l = -1;
    for (int j = 0; j < q_; ++j) {
      if (act_eq_[static_cast<std::size_t>(j)] || !(r[j] > 0.0)) continue;
      const double t = u[j] / r[j];
      if (t < t1) {
        t1 = t;
        l = j;
      }
    }
    if (!(dd2 > kDependentRatio * dn2)) {
      // n is in the span of the active normals: only a dual step is possible.
      if (l < 0) {
        if (-s <= settings_.dependency_tolerance * (scale + std::abs(rhs))) {
          skip_[static_cast<std::size_t>(k)] = drops_ + 1;
          return AddOutcome::skipped;
        }
        fault_ = conflict_fault(k, sign);
        return AddOutcome::infeasible;
      }
      for (int j = 0; j < q_; ++j)
        u[j] -= t1 * r[j];
      uplus += t1;
      u[l] = 0.0;
      drop_from_factorization(l);
      ++iterations_;
      continue;
    }
    const double t2 = s < 0.0 ? -s / dd2 : 0.0;
    if (t2 <= t1) {
      for (int i = 0; i < ld(); ++i)
        x[i] += t2 * z[i];
      for (int j = 0; j < q_; ++j)
        u[j] -= t2 * r[j];
      uplus += t2;
      add_to_factorization(k, sign, false, rhs, uplus);
      if (k < nn)
        x[k] = sign > 0 ? p_.lb[static_cast<std::size_t>(k)] : p_.ub[static_cast<std::size_t>(k)];
      ++iterations_;
      return AddOutcome::added;
    }
    for (int i = 0; i < ld(); ++i)
      x[i] += t1 * z[i];
    for (int j = 0; j < q_; ++j)
      u[j] -= t1 * r[j];
    uplus += t1;
    u[l] = 0.0;
    drop_from_factorization(l);
    ++iterations_;
  }
}

}  // namespace baton::qp::detail
