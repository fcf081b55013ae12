#pragma once
// Step 6: the result — objective from the residuals, soft-row slacks, violations, signed
// multipliers and the working set.

#include <cmath>

#include "qp/core.hpp"

namespace baton::qp::detail {

template <int N>
void Core<N>::fill_result(SolveStatus status, Result& out) noexcept {
  const int nn = n();
  const int m = p_.m;
  const double* __restrict x = x_.data();
  out.status = status;
  out.fault = fault_;
  out.iterations = iterations_;
  out.regularized = shift_ > 0.0;
  for (int i = 0; i < nn; ++i)
    out.x[static_cast<std::size_t>(i)] = x[i];
  // Soft rows: ε = J x − b, objective ½ Σ w ε² + ½ μ Σ wq x².
  double f_soft = 0.0;
  for (int r = 0; r < m; ++r) {
    const double* __restrict jr = p_.J.data() + r * nn;
    double e = -p_.b[static_cast<std::size_t>(r)];
    for (int i = 0; i < nn; ++i)
      e += jr[i] * x[i];
    out.soft_residual[static_cast<std::size_t>(r)] = e;
    f_soft += p_.w[static_cast<std::size_t>(r)] * e * e;
  }
  double f_reg = 0.0;
  for (int i = 0; i < nn; ++i)
    f_reg += p_.wq[static_cast<std::size_t>(i)] * x[i] * x[i];
  // Elastic rows: the slack s = E x − clamp(E x, lE, uE) of the slack formulation.
  double f_elastic = 0.0;
  for (int k = 0; k < me_; ++k) {
    const auto ks = static_cast<std::size_t>(k);
    const double* __restrict e = p_.E.data() + k * nn;
    double v = 0.0;
    for (int i = 0; i < nn; ++i)
      v += e[i] * x[i];
    double s = 0.0;
    if (p_.lE[ks] > -kInfinity && v < p_.lE[ks]) s = v - p_.lE[ks];
    if (p_.uE[ks] < kInfinity && v > p_.uE[ks]) s = v - p_.uE[ks];
    out.elastic_value[ks] = v;
    out.elastic_slack[ks] = s;
    out.elastic_multiplier[ks] = -p_.wE[ks] * s;
    out.working_set.elastic[ks] = estate_[ks];
    f_elastic += p_.wE[ks] * s * s;
  }
  out.elastic_passes = passes_;
  out.objective = 0.5 * f_soft + 0.5 * p_.mu * f_reg + 0.5 * f_elastic;
  // Bounds.
  double max_violation = 0.0;
  for (int i = 0; i < nn; ++i) {
    const auto is = static_cast<std::size_t>(i);
    const double v = max2(0.0, max2(p_.lb[is] - x[i], x[i] - p_.ub[is]));
    out.bound_violation[is] = v;
    out.bound_multiplier[is] = 0.0;
    out.working_set.bounds[is] = bstate_[is];
    max_violation = max2(max_violation, v);
  }
  // General rows.
  for (int r = 0; r < mg_; ++r) {
    const auto rs = static_cast<std::size_t>(r);
    const double* __restrict a = p_.A.data() + r * nn;
    double ax = 0.0;
    for (int i = 0; i < nn; ++i)
      ax += a[i] * x[i];
    const double v = max2(0.0, max2(p_.lA[rs] - ax, ax - p_.uA[rs]));
    out.row_value[rs] = ax;
    out.row_violation[rs] = v;
    out.row_multiplier[rs] = 0.0;
    out.working_set.rows[rs] = use_rows_ ? rstate_[rs] : Activity::inactive;
    max_violation = max2(max_violation, v);
  }
  out.max_violation = max_violation;
  // Multipliers: H x + g = Σ_j u_j sign_j n_j.
  for (int j = 0; j < q_; ++j) {
    const auto js = static_cast<std::size_t>(j);
    const int k = act_[js];
    const double v = static_cast<double>(act_sign_[js]) * u_[js];
    if (k < nn) {
      out.bound_multiplier[static_cast<std::size_t>(k)] += v;
    } else {
      out.row_multiplier[static_cast<std::size_t>(k - nn)] += v;
    }
  }
}

}  // namespace baton::qp::detail
