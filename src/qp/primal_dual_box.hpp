#pragma once
// Step 0 (fast path, problems without equality rows): primal–dual active-set iterations on the
// bounds (Hintermüller–Ito–Kunisch). Guess which bounds are active (the warm-start working set,
// or the bounds the unconstrained minimiser violates), fix them, solve the reduced system
// H_FF x_F = −(g_F + H_FW x_W) by a Cholesky factorisation of the free block, compute the bound
// multipliers λ_W = (H x + g)_W, and update the guess (free variables outside their box become
// active, active bounds with a multiplier of the wrong sign become free). When the guess repeats,
// x satisfies the KKT conditions exactly: it is the solution. General inequality rows must all be
// satisfied at that point, else (and after a few iterations without convergence) the dual
// active-set method takes over from the last guess, so the fast path never costs correctness.

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "qp/core.hpp"
#include "qp/simd.hpp"

namespace baton::qp::detail {

template <int N>
bool Core<N>::solve_box(const WorkingSet* initial) noexcept {
  const int nn = n();
  const int l = ld();
  const double* __restrict H = H_.data();
  const double* __restrict g = g_.data();
  const double* __restrict lb = p_.lb.data();
  const double* __restrict ub = p_.ub.data();
  double* __restrict x = x_.data();
  Activity* __restrict st = bstate_.data();
  const double ptol = settings_.feasibility_tolerance;
  double gmax = 0.0;
  for (int i = 0; i < nn; ++i)
    gmax = max2(gmax, std::abs(g[i]));
  const double dtol = 1e-11 * (1.0 + gmax);

  // The first guess.
  bool any = false;
  // The whole factor is computed only when the unconstrained minimiser is needed.
  auto unconstrained = [&]() -> bool {
    if (!factored_) {
      if (!factorize(0.0)) return false;
      factored_ = true;
    }
    for (int i = 0; i < l; ++i)
      gcur_[static_cast<std::size_t>(i)] = g_[static_cast<std::size_t>(i)];
    solve_unconstrained();
    return true;
  };
  if (initial == nullptr) {
    if (!unconstrained()) return false;
    for (int i = 0; i < nn; ++i) {
      Activity a = Activity::inactive;
      if (lb[i] == ub[i]) {
        a = Activity::equal;
      } else if (x[i] < lb[i] - ptol * (1.0 + std::abs(lb[i]))) {
        a = Activity::lower;
      } else if (x[i] > ub[i] + ptol * (1.0 + std::abs(ub[i]))) {
        a = Activity::upper;
      }
      st[i] = a;
      any = any || a != Activity::inactive;
    }
  } else {
    const int nb = static_cast<int>(initial->bounds.size());
    for (int i = 0; i < nn; ++i) {
      const Activity w = i < nb ? initial->bounds[static_cast<std::size_t>(i)] : Activity::inactive;
      Activity a = Activity::inactive;
      if (lb[i] == ub[i]) {
        a = Activity::equal;
      } else if (w == Activity::lower && lb[i] > -kInfinity) {
        a = Activity::lower;
      } else if (w == Activity::upper && ub[i] < kInfinity) {
        a = Activity::upper;
      }
      st[i] = a;
      any = any || a != Activity::inactive;
    }
  }

  int* __restrict free_idx = act_.data();  // scratch: free variables, then the working set
  double* __restrict Lr = R_.data();       // scratch: reduced factor, nf × nf, stride nf
  double* __restrict c = tmp_.data();
  // Then the dual method takes over (Settings::max_iterations bounds both together).
  const int max_iterations = std::min(5 + nn / 3, max_iterations_);
  // n ≤ 8: H's columns in registers for every iteration, the fixed variables' multipliers in lam8.
  V8 hc[N > 0 && N <= 8 ? N : 1];
  double lam8[8] = {};
  if constexpr (N > 0 && N <= 8) {
#pragma GCC unroll 8
    for (int j = 0; j < N; ++j)
      load8(hc[j], H + j * 8);
  }
  // n ≤ 8 with at least kMinFreeInRegisters free variables: the system in registers
  // (solve_fixed8); with fewer, the gathered free block below is cheaper (measured on the limit
  // family, about 5 of 7 bounds active).
  constexpr int kMinFreeInRegisters = 4;
  bool registers = false;  // the last iterate came from solve_fixed8, its multipliers in lam8
  auto in_registers = [&] {
    registers = false;
    if constexpr (N > 0 && N <= 8) {
      int nfree = 0;
      for (int i = 0; i < nn; ++i)
        nfree += st[i] == Activity::inactive ? 1 : 0;
      registers = nfree >= kMinFreeInRegisters;
    }
    return registers;
  };
  // λ_i = (H x + g)_i of a fixed variable.
  auto multiplier = [&](int i) {
    if (registers) {
      return lam8[i];
    } else {
      const double* __restrict hi = H + i * l;  // column i = row i (symmetric)
      double lam = g[i];
      for (int k = 0; k < nn; ++k)
        lam += hi[k] * x[k];
      return lam;
    }
  };
  std::uint64_t sig_last = ~std::uint64_t{0};
  std::uint64_t sig_before_last = ~std::uint64_t{0};
  for (int it = 0; it < max_iterations; ++it) {
    if (!any) {
      // Nothing active: the (vectorised) unconstrained solve.
      registers = false;
      if ((it > 0 || initial != nullptr) && !unconstrained()) return false;
    } else if (in_registers()) {
      if (!solve_fixed8(hc, lam8)) return false;
    } else {
      // Fix the active variables, gather the free block.
      int nf = 0;
      for (int i = 0; i < nn; ++i) {
        if (st[i] == Activity::lower || st[i] == Activity::equal) {
          x[i] = lb[i];
        } else if (st[i] == Activity::upper) {
          x[i] = ub[i];
        } else {
          free_idx[nf++] = i;
        }
      }
      // c_F = −(g_F + H_FW x_W): −g_F − H_F· x + H_FF x_F with x_F = 0.
      for (int a = 0; a < nf; ++a)
        x[free_idx[a]] = 0.0;
      for (int a = 0; a < nf; ++a)
        c[a] = -g[free_idx[a]];
      for (int j = 0; j < nn; ++j) {
        if (st[j] == Activity::inactive) continue;
        const double xj = x[j];
        const double* __restrict hj = H + j * l;
        for (int a = 0; a < nf; ++a)
          c[a] -= hj[free_idx[a]] * xj;
      }
      // H_FF = L D Lᵀ (right-looking, column-major with stride nf, unscaled: column b holds
      // D_b L[·, b]), no square roots; ip holds 1 / D_b.
      double* __restrict ip = d_.data();
      for (int b = 0; b < nf; ++b) {
        const double* __restrict hb = H + free_idx[b] * l;
        double* __restrict cb = Lr + b * nf;
        for (int a = b; a < nf; ++a)
          cb[a] = hb[free_idx[a]];
      }
      for (int b = 0; b < nf; ++b) {
        const double* __restrict cb = Lr + b * nf;
        const double pivot = cb[b];
        if (!(pivot > 1e-10 * H[free_idx[b] * l + free_idx[b]])) return false;
        const double ib = 1.0 / pivot;
        ip[b] = ib;
        for (int k = b + 1; k < nf; ++k) {
          const double f = cb[k] * ib;
          double* __restrict ck = Lr + k * nf;
          for (int a = k; a < nf; ++a)
            ck[a] -= cb[a] * f;
        }
      }
      // L D Lᵀ x_F = c: forward (c ← D⁻¹L⁻¹c), then backward substitution, in c.
      for (int b = 0; b < nf; ++b) {
        const double* __restrict cb = Lr + b * nf;
        const double yb = c[b] * ip[b];
        c[b] = yb;
        for (int a = b + 1; a < nf; ++a)
          c[a] -= cb[a] * yb;
      }
      for (int b = nf - 1; b >= 0; --b) {
        const double* __restrict cb = Lr + b * nf;
        double s = 0.0;
        for (int a = b + 1; a < nf; ++a)
          s += cb[a] * c[a];
        c[b] -= s * ip[b];
      }
      for (int a = 0; a < nf; ++a)
        x[free_idx[a]] = c[a];
    }
    // Multipliers of the fixed variables and the next guess.
    bool changed = false;
    for (int i = 0; i < nn; ++i) {
      const Activity a = st[i];
      if (a == Activity::inactive) {
        if (x[i] < lb[i] - ptol * (1.0 + std::abs(lb[i]))) {
          st[i] = Activity::lower;
          changed = true;
        } else if (x[i] > ub[i] + ptol * (1.0 + std::abs(ub[i]))) {
          st[i] = Activity::upper;
          changed = true;
        }
        continue;
      }
      if (a == Activity::equal) continue;
      const double lam = multiplier(i);
      if ((a == Activity::lower && lam < -dtol) || (a == Activity::upper && lam > dtol)) {
        // Released. From a warm start in a narrow box the variable usually crosses it (the last
        // cycle's side became the wrong one): when the Newton step along it alone, −λ/H_ii, goes
        // past the opposite side, the guess is that side. (Cold guesses, from the unconstrained
        // minimiser, do better released: measured on the limit family.)
        const double step = -lam / H[i * l + i];
        const bool across = initial != nullptr &&
                            (a == Activity::lower ? ub[i] < kInfinity && lb[i] + step > ub[i]
                                                  : lb[i] > -kInfinity && ub[i] + step < lb[i]);
        st[i] = across ? (a == Activity::lower ? Activity::upper : Activity::lower)
                       : Activity::inactive;
        changed = true;
      }
    }
    if (changed) {
      // A guess seen two iterations ago means a 2-cycle: hand over to the dual method now.
      std::uint64_t sig = 0;
      any = false;
      for (int i = 0; i < nn; ++i) {
        any = any || st[i] != Activity::inactive;
        sig = sig * 4u + static_cast<std::uint64_t>(st[i]);
      }
      if (nn <= 32 && it > 0 && sig == sig_before_last) break;
      sig_before_last = sig_last;
      sig_last = sig;
      continue;
    }
    // Converged on the bounds; the general rows must hold too.
    for (int r = 0; r < mg_; ++r) {
      const double* __restrict ar = p_.A.data() + r * nn;
      double ax = 0.0;
      for (int i = 0; i < nn; ++i)
        ax += ar[i] * x[i];
      const auto rs = static_cast<std::size_t>(r);
      const double nrm = row_norm_[rs];
      if (ax < p_.lA[rs] - ptol * (nrm + std::abs(p_.lA[rs])) ||
          ax > p_.uA[rs] + ptol * (nrm + std::abs(p_.uA[rs]))) {
        return false;
      }
    }
    // Solution: record the working set and multipliers for fill_result.
    q_ = 0;
    for (int i = 0; i < nn; ++i) {
      const Activity a = st[i];
      if (a == Activity::inactive) continue;
      const double lam = multiplier(i);
      const auto qs = static_cast<std::size_t>(q_);
      act_[qs] = i;
      act_sign_[qs] = static_cast<signed char>(a == Activity::upper ? -1 : 1);
      act_eq_[qs] = a == Activity::equal ? 1 : 0;
      u_[qs] = a == Activity::upper ? -lam : lam;
      if (a != Activity::equal && u_[qs] < 0.0) u_[qs] = 0.0;
      ++q_;
    }
    for (int r = 0; r < mg_; ++r)
      rstate_[static_cast<std::size_t>(r)] = Activity::inactive;
    iterations_ += it;
    return true;
  }
  iterations_ += max_iterations;
  return false;
}

// n ≤ 8: the box fast path's system with the variables of bstate_ fixed at their bounds, in
// registers: H̃ x = r, where H̃ is H with the fixed rows and columns replaced by the identity, r_F =
// −(g_F + H_FW x_W) and r_W = x_W (so x_W comes out exactly), factorised as L D Lᵀ (no square
// roots) and solved; then the fixed variables' multipliers λ = H x + g into lam. False when a
// pivot of the free block is below 1e-10 of its diagonal entry (H_FF not safely definite).
template <int N>
bool Core<N>::solve_fixed8(const V8* hc, double* lam) noexcept {
  if constexpr (N > 0 && N <= 8) {
    constexpr int K = N;
    const Activity* __restrict st = bstate_.data();
    const double* __restrict lb = p_.lb.data();
    const double* __restrict ub = p_.ub.data();
    const double* __restrict H = H_.data();
    double fm[8] = {};  // 1: free
    double xw[8] = {};  // the fixed variables' values, 0 where free
    for (int i = 0; i < K; ++i) {
      const Activity a = st[i];
      if (a == Activity::inactive) {
        fm[i] = 1.0;
      } else {
        xw[i] = a == Activity::upper ? ub[i] : lb[i];
      }
    }
    V8 free, fixed_x, gv;
    load8(free, fm);
    load8(fixed_x, xw);
    load8(gv, g_.data());
    V8 r = -gv;
#pragma GCC unroll 8
    for (int j = 0; j < K; ++j)
      r -= hc[j] * xw[j];
    r = r * free + fixed_x;
    V8 c[K];
#pragma GCC unroll 8
    for (int j = 0; j < K; ++j) {
      c[j] = hc[j] * free * fm[j];
      c[j][j] += 1.0 - fm[j];
    }
    // L D Lᵀ, right-looking on unscaled columns (column j holds D_j L[·, j]); ip = 1 / D.
    // A fixed column is e_j and eliminates nothing: skipped, so the chain of divisions is as
    // long as the free block.
    double ip[8] = {1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0};
#pragma GCC unroll 8
    for (int j = 0; j < K; ++j) {
      if (fm[j] == 0.0) continue;
      const double pivot = c[j][j];
      if (!(pivot > 1e-10 * H[j * 8 + j])) return false;
      const double ib = 1.0 / pivot;
      ip[j] = ib;
#pragma GCC unroll 8
      for (int k = j + 1; k < K; ++k)
        c[k] -= c[j] * (c[j][k] * ib);
#pragma GCC unroll 8
      for (int i = 0; i < j; ++i)
        c[j][i] = 0.0;
    }
    // y = D⁻¹ L⁻¹ r, then Lᵀ x = y column by column (L[k, i] = c_i[k] / D_i).
    V8 y = r;
#pragma GCC unroll 8
    for (int j = 0; j < K; ++j) {
      const double zj = y[j] * ip[j];
      y -= c[j] * zj;
      y[j] = zj;
    }
    double cs[K * 8];
#pragma GCC unroll 8
    for (int j = 0; j < K; ++j)
      store8(cs + j * 8, c[j] * ip[j]);
    double* __restrict x = x_.data();
    store8(x, y);
#pragma GCC unroll 8
    for (int k = K - 1; k > 0; --k) {
      const double xk = x[k];
#pragma GCC unroll 8
      for (int i = 0; i < k; ++i)
        x[i] -= cs[i * 8 + k] * xk;
    }
    V8 xv, lv = gv;
    load8(xv, x);
#pragma GCC unroll 8
    for (int k = 0; k < K; ++k)
      lv += hc[k] * xv[k];
    store8(lam, lv);
    return true;
  } else {
    (void)hc;
    (void)lam;
    return false;
  }
}

}  // namespace baton::qp::detail
