#pragma once
// Step 3: Cholesky H + δI = L Lᵀ, the unconstrained minimiser −H⁻¹g, and the inverse factor
// 𝒥 = L⁻ᵀ (upper triangular) that the working-set updates start from. Loops run over whole
// padded columns (fixed trip count for Core<7>) and use the reciprocal pivots, no divisions.

#include <cmath>

#include "qp/core.hpp"
#include "qp/simd.hpp"

namespace baton::qp::detail {

template <int N>
bool Core<N>::factorize(double shift) noexcept {
  const int nn = n();
  const int l = ld();
  const double* __restrict H = H_.data();
  double* __restrict L = L_.data();
  double* __restrict inv = inv_diag_.data();
  double max_diag = 0.0;
  for (int i = 0; i < nn; ++i)
    max_diag = max2(max_diag, H[i * l + i]);
  // A pivot below this (relative to the largest diagonal entry) is round-off: H is singular.
  const double pivot_floor = 1e-10 * max2(max_diag, 1e-300);
  if constexpr (N > 0 && N <= 8) {
    // The whole factor in N registers (the loops unrolled, so that no column goes to memory).
    V8 c[N];
#pragma GCC unroll 8
    for (int j = 0; j < N; ++j) {
      load8(c[j], H + j * 8);
      c[j][j] += shift;
    }
    // The later columns are updated with the unscaled column and 1/pivot, so that only a
    // division (not the square root) is on the dependency chain from one pivot to the next.
#pragma GCC unroll 8
    for (int j = 0; j < N; ++j) {
      const double pivot = c[j][j];
      if (!(pivot > pivot_floor)) return false;
      const double ip = 1.0 / pivot;
#pragma GCC unroll 8
      for (int k = j + 1; k < N; ++k)
        c[k] -= c[j] * (c[j][k] * ip);
      const double id = std::sqrt(ip);
      inv[j] = id;
      c[j] *= id;
    }
#pragma GCC unroll 8
    for (int j = 0; j < N; ++j) {
#pragma GCC unroll 8
      for (int i = 0; i < j; ++i)
        c[j][i] = 0.0;
      store8(L + j * 8, c[j]);
    }
    return true;
  }
  for (int i = 0; i < l * nn; ++i)
    L[i] = H[i];
  for (int i = 0; i < nn; ++i)
    L[i * l + i] += shift;
  // Right-looking: scale column j, subtract its outer product from the later columns. Entries
  // above the diagonal are scratch (whole-column operations) and are zeroed at the end.
  for (int j = 0; j < nn; ++j) {
    double* __restrict cj = L + j * l;
    const double pivot = cj[j];
    if (!(pivot > pivot_floor)) return false;
    // sqrt and division issued independently: 1/√p = √p · (1/p).
    const double id = std::sqrt(pivot) * (1.0 / pivot);
    inv[j] = id;
    for (int i = 0; i < l; ++i)
      cj[i] *= id;
    for (int k = j + 1; k < nn; ++k) {
      const double ljk = cj[k];
      double* __restrict ck = L + k * l;
      for (int i = 0; i < l; ++i)
        ck[i] -= cj[i] * ljk;
    }
  }
  for (int j = 1; j < nn; ++j) {
    for (int i = 0; i < j; ++i)
      L[j * l + i] = 0.0;
  }
  return true;
}

/// x = −(L Lᵀ)⁻¹ g (current gradient gcur_), by two triangular solves.
template <int N>
void Core<N>::solve_unconstrained() noexcept {
  const int nn = n();
  const int l = ld();
  const double* __restrict L = L_.data();
  const double* __restrict inv = inv_diag_.data();
  const double* __restrict g = gcur_.data();
  double* __restrict y = tmp_.data();
  double* __restrict x = x_.data();
  if constexpr (N > 0 && N <= 8) {
    V8 yv;
    load8(yv, g);
    yv = -yv;
#pragma GCC unroll 8
    for (int k = 0; k < N; ++k) {
      const double yk = yv[k] * inv[k];
      V8 lk;
      load8(lk, L + k * 8);
      yv -= lk * yk;
      yv[k] = yk;
    }
    // Lᵀ x = y, column-oriented on Lᵀ: row k of L, read as scalars.
    double yy[8];
    store8(yy, yv);
    for (int k = N - 1; k >= 0; --k) {
      const double xk = yy[k] * inv[k];
      x[k] = xk;
      for (int i = 0; i < k; ++i)
        yy[i] -= L[i * 8 + k] * xk;
    }
    for (int i = N; i < 8; ++i)
      x[i] = 0.0;
    (void)y;
    return;
  }
  // L y = −g, column-oriented.
  for (int i = 0; i < l; ++i)
    y[i] = -g[i];
  for (int k = 0; k < nn; ++k) {
    const double yk = y[k] * inv[k];
    const double* __restrict ck = L + k * l;
    for (int i = 0; i < l; ++i)
      y[i] -= ck[i] * yk;
    y[k] = yk;
  }
  // Lᵀ x = y, dot products down the columns of L (zero above the diagonal).
  for (int i = 0; i < l; ++i)
    x[i] = 0.0;
  for (int i = nn - 1; i >= 0; --i) {
    const double* __restrict ci = L + i * l;
    double s = 0.0;
    for (int k = 0; k < l; ++k)
      s += ci[k] * x[k];
    x[i] = (y[i] - s) * inv[i];
  }
}

/// 𝒥 = L⁻ᵀ (Q = I), empty working set: column j of M = L⁻¹ by forward substitution, stored
/// as row j of 𝒥.
template <int N>
void Core<N>::reset_factorization() noexcept {
  const int nn = n();
  const int l = ld();
  const double* __restrict L = L_.data();
  const double* __restrict inv = inv_diag_.data();
  double* __restrict Jm = Jm_.data();
  double* __restrict y = z_.data();
  if constexpr (N > 0 && N <= 8) {
    // Rows of M = L⁻¹ in registers, M[k, ·] = (e_k − Σ_{i<k} L[k, i] M[i, ·]) / L[k, k]: row k
    // of M is column k of 𝒥, stored whole; no lane is extracted.
    V8 m[N];
#pragma GCC unroll 8
    for (int k = 0; k < N; ++k) {
      V8 acc = {};
      acc[k] = 1.0;
#pragma GCC unroll 8
      for (int i = 0; i < k; ++i)
        acc -= m[i] * L[i * 8 + k];
      m[k] = acc * inv[k];
      store8(Jm + k * 8, m[k]);
    }
    (void)y;
    q_ = 0;
    return;
  }
  for (int i = 0; i < l * nn; ++i)
    Jm[i] = 0.0;
  for (int j = 0; j < nn; ++j) {
    for (int i = 0; i < l; ++i)
      y[i] = 0.0;
    y[j] = 1.0;
    for (int k = j; k < nn; ++k) {
      const double yk = y[k] * inv[k];
      const double* __restrict ck = L + k * l;
      for (int i = 0; i < l; ++i)
        y[i] -= ck[i] * yk;
      y[k] = yk;
      Jm[k * l + j] = yk;  // 𝒥[j, k] = M[k, j]
    }
  }
  q_ = 0;
}

}  // namespace baton::qp::detail
