// Step 1: validation. One vectorisable pass per array (v·0 is NaN iff v is NaN or ±Inf); the
// slow scan that names the entry at fault runs only when that pass fails.

#include "qp/check_input.hpp"

#include <cmath>
#include <cstddef>

namespace baton::qp::detail {
namespace {

bool all_finite(const double* v, std::size_t count) noexcept {
  double acc = 0.0;
  for (std::size_t i = 0; i < count; ++i)
    acc += v[i] * 0.0;
  return acc == 0.0;
}

/// Index of the first non-finite entry (count if none).
std::size_t first_non_finite(const double* v, std::size_t count) noexcept {
  for (std::size_t i = 0; i < count; ++i) {
    if (!std::isfinite(v[i])) return i;
  }
  return count;
}

Status fail(Fault& fault, Field field, Reason reason, int row, int column = -1) noexcept {
  fault = Fault{field, reason, row, column};
  return Status::invalid_input;
}

/// Checks a row-major rows × cols array for finiteness; fills fault with row/column if not.
bool check_finite(const double* v, int rows, int cols, Field field, Fault& fault) noexcept {
  const auto count = static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols);
  if (all_finite(v, count)) return true;
  const std::size_t k = first_non_finite(v, count);
  if (cols == 1) {
    fault = Fault{field, Reason::not_finite, static_cast<int>(k), -1};
  } else {
    fault = Fault{field, Reason::not_finite, static_cast<int>(k / static_cast<std::size_t>(cols)),
                  static_cast<int>(k % static_cast<std::size_t>(cols))};
  }
  return false;
}

}  // namespace

Status check_input(const ProblemView& p, const Dimensions& dims, Fault& fault) noexcept {
  fault = Fault{};
  const int n = p.n;
  const int m = p.m;
  const int mg = p.ne + p.ni;
  const auto size_n = static_cast<std::size_t>(n);
  if (n != dims.n || m < 0 || m > dims.m_soft_max || p.ne < 0 || p.ni < 0 ||
      mg > dims.m_general_max) {
    return fail(fault, Field::dimensions, Reason::bad_dimensions, -1);
  }
  const auto mn = static_cast<std::size_t>(m) * size_n;
  const auto mgn = static_cast<std::size_t>(mg) * size_n;
  if (p.J.size() < mn) return fail(fault, Field::J, Reason::bad_dimensions, -1);
  if (p.b.size() < static_cast<std::size_t>(m))
    return fail(fault, Field::b, Reason::bad_dimensions, -1);
  if (p.w.size() < static_cast<std::size_t>(m))
    return fail(fault, Field::w, Reason::bad_dimensions, -1);
  if (p.wq.size() < size_n) return fail(fault, Field::wq, Reason::bad_dimensions, -1);
  if (p.lb.size() < size_n) return fail(fault, Field::lb, Reason::bad_dimensions, -1);
  if (p.ub.size() < size_n) return fail(fault, Field::ub, Reason::bad_dimensions, -1);
  if (mg > 0) {
    if (p.A.size() < mgn) return fail(fault, Field::A, Reason::bad_dimensions, -1);
    if (p.lA.size() < static_cast<std::size_t>(mg))
      return fail(fault, Field::lA, Reason::bad_dimensions, -1);
    if (p.uA.size() < static_cast<std::size_t>(mg))
      return fail(fault, Field::uA, Reason::bad_dimensions, -1);
  }

  // Finite numbers everywhere.
  if (!check_finite(p.J.data(), m, n, Field::J, fault)) return Status::invalid_input;
  if (!check_finite(p.b.data(), m, 1, Field::b, fault)) return Status::invalid_input;
  if (!check_finite(p.w.data(), m, 1, Field::w, fault)) return Status::invalid_input;
  if (!check_finite(p.wq.data(), n, 1, Field::wq, fault)) return Status::invalid_input;
  if (!std::isfinite(p.mu)) return fail(fault, Field::mu, Reason::not_finite, -1);
  if (!check_finite(p.lb.data(), n, 1, Field::lb, fault)) return Status::invalid_input;
  if (!check_finite(p.ub.data(), n, 1, Field::ub, fault)) return Status::invalid_input;
  if (mg > 0) {
    if (!check_finite(p.A.data(), mg, n, Field::A, fault)) return Status::invalid_input;
    if (!check_finite(p.lA.data(), mg, 1, Field::lA, fault)) return Status::invalid_input;
    if (!check_finite(p.uA.data(), mg, 1, Field::uA, fault)) return Status::invalid_input;
  }

  // Signs of the weights.
  if (p.mu < 0.0) return fail(fault, Field::mu, Reason::negative_weight, -1);
  for (int r = 0; r < m; ++r) {
    if (p.w[static_cast<std::size_t>(r)] < 0.0)
      return fail(fault, Field::w, Reason::negative_weight, r);
  }
  for (int i = 0; i < n; ++i) {
    if (p.wq[static_cast<std::size_t>(i)] < 0.0) {
      return fail(fault, Field::wq, Reason::negative_weight, i);
    }
  }

  // Ordered bounds and sides; equalities really equal.
  for (int i = 0; i < n; ++i) {
    if (p.lb[static_cast<std::size_t>(i)] > p.ub[static_cast<std::size_t>(i)]) {
      return fail(fault, Field::lb, Reason::inverted_bounds, i);
    }
  }
  for (int r = 0; r < mg; ++r) {
    const double lo = p.lA[static_cast<std::size_t>(r)];
    const double hi = p.uA[static_cast<std::size_t>(r)];
    if (r < p.ne) {
      if (lo != hi || !(std::abs(lo) < kInfinity)) {
        return fail(fault, Field::lA, Reason::equality_not_equal, r);
      }
    } else if (lo > hi) {
      return fail(fault, Field::lA, Reason::inverted_bounds, r);
    }
  }
  return Status::optimal;
}

}  // namespace baton::qp::detail
