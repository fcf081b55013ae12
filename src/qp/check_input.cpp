// Step 1: validation. A few branch-free passes check everything (!(|v| ≤ limit) catches NaN, ±Inf
// and magnitudes beyond kMaxMagnitude); the scan that names the entry at fault runs only when
// they fail.

#include "qp/check_input.hpp"

#include <cmath>
#include <cstddef>
#include <limits>

namespace baton::qp::detail {
namespace {

/// Whether every |v[i]| ≤ limit (false for NaN and ±Inf): one vectorisable pass.
bool all_within(const double* v, std::size_t count, double limit) noexcept {
  int bad = 0;
  for (std::size_t i = 0; i < count; ++i)
    bad |= static_cast<int>(!(std::abs(v[i]) <= limit));
  return bad == 0;
}

/// The whole check in a few branch-free passes (the common case: valid data). Inequalities are
/// written so that NaN fails them.
bool all_valid(const ProblemView& p) noexcept {
  const auto n = static_cast<std::size_t>(p.n);
  const auto m = static_cast<std::size_t>(p.m);
  const auto ne = static_cast<std::size_t>(p.ne);
  const auto mg = static_cast<std::size_t>(p.ne + p.ni);
  constexpr double kAnyFinite = std::numeric_limits<double>::max();
  if (!all_within(p.J.data(), m * n, kMaxMagnitude)) return false;
  if (!all_within(p.b.data(), m, kMaxMagnitude)) return false;
  if (!(p.mu >= 0.0 && p.mu <= kMaxMagnitude)) return false;
  int bad = 0;
  for (std::size_t r = 0; r < m; ++r)
    bad |= static_cast<int>(!(p.w[r] >= 0.0 && p.w[r] <= kMaxMagnitude));
  for (std::size_t i = 0; i < n; ++i) {
    bad |= static_cast<int>(!(p.wq[i] >= 0.0 && p.wq[i] <= kMaxMagnitude));
    bad |=
        static_cast<int>(!(p.lb[i] <= kAnyFinite && p.lb[i] <= p.ub[i] && p.ub[i] >= -kAnyFinite));
  }
  if (mg > 0) {
    if (!all_within(p.A.data(), mg * n, kMaxMagnitude)) return false;
    for (std::size_t r = 0; r < mg; ++r) {
      bad |= static_cast<int>(
          !(p.lA[r] <= kAnyFinite && p.lA[r] <= p.uA[r] && p.uA[r] >= -kAnyFinite));
    }
    for (std::size_t r = 0; r < ne; ++r)
      bad |= static_cast<int>(!(p.lA[r] == p.uA[r] && std::abs(p.lA[r]) < kInfinity));
  }
  const auto me = static_cast<std::size_t>(p.me);
  if (me > 0) {
    if (!all_within(p.E.data(), me * n, kMaxMagnitude)) return false;
    for (std::size_t r = 0; r < me; ++r) {
      bad |= static_cast<int>(
          !(p.lE[r] <= kAnyFinite && p.lE[r] <= p.uE[r] && p.uE[r] >= -kAnyFinite));
      bad |= static_cast<int>(!(p.wE[r] >= 0.0 && p.wE[r] <= kMaxMagnitude));
    }
  }
  return bad == 0;
}

SolveStatus fail(Fault& fault, Field field, FaultReason reason, int row, int column = -1) noexcept {
  fault = Fault{field, reason, row, column};
  return SolveStatus::invalid_input;
}

/// Checks a row-major rows × cols array: finite and |v| ≤ limit; fills fault with row/column and
/// the reason (not_finite or out_of_range) if not.
/// Checks the sides of `count` constraints: NaN is not a side, nor is +inf as a lower side or −inf
/// as an upper one (±kUnbounded on the other sides means "absent").
bool check_sides(const double* lo, const double* hi, int count, Field lo_field, Field hi_field,
                 Fault& fault) noexcept {
  constexpr double kAnyFinite = std::numeric_limits<double>::max();
  for (int i = 0; i < count; ++i) {
    const auto is = static_cast<std::size_t>(i);
    if (!(lo[is] <= kAnyFinite)) {
      fault = Fault{lo_field, FaultReason::not_finite, i, -1};
      return false;
    }
    if (!(hi[is] >= -kAnyFinite)) {
      fault = Fault{hi_field, FaultReason::not_finite, i, -1};
      return false;
    }
  }
  return true;
}

bool check_values(const double* v, int rows, int cols, double limit, Field field,
                  Fault& fault) noexcept {
  const auto count = static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols);
  if (all_within(v, count, limit)) return true;
  std::size_t k = 0;
  while (k < count && std::abs(v[k]) <= limit)
    ++k;
  const FaultReason reason =
      std::isfinite(v[k]) ? FaultReason::out_of_range : FaultReason::not_finite;
  if (cols == 1) {
    fault = Fault{field, reason, static_cast<int>(k), -1};
  } else {
    fault = Fault{field, reason, static_cast<int>(k / static_cast<std::size_t>(cols)),
                  static_cast<int>(k % static_cast<std::size_t>(cols))};
  }
  return false;
}

}  // namespace

SolveStatus check_input(const ProblemView& p, const Dimensions& dims, Fault& fault) noexcept {
  fault = Fault{};
  const int n = p.n;
  const int m = p.m;
  const int mg = p.ne + p.ni;
  const auto size_n = static_cast<std::size_t>(n);
  if (n != dims.n || m < 0 || m > dims.m_soft_max || p.ne < 0 || p.ni < 0 ||
      mg > dims.m_general_max || p.me < 0 || p.me > dims.m_elastic_max) {
    return fail(fault, Field::dimensions, FaultReason::bad_dimensions, -1);
  }
  const auto mn = static_cast<std::size_t>(m) * size_n;
  const auto mgn = static_cast<std::size_t>(mg) * size_n;
  if (p.J.size() < mn) return fail(fault, Field::J, FaultReason::bad_dimensions, -1);
  if (p.b.size() < static_cast<std::size_t>(m))
    return fail(fault, Field::b, FaultReason::bad_dimensions, -1);
  if (p.w.size() < static_cast<std::size_t>(m))
    return fail(fault, Field::w, FaultReason::bad_dimensions, -1);
  if (p.wq.size() < size_n) return fail(fault, Field::wq, FaultReason::bad_dimensions, -1);
  if (p.lb.size() < size_n) return fail(fault, Field::lb, FaultReason::bad_dimensions, -1);
  if (p.ub.size() < size_n) return fail(fault, Field::ub, FaultReason::bad_dimensions, -1);
  if (mg > 0) {
    if (p.A.size() < mgn) return fail(fault, Field::A, FaultReason::bad_dimensions, -1);
    if (p.lA.size() < static_cast<std::size_t>(mg))
      return fail(fault, Field::lA, FaultReason::bad_dimensions, -1);
    if (p.uA.size() < static_cast<std::size_t>(mg))
      return fail(fault, Field::uA, FaultReason::bad_dimensions, -1);
  }

  const auto me = static_cast<std::size_t>(p.me);
  if (me > 0) {
    if (p.E.size() < me * size_n) return fail(fault, Field::E, FaultReason::bad_dimensions, -1);
    if (p.lE.size() < me) return fail(fault, Field::lE, FaultReason::bad_dimensions, -1);
    if (p.uE.size() < me) return fail(fault, Field::uE, FaultReason::bad_dimensions, -1);
    if (p.wE.size() < me) return fail(fault, Field::wE, FaultReason::bad_dimensions, -1);
  }

  if (all_valid(p)) return SolveStatus::optimal;

  // Something is wrong: find the first fault, in this order.
  // Finite numbers everywhere; the data of the objective and the rows' normals within
  // kMaxMagnitude (sides: any number but NaN, beyond kInfinity absent; +inf is no lower side and
  // −inf no upper side).
  constexpr double kMax = kMaxMagnitude;
  if (!check_values(p.J.data(), m, n, kMax, Field::J, fault)) return SolveStatus::invalid_input;
  if (!check_values(p.b.data(), m, 1, kMax, Field::b, fault)) return SolveStatus::invalid_input;
  if (!check_values(p.w.data(), m, 1, kMax, Field::w, fault)) return SolveStatus::invalid_input;
  if (!check_values(p.wq.data(), n, 1, kMax, Field::wq, fault)) return SolveStatus::invalid_input;
  if (!std::isfinite(p.mu)) return fail(fault, Field::mu, FaultReason::not_finite, -1);
  if (std::abs(p.mu) > kMax) return fail(fault, Field::mu, FaultReason::out_of_range, -1);
  if (!check_sides(p.lb.data(), p.ub.data(), n, Field::lb, Field::ub, fault)) {
    return SolveStatus::invalid_input;
  }
  if (mg > 0) {
    if (!check_values(p.A.data(), mg, n, kMax, Field::A, fault)) return SolveStatus::invalid_input;
    if (!check_sides(p.lA.data(), p.uA.data(), mg, Field::lA, Field::uA, fault)) {
      return SolveStatus::invalid_input;
    }
  }

  if (me > 0) {
    if (!check_values(p.E.data(), p.me, n, kMax, Field::E, fault))
      return SolveStatus::invalid_input;
    if (!check_sides(p.lE.data(), p.uE.data(), p.me, Field::lE, Field::uE, fault)) {
      return SolveStatus::invalid_input;
    }
    if (!check_values(p.wE.data(), p.me, 1, kMax, Field::wE, fault))
      return SolveStatus::invalid_input;
  }

  // Signs of the weights.
  if (p.mu < 0.0) return fail(fault, Field::mu, FaultReason::negative_weight, -1);
  for (int r = 0; r < p.me; ++r) {
    if (p.wE[static_cast<std::size_t>(r)] < 0.0) {
      return fail(fault, Field::wE, FaultReason::negative_weight, r);
    }
  }
  for (int r = 0; r < m; ++r) {
    if (p.w[static_cast<std::size_t>(r)] < 0.0)
      return fail(fault, Field::w, FaultReason::negative_weight, r);
  }
  for (int i = 0; i < n; ++i) {
    if (p.wq[static_cast<std::size_t>(i)] < 0.0) {
      return fail(fault, Field::wq, FaultReason::negative_weight, i);
    }
  }

  // Ordered bounds and sides; equalities really equal.
  for (int i = 0; i < n; ++i) {
    if (p.lb[static_cast<std::size_t>(i)] > p.ub[static_cast<std::size_t>(i)]) {
      return fail(fault, Field::lb, FaultReason::inverted_bounds, i);
    }
  }
  for (int r = 0; r < mg; ++r) {
    const double lo = p.lA[static_cast<std::size_t>(r)];
    const double hi = p.uA[static_cast<std::size_t>(r)];
    if (r < p.ne) {
      if (lo != hi || !(std::abs(lo) < kInfinity)) {
        return fail(fault, Field::lA, FaultReason::equality_not_equal, r);
      }
    } else if (lo > hi) {
      return fail(fault, Field::lA, FaultReason::inverted_bounds, r);
    }
  }
  for (int r = 0; r < p.me; ++r) {
    if (p.lE[static_cast<std::size_t>(r)] > p.uE[static_cast<std::size_t>(r)]) {
      return fail(fault, Field::lE, FaultReason::inverted_bounds, r);
    }
  }
  return SolveStatus::optimal;
}

}  // namespace baton::qp::detail
