#pragma once
// What a solve reports: status, the constraint at fault, working set, solution and residuals.

#include <cstddef>
#include <cstdint>
#include <string_view>
#include <vector>

namespace baton::qp {

/// Outcome of a solve.
enum class SolveStatus : std::uint8_t {
  optimal,          ///< solved to tolerance
  iteration_limit,  ///< Settings::max_iterations working-set changes without convergence
  infeasible,       ///< hard constraints (equalities, general rows, bounds) are inconsistent
  invalid_input,    ///< NaN/Inf, a magnitude beyond kMaxMagnitude, negative weight, inverted
                    ///< bounds, bad dimensions
  /// The data are valid but overflow arose (in H, g or a row norm: `fault` names the soft or
  /// general row), H + δI could not be factorised within kMaxRegularizationSteps, or the iterate
  /// became non-finite; x is the box point nearest to 0.
  numerical_failure,
};

/// Message for a status, e.g. "hard constraints are infeasible".
[[nodiscard]] std::string_view to_string(SolveStatus status) noexcept;

/// Which part of the problem a fault refers to.
enum class Field : std::uint8_t {
  none,
  dimensions,  ///< n, m, ne, ni or a span size does not fit the solver
  J,
  b,
  w,
  wq,
  mu,
  lb,  ///< a lower bound (or the bound pair lb > ub: then `index` is the variable)
  ub,
  A,
  lA,  ///< a general row's lower side (or the pair lA > uA, or lA ≠ uA on an equality row)
  uA,
  E,   ///< an elastic row (or its weight product overflows)
  lE,  ///< an elastic row's lower side (or the pair lE > uE)
  uE,
  wE,
};

/// Name of a field ("J", "lb", ...).
[[nodiscard]] std::string_view to_string(Field field) noexcept;

/// Why the input was rejected, or which constraint made the problem infeasible.
enum class FaultReason : std::uint8_t {
  none,
  not_finite,              ///< NaN or ±Inf
  negative_weight,         ///< w, wq or μ < 0
  inverted_bounds,         ///< lb > ub or lA > uA
  equality_not_equal,      ///< one of the first ne rows has lA ≠ uA
  bad_dimensions,          ///< sizes do not match or exceed the solver's capacity
  conflicting_constraint,  ///< infeasible: this constraint conflicts with the active ones
  out_of_range,            ///< finite but |value| > kMaxMagnitude (cannot be meant)
  overflow,  ///< numerical_failure: this row's w·‖j‖² or w·b·j (or ‖a‖²) overflows
  not_factorizable,    ///< numerical_failure: H + δI not positive definite after regularising
  non_finite_iterate,  ///< numerical_failure: the iterate became NaN/Inf during the solve
};

/// Message for a reason.
[[nodiscard]] std::string_view to_string(FaultReason reason) noexcept;

/// The constraint or datum at fault (status infeasible or invalid_input).
struct Fault {
  Field field = Field::none;               ///< the problem field at fault
  FaultReason reason = FaultReason::none;  ///< what is wrong with it
  int row = -1;     ///< row of J/b/w/A/lA/uA, or variable index for wq/lb/ub; −1 if none
  int column = -1;  ///< column of J or A; −1 if none
};

/// Whether a constraint is in the working set and at which side.
enum class Activity : std::uint8_t {
  inactive,
  lower,  ///< x_i = lb_i, or a_r x = lA_r
  upper,  ///< x_i = ub_i, or a_r x = uA_r
  equal,  ///< equality (lb == ub, or lA == uA)
};

/// A working set: the activity of every bound, general row and elastic row.
struct WorkingSet {
  std::vector<Activity> bounds;  ///< dim n
  std::vector<Activity> rows;  ///< dim m_general (capacity); entries past the problem's rows unused
  /// dim m_elastic (capacity): lower / upper when the elastic row's slack is nonzero at that side
  /// (its penalty is in the objective), inactive when the row holds.
  std::vector<Activity> elastic;

  /// An empty working set (no capacity).
  WorkingSet() = default;
  /// Everything inactive, sized for `n` variables and up to `m_general_max` general and
  /// `m_elastic_max` elastic rows.
  WorkingSet(int n, int m_general_max, int m_elastic_max = 0)
      : bounds(static_cast<std::size_t>(n), Activity::inactive),
        rows(static_cast<std::size_t>(m_general_max), Activity::inactive),
        elastic(static_cast<std::size_t>(m_elastic_max), Activity::inactive) {}
  /// Everything inactive (a cold start).
  void clear() noexcept {
    for (Activity& a : bounds)
      a = Activity::inactive;
    for (Activity& a : rows)
      a = Activity::inactive;
    for (Activity& a : elastic)
      a = Activity::inactive;
  }
};

/// The result of a solve, owned by the solver and overwritten by its next solve. All vectors are
/// sized at the solver's construction; only the first n / m / m_general entries are meaningful.
struct Result {
  SolveStatus status = SolveStatus::invalid_input;  ///< optimal, or why not
  Fault fault;                                      ///< set for infeasible and invalid_input
  int iterations = 0;  ///< working-set changes (additions + removals), all passes
  /// Passes over the elastic rows (1 when there are none or the first guess was right; at most
  /// Settings::elastic_passes).
  int elastic_passes = 0;
  bool regularized = false;  ///< H was only semidefinite: regularised and refined (see docs)
  /// ½‖J x − b‖²_W + ½ μ ‖x‖²_Wq + ½ Σ wE s² at x
  double objective = 0.0;
  double max_violation = 0.0;           ///< largest bound or general-row violation at x (≥ 0)
  std::vector<double> x;                ///< solution, dim n
  std::vector<double> soft_residual;    ///< ε = J x − b (the slacks of eq. 4), dim m
  std::vector<double> row_value;        ///< A x, dim m_general
  std::vector<double> bound_violation;  ///< max(lb − x, x − ub, 0), dim n
  std::vector<double> row_violation;    ///< max(lA − A x, A x − uA, 0), dim m_general
  /// Multipliers with the sign convention H x + g = bound_multiplier + Aᵀ row_multiplier:
  /// ≥ 0 at a lower side, ≤ 0 at an upper side, 0 when inactive, any sign for equalities.
  std::vector<double> bound_multiplier;  ///< dim n
  std::vector<double> row_multiplier;    ///< dim m_general
  /// Elastic rows: E x, the slack s = E x − clamp(E x, lE, uE) of the slack formulation, and its
  /// row's multiplier −wE·s (same sign convention as row_multiplier), dim m_elastic each.
  std::vector<double> elastic_value;
  std::vector<double> elastic_slack;       ///< s (see elastic_value), dim m_elastic
  std::vector<double> elastic_multiplier;  ///< −wE·s (see elastic_value), dim m_elastic
  WorkingSet working_set;                  ///< the final working set

  /// True when x is the solution (status optimal).
  [[nodiscard]] bool ok() const noexcept { return status == SolveStatus::optimal; }
};

/// Writes a one-line diagnosis ("optimal, 3 iterations" or "infeasible: general row 2 (upper
/// side) conflicts with the active constraints") into buf (NUL-terminated, truncated to size).
/// Returns the number of characters written. Does not allocate; safe in the control loop.
std::size_t describe(const Result& result, char* buf, std::size_t size) noexcept;

}  // namespace baton::qp
