#pragma once
// Step 4a: a constraint's normal n in the factorisation's coordinates, d = 𝒥ᵀn, the primal and
// dual directions z = 𝒥₂d₂, r = R⁻¹d₁, and the Givens update that appends n to the working set.

#include <cmath>

#include "qp/core.hpp"

namespace baton::qp::detail {

// Constraint k with side sign reads sign·(nᵀx) ≥ rhs: bound k < n has normal e_k, row k − n has
// normal a_{k−n}; sign +1 is the lower side (rhs = lo), −1 the upper side (rhs = −hi).
template <int N>
double Core<N>::constraint_value(int k, int sign) const noexcept {
  const int nn = n();
  double v;
  if (k < nn) {
    v = x_[static_cast<std::size_t>(k)];
  } else {
    const double* __restrict a = p_.A.data() + (k - nn) * nn;
    const double* __restrict x = x_.data();
    v = 0.0;
    for (int i = 0; i < nn; ++i)
      v += a[i] * x[i];
  }
  return sign > 0 ? v : -v;
}

template <int N>
double Core<N>::constraint_rhs(int k, int sign) const noexcept {
  const int nn = n();
  if (k < nn) {
    const auto i = static_cast<std::size_t>(k);
    return sign > 0 ? p_.lb[i] : -p_.ub[i];
  }
  const auto r = static_cast<std::size_t>(k - nn);
  return sign > 0 ? p_.lA[r] : -p_.uA[r];
}

template <int N>
void Core<N>::compute_d(int k, int sign) noexcept {
  const int nn = n();
  const int l = ld();
  const double* __restrict Jm = Jm_.data();
  double* __restrict d = d_.data();
  const double s = static_cast<double>(sign);
  if (k < nn) {
    // n = ±e_k: d_j = ±𝒥[k, j].
    for (int j = 0; j < nn; ++j)
      d[j] = s * Jm[j * l + k];
  } else {
    const double* __restrict a = p_.A.data() + (k - nn) * nn;
    for (int j = 0; j < nn; ++j) {
      const double* __restrict c = Jm + j * l;
      double t = 0.0;
      for (int i = 0; i < nn; ++i)
        t += c[i] * a[i];
      d[j] = s * t;
    }
  }
}

/// z = 𝒥₂ d₂ and r = R⁻¹ d₁; returns ‖d₂‖² (= zᵀn).
template <int N>
double Core<N>::compute_z_r() noexcept {
  const int nn = n();
  const int l = ld();
  const int q = q_;
  const double* __restrict Jm = Jm_.data();
  const double* __restrict R = R_.data();
  const double* __restrict d = d_.data();
  double* __restrict z = z_.data();
  double* __restrict r = r_.data();
  for (int i = 0; i < l; ++i)
    z[i] = 0.0;
  double dd2 = 0.0;
  for (int j = q; j < nn; ++j) {
    const double dj = d[j];
    dd2 += dj * dj;
    const double* __restrict c = Jm + j * l;
    for (int i = 0; i < l; ++i)
      z[i] += c[i] * dj;
  }
  // Back substitution with the upper-triangular R (column-major, leading dimension n).
  for (int i = q - 1; i >= 0; --i) {
    double s = d[i];
    for (int j = i + 1; j < q; ++j)
      s -= R[j * l + i] * r[j];
    r[i] = s / R[i * l + i];
  }
  return dd2;
}

/// Appends constraint (k, sign) to the working set. Requires d = 𝒥ᵀn computed for the current 𝒥.
/// One Householder reflection P (Pd₂ = ±‖d₂‖e₁) zeroes d[q+1..n) into d[q] and is applied to 𝒥₂'s
/// columns (𝒥₂ ← 𝒥₂P; column q negated too when that makes d[q] = ‖d₂‖ > 0); R gains column
/// d[0..q]. One square root and one division, where a chain of Givens rotations had one of each
/// per entry, each waiting for the last.
template <int N>
void Core<N>::add_to_factorization(int k, int sign, bool equality, double rhs, double u) noexcept {
  const int nn = n();
  const int l = ld();
  const int q = q_;
  double* __restrict Jm = Jm_.data();
  double* __restrict d = d_.data();
  double sigma = 0.0;
  for (int j = q + 1; j < nn; ++j)
    sigma += d[j] * d[j];
  if (sigma > 0.0) {
    const double dq = d[q];
    const double norm = std::sqrt(dq * dq + sigma);
    const double alpha = dq > 0.0 ? -norm : norm;  // v₀ = d_q − α without cancellation
    const double v0 = dq - alpha;
    const double tau = 2.0 / (v0 * v0 + sigma);
    // w = 𝒥₂ v, then 𝒥₂[:, j] −= τ v_j w.
    double* __restrict w = hw_.data();
    double* __restrict cq = Jm + q * l;
    for (int i = 0; i < l; ++i)
      w[i] = cq[i] * v0;
    for (int j = q + 1; j < nn; ++j) {
      const double vj = d[j];
      const double* __restrict cj = Jm + j * l;
      for (int i = 0; i < l; ++i)
        w[i] += cj[i] * vj;
    }
    // Column q gets the flip when α < 0: −(c_q − τ v₀ w).
    const double f = alpha < 0.0 ? -1.0 : 1.0;
    const double tq = tau * v0;
    for (int i = 0; i < l; ++i)
      cq[i] = f * (cq[i] - tq * w[i]);
    for (int j = q + 1; j < nn; ++j) {
      const double tj = tau * d[j];
      double* __restrict cj = Jm + j * l;
      for (int i = 0; i < l; ++i)
        cj[i] -= tj * w[i];
      d[j] = 0.0;
    }
    d[q] = norm;
  }
  double* __restrict Rq = R_.data() + q * ld();
  for (int i = 0; i <= q; ++i)
    Rq[i] = d[i];
  const auto qs = static_cast<std::size_t>(q);
  act_[qs] = k;
  act_sign_[qs] = static_cast<signed char>(sign);
  act_eq_[qs] = equality ? 1 : 0;
  rhs_[qs] = rhs;
  u_[qs] = u;
  q_ = q + 1;
  set_state(k, equality ? Activity::equal : (sign > 0 ? Activity::lower : Activity::upper));
}

template <int N>
void Core<N>::set_state(int k, Activity a) noexcept {
  const int nn = n();
  if (k < nn) {
    bstate_[static_cast<std::size_t>(k)] = a;
  } else {
    rstate_[static_cast<std::size_t>(k - nn)] = a;
  }
}

}  // namespace baton::qp::detail
