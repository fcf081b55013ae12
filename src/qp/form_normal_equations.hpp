#pragma once
// Step 2: H = μ·diag(wq) + Σ_r w_r j_r j_rᵀ and g = −Σ_r w_r b_r j_r from the caller's J, b, w.

#include "qp/core.hpp"
#include "qp/simd.hpp"

namespace baton::qp::detail {

template <int N>
void Core<N>::form_normal_equations(const ProblemView& p) noexcept {
  const int nn = n();
  const int l = ld();
  double* __restrict H = H_.data();
  double* __restrict g = g_.data();
  const double* __restrict J = p.J.data();
  const double* __restrict b = p.b.data();
  const double* __restrict w = p.w.data();
  const double* __restrict wq = p.wq.data();
  if constexpr (N > 0 && N <= 8) {
    // Columns of H as 8-wide registers: per soft row, one broadcast-FMA per column.
    V8 h[N];
    for (int k = 0; k < N; ++k)
      h[k] = V8{};
    V8 gv = {};
    // Row r read as 8 doubles: J[r, 0..N) and the next row's first entries, masked off (the
    // data is finite: validated). The last row is read ending at its last entry and shifted.
    V8 keep = {};
    for (int i = 0; i < N; ++i)
      keep[i] = 1.0;
    const int shift = 8 - N;
    for (int r = 0; r < p.m; ++r) {
      V8 jv;
      if (r + 1 < p.m || N == 8) {
        load8(jv, J + r * N);
      } else if (r * N + N >= 8) {
        V8 tail;
        load8(tail, J + r * N + N - 8);
        for (int i = 0; i < N; ++i)
          jv[i] = tail[i + shift];
      } else {
        double jp[8] = {};
        for (int i = 0; i < N; ++i)
          jp[i] = J[r * N + i];
        load8(jv, jp);
      }
      jv *= keep;
      const double wr = w[r];
      const V8 t = jv * wr;
      gv -= t * b[r];
#pragma GCC unroll 8
      for (int k = 0; k < N; ++k)
        h[k] += t * jv[k];
    }
#pragma GCC unroll 8
    for (int k = 0; k < N; ++k) {
      h[k][k] += p.mu * wq[k];
      store8(H + k * 8, h[k]);
    }
    store8(g, gv);
  } else {
    for (int i = 0; i < l * nn; ++i)
      H[i] = 0.0;
    for (int i = 0; i < l; ++i)
      g[i] = 0.0;
    for (int i = 0; i < nn; ++i)
      H[i * l + i] = p.mu * wq[i];
    // Rank-1 updates, one soft row at a time; the inner loop runs down a contiguous column.
    for (int r = 0; r < p.m; ++r) {
      const double* __restrict jr = J + r * nn;
      const double wr = w[r];
      const double wb = wr * b[r];
      for (int k = 0; k < nn; ++k) {
        const double t = wr * jr[k];
        g[k] -= wb * jr[k];
        double* __restrict col = H + k * l;
        for (int i = 0; i < nn; ++i)
          col[i] += t * jr[i];
      }
    }
  }
}

}  // namespace baton::qp::detail
