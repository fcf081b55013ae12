#pragma once
// Step 4b: removes the constraint at position pos of the working set: R loses a column, Givens
// rotations restore its triangular form and are applied to 𝒥's columns.

#include <cmath>

#include "qp/core.hpp"

namespace baton::qp::detail {

template <int N>
void Core<N>::drop_from_factorization(int pos) noexcept {
  const int l = ld();
  const int q = q_;
  double* __restrict R = R_.data();
  double* __restrict Jm = Jm_.data();
  set_state(act_[static_cast<std::size_t>(pos)], Activity::inactive);
  // Shift the columns after pos one to the left (R becomes upper Hessenberg from pos on).
  for (int c = pos; c < q - 1; ++c) {
    const double* __restrict src = R + (c + 1) * l;
    double* __restrict dst = R + c * l;
    for (int i = 0; i <= c + 1; ++i)
      dst[i] = src[i];
    const auto cs = static_cast<std::size_t>(c);
    act_[cs] = act_[cs + 1];
    act_sign_[cs] = act_sign_[cs + 1];
    act_eq_[cs] = act_eq_[cs + 1];
    rhs_[cs] = rhs_[cs + 1];
    u_[cs] = u_[cs + 1];
  }
  // Zero the subdiagonal R[j+1, j], j = pos..q−2.
  for (int j = pos; j < q - 1; ++j) {
    const double a = R[j * l + j];
    const double b = R[j * l + j + 1];
    R[j * l + j + 1] = 0.0;
    if (b == 0.0) continue;
    const double h = std::sqrt(a * a + b * b);
    const double ih = 1.0 / h;
    const double c = a * ih;
    const double s = b * ih;
    R[j * l + j] = h;
    for (int k = j + 1; k < q - 1; ++k) {
      const double v0 = R[k * l + j];
      const double v1 = R[k * l + j + 1];
      R[k * l + j] = c * v0 + s * v1;
      R[k * l + j + 1] = c * v1 - s * v0;
    }
    double* __restrict c0 = Jm + j * l;
    double* __restrict c1 = Jm + (j + 1) * l;
    for (int i = 0; i < l; ++i) {
      const double v0 = c0[i];
      const double v1 = c1[i];
      c0[i] = c * v0 + s * v1;
      c1[i] = c * v1 - s * v0;
    }
  }
  q_ = q - 1;
  ++drops_;
}

}  // namespace baton::qp::detail
