// Message tables for statuses, fields and reasons, and the allocation-free one-line diagnosis.

#include <cstdio>

#include "baton/qp/result.hpp"

namespace baton::qp {

std::string_view to_string(SolveStatus status) noexcept {
  switch (status) {
    case SolveStatus::optimal:
      return "optimal";
    case SolveStatus::iteration_limit:
      return "iteration limit reached";
    case SolveStatus::infeasible:
      return "hard constraints are infeasible";
    case SolveStatus::invalid_input:
      return "invalid input";
    case SolveStatus::numerical_failure:
      return "numerical failure";
  }
  return "unknown status";
}

std::string_view to_string(Field field) noexcept {
  switch (field) {
    case Field::none:
      return "none";
    case Field::dimensions:
      return "dimensions";
    case Field::J:
      return "J";
    case Field::b:
      return "b";
    case Field::w:
      return "w";
    case Field::wq:
      return "wq";
    case Field::mu:
      return "mu";
    case Field::lb:
      return "lb";
    case Field::ub:
      return "ub";
    case Field::A:
      return "A";
    case Field::lA:
      return "lA";
    case Field::uA:
      return "uA";
    case Field::E:
      return "E";
    case Field::lE:
      return "lE";
    case Field::uE:
      return "uE";
    case Field::wE:
      return "wE";
  }
  return "unknown field";
}

std::string_view to_string(FaultReason reason) noexcept {
  switch (reason) {
    case FaultReason::none:
      return "none";
    case FaultReason::not_finite:
      return "not a finite number";
    case FaultReason::negative_weight:
      return "negative weight";
    case FaultReason::inverted_bounds:
      return "lower side above upper side";
    case FaultReason::equality_not_equal:
      return "equality row with lA != uA (or unbounded)";
    case FaultReason::bad_dimensions:
      return "dimensions do not match the solver";
    case FaultReason::conflicting_constraint:
      return "conflicts with the active hard constraints";
    case FaultReason::out_of_range:
      return "magnitude above 1e150";
    case FaultReason::overflow:
      return "overflows the normal equations";
    case FaultReason::not_factorizable:
      return "H + delta I not positive definite after regularising";
    case FaultReason::non_finite_iterate:
      return "the iterate became NaN/Inf";
  }
  return "unknown reason";
}

std::size_t describe(const Result& result, char* buf, std::size_t size) noexcept {
  if (buf == nullptr || size == 0) return 0;
  const std::string_view status = to_string(result.status);
  int written = 0;
  if (result.status == SolveStatus::optimal || result.status == SolveStatus::iteration_limit) {
    written = std::snprintf(buf, size, "%.*s, %d iterations%s, max violation %.3g",
                            static_cast<int>(status.size()), status.data(), result.iterations,
                            result.regularized ? ", H regularised" : "", result.max_violation);
  } else {
    const std::string_view field = to_string(result.fault.field);
    const std::string_view reason = to_string(result.fault.reason);
    if (result.fault.field == Field::none) {
      written = std::snprintf(buf, size, "%.*s: %.*s", static_cast<int>(status.size()),
                              status.data(), static_cast<int>(reason.size()), reason.data());
    } else if (result.fault.column >= 0) {
      written = std::snprintf(buf, size, "%.*s: %.*s[%d][%d]: %.*s",
                              static_cast<int>(status.size()), status.data(),
                              static_cast<int>(field.size()), field.data(), result.fault.row,
                              result.fault.column, static_cast<int>(reason.size()), reason.data());
    } else {
      written = std::snprintf(buf, size, "%.*s: %.*s[%d]: %.*s", static_cast<int>(status.size()),
                              status.data(), static_cast<int>(field.size()), field.data(),
                              result.fault.row, static_cast<int>(reason.size()), reason.data());
    }
  }
  if (written < 0) {
    buf[0] = '\0';
    return 0;
  }
  return static_cast<std::size_t>(written) < size ? static_cast<std::size_t>(written) : size - 1;
}

}  // namespace baton::qp
