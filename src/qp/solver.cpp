// The public Solver: validation, then Core<7> (the Panda) or Core<0> (any n); regularisation and
// proximal refinement when H is singular; the safe answers for infeasible and failed solves.

#include "baton/qp/solver.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "baton/error.hpp"
#include "qp/add_constraint.hpp"
#include "qp/check_input.hpp"
#include "qp/core.hpp"
#include "qp/drop_constraint.hpp"
#include "qp/dual_active_set.hpp"
#include "qp/elastic.hpp"
#include "qp/factorize.hpp"
#include "qp/fill_result.hpp"
#include "qp/form_normal_equations.hpp"
#include "qp/primal_dual_box.hpp"

namespace baton::qp {
namespace detail {

template <int N>
Core<N>::Core(const Dimensions& dims, const Settings& settings)
    : n_(dims.n),
      m_max_(dims.m_soft_max),
      mg_max_(dims.m_general_max),
      me_max_(dims.m_elastic_max),
      settings_(settings) {
  const auto n = static_cast<std::size_t>(ld());  // vectors and matrix columns padded to ld
  const auto mg = static_cast<std::size_t>(dims.m_general_max);
  max_iterations_ = effective_max_iterations(dims, settings);
  H_.assign(n * n, 0.0);
  L_.assign(n * n, 0.0);
  Jm_.assign(n * n, 0.0);
  R_.assign(n * n, 0.0);
  inv_diag_.assign(n, 0.0);
  g_.assign(n, 0.0);
  gcur_.assign(n, 0.0);
  x_.assign(n, 0.0);
  xprev_.assign(n, 0.0);
  d_.assign(n, 0.0);
  z_.assign(n, 0.0);
  r_.assign(n + 1, 0.0);
  u_.assign(n + 1, 0.0);
  rhs_.assign(n + 1, 0.0);
  tmp_.assign(n, 0.0);
  hw_.assign(n, 0.0);
  row_norm_.assign(mg, 0.0);
  act_.assign(n + 1, 0);
  act_sign_.assign(n + 1, 0);
  act_eq_.assign(n + 1, 0);
  bstate_.assign(n, Activity::inactive);
  rstate_.assign(mg, Activity::inactive);
  skip_.assign(n + mg, 0);
  warm_ = WorkingSet(dims.n, dims.m_general_max);
  const auto me = static_cast<std::size_t>(dims.m_elastic_max);
  if (me > 0) {
    H0_.assign(n * n, 0.0);
    g0_.assign(n, 0.0);
    xk_.assign(n, 0.0);
    dir_.assign(n, 0.0);
    hd_.assign(n, 0.0);
    inner_ = WorkingSet(dims.n, dims.m_general_max);
  }
  e_norm_.assign(me, 0.0);
  e_val_.assign(me, 0.0);
  e_dir_.assign(me, 0.0);
  estate_.assign(me, Activity::inactive);
}

template <int N>
void Core<N>::solve(const ProblemView& p, const WorkingSet* initial, Result& out) noexcept {
  const int nn = n();
  p_ = p;
  mg_ = p.ne + p.ni;
  me_ = p.me;
  use_rows_ = true;
  iterations_ = 0;
  fault_ = Fault{};
  for (int r = 0; r < mg_; ++r) {
    const double* a = p.A.data() + r * nn;
    double s = 0.0;
    for (int i = 0; i < nn; ++i)
      s += a[i] * a[i];
    row_norm_[static_cast<std::size_t>(r)] = std::sqrt(s);
  }
  has_row_equalities_ = false;
  for (int r = 0; r < mg_; ++r) {
    has_row_equalities_ = has_row_equalities_ ||
                          p.lA[static_cast<std::size_t>(r)] == p.uA[static_cast<std::size_t>(r)];
  }
  has_equalities_ = has_row_equalities_;
  for (int i = 0; i < nn; ++i) {
    has_equalities_ =
        has_equalities_ || p.lb[static_cast<std::size_t>(i)] == p.ub[static_cast<std::size_t>(i)];
  }
  form_normal_equations(p);
  passes_ = 1;
  if (me_ == 0) {
    fill_result(solve_inner(initial), out);
    return;
  }
  if (check_elastic_overflow()) {
    fail_numerically(fault_);
    fill_result(SolveStatus::numerical_failure, out);
    return;
  }
  // Elastic rows: passes of the inner solve, each warm-started from the last (see elastic.hpp).
  start_elastic(initial);
  const WorkingSet* inner_initial = initial;
  SolveStatus status = SolveStatus::optimal;
  for (;; ++passes_) {
    apply_elastic();
    const int before = iterations_;
    iterations_ = 0;
    status = solve_inner(inner_initial);
    iterations_ += before;
    if (status != SolveStatus::optimal) break;
    // This pass's solution is the optimum when the guess it was solved with still holds at it.
    if (!update_elastic_state()) break;
    if (passes_ >= settings_.elastic_passes) {
      status = SolveStatus::iteration_limit;
      break;
    }
    if (passes_ > 1) {
      const double t = line_search();
      if (t < 1.0) {
        for (int i = 0; i < nn; ++i) {
          const auto is = static_cast<std::size_t>(i);
          x_[is] = xk_[is] + t * dir_[is];
        }
        elastic_state_along(t);
      }
    }
    for (int i = 0; i < nn; ++i) {
      const auto is = static_cast<std::size_t>(i);
      xk_[is] = x_[is];
      inner_.bounds[is] = bstate_[is];
    }
    for (int r = 0; r < mg_; ++r)
      inner_.rows[static_cast<std::size_t>(r)] = rstate_[static_cast<std::size_t>(r)];
    inner_initial = &inner_;
  }
  fill_result(status, out);
}

// One solve of the QP with the current H and g: the fast path, else the dual method (regularised
// and refined when H is singular), the box-only answer when infeasible. Leaves x_ and the working
// set; on numerical failure the safe answer (fail_numerically) and that status.
template <int N>
SolveStatus Core<N>::solve_inner(const WorkingSet* initial) noexcept {
  const int nn = n();
  const ProblemView& p = p_;
  use_rows_ = true;
  shift_ = 0.0;
  factored_ = false;
  if (find_overflow()) {
    fail_numerically(fault_);
    return SolveStatus::numerical_failure;
  }
  for (int i = 0; i < ld(); ++i)
    gcur_[static_cast<std::size_t>(i)] = g_[static_cast<std::size_t>(i)];
  const bool fast = !has_row_equalities_ && settings_.box_fast_path;
  SolveStatus status = SolveStatus::optimal;
  bool solved = fast && solve_box(initial);  // factorises H only if it needs the whole factor
  if (!solved) {
    if (!factored_ && !factorize(0.0)) {
      // H only semidefinite (μ = 0, rank-deficient J): regularise, refine below.
      double max_diag = 0.0;
      for (int i = 0; i < nn; ++i) {
        max_diag = max2(max_diag, H_[static_cast<std::size_t>(i * ld() + i)]);
      }
      shift_ = settings_.regularization * max2(1.0, max_diag);
      for (int attempt = 1; !factorize(shift_); ++attempt) {
        if (attempt >= kMaxRegularizationSteps) {
          fail_numerically(Fault{Field::none, FaultReason::not_factorizable, -1, -1});
          return SolveStatus::numerical_failure;
        }
        shift_ *= 100.0;
      }
    }
    factored_ = true;
    // The fast path did not converge (or H is singular): the dual method, from the caller's
    // working set (the primal–dual iterations' last guess is often a poor start).
    status = run(initial);
  }
  if (status == SolveStatus::optimal && shift_ > 0.0) {
    // Proximal-point refinement: minimise f(x) + δ/2‖x − x_k‖², warm-started; the fixed point
    // solves the unregularised problem.
    for (int pass = 0; pass < settings_.refinement_passes; ++pass) {
      double xmax = 0.0;
      for (int i = 0; i < nn; ++i) {
        const auto is = static_cast<std::size_t>(i);
        xprev_[is] = x_[is];
        gcur_[is] = g_[is] - shift_ * x_[is];
        xmax = max2(xmax, std::abs(x_[is]));
        warm_.bounds[is] = bstate_[is];
      }
      for (int r = 0; r < mg_; ++r)
        warm_.rows[static_cast<std::size_t>(r)] = rstate_[static_cast<std::size_t>(r)];
      const int iterations = iterations_;
      status = run(&warm_);
      iterations_ = std::max(iterations_, iterations);
      if (status != SolveStatus::optimal) break;
      double change = 0.0;
      for (int i = 0; i < nn; ++i) {
        change = max2(change, std::abs(x_[static_cast<std::size_t>(i)] -
                                       xprev_[static_cast<std::size_t>(i)]));
      }
      if (change <= 1e-14 * (1.0 + xmax)) break;
    }
  }
  if (status == SolveStatus::infeasible) {
    // Safe answer: the box-only problem (general rows dropped); bounds are always consistent.
    const Fault fault = fault_;
    const int iterations = iterations_;
    use_rows_ = false;
    has_equalities_ = false;
    for (int i = 0; i < nn; ++i) {
      has_equalities_ =
          has_equalities_ || p.lb[static_cast<std::size_t>(i)] == p.ub[static_cast<std::size_t>(i)];
    }
    iterations_ = 0;
    for (int i = 0; i < nn; ++i)
      gcur_[static_cast<std::size_t>(i)] = g_[static_cast<std::size_t>(i)];
    const SolveStatus box = run(nullptr);
    if (box != SolveStatus::optimal) {
      for (int i = 0; i < nn; ++i) {
        const auto is = static_cast<std::size_t>(i);
        x_[is] = std::clamp(x_[is], p.lb[is], p.ub[is]);
      }
    }
    fault_ = fault;
    iterations_ += iterations;
  } else if (status == SolveStatus::iteration_limit) {
    for (int i = 0; i < nn; ++i) {
      const auto is = static_cast<std::size_t>(i);
      x_[is] = std::clamp(x_[is], p.lb[is], p.ub[is]);
    }
  }
  // Bounds hold exactly (removes round-off of the last step; the safe answers rely on it).
  for (int i = 0; i < nn; ++i) {
    const auto is = static_cast<std::size_t>(i);
    x_[is] = x_[is] < p.lb[is] ? p.lb[is] : (x_[is] > p.ub[is] ? p.ub[is] : x_[is]);
  }
  // Never hand out NaN/Inf.
  bool finite = true;
  for (int i = 0; i < nn; ++i)
    finite = finite && std::isfinite(x_[static_cast<std::size_t>(i)]);
  if (!finite) {
    // Named after the soft row that dominates H and g, the likely cause (huge data in range).
    const int r = largest_soft_row();
    fail_numerically(r >= 0 ? Fault{Field::J, FaultReason::non_finite_iterate, r, -1}
                            : Fault{Field::none, FaultReason::non_finite_iterate, -1, -1});
    return SolveStatus::numerical_failure;
  }
  return status;
}

// Overflow in the normal equations or a row norm (the data are finite and within kMaxMagnitude,
// so only products can overflow): names the soft row contributing most to H (or the general row
// whose norm overflows) in fault_. Checks the diagonal of H, g and the row norms: with finite data
// an off-diagonal |H_ij| ≤ √(H_ii H_jj) cannot overflow alone, and NaN needs an Inf first.
template <int N>
bool Core<N>::find_overflow() noexcept {
  const int nn = n();
  const int l = ld();
  double acc = 0.0;
  for (int i = 0; i < nn; ++i) {
    const auto is = static_cast<std::size_t>(i);
    acc += H_[is * static_cast<std::size_t>(l) + is] * 0.0 + g_[is] * 0.0;
  }
  for (int r = 0; r < mg_; ++r)
    acc += row_norm_[static_cast<std::size_t>(r)] * 0.0;
  if (acc == 0.0) return false;
  for (int r = 0; r < mg_; ++r) {
    if (!std::isfinite(row_norm_[static_cast<std::size_t>(r)])) {
      fault_ = Fault{Field::A, FaultReason::overflow, r, -1};
      return true;
    }
  }
  const int worst = largest_soft_row();
  fault_ = worst >= 0 ? Fault{Field::J, FaultReason::overflow, worst, -1}
                      : Fault{Field::mu, FaultReason::overflow, -1, -1};
  return true;
}

// The soft row with the largest w·‖j‖² + w·|b|·‖j‖₁ (an overflowing one counts as +inf); −1 if
// there is none.
template <int N>
int Core<N>::largest_soft_row() const noexcept {
  const int nn = n();
  int worst = -1;
  double largest = -1.0;
  for (int r = 0; r < p_.m; ++r) {
    const double* j = p_.J.data() + r * nn;
    double s = 0.0, a = 0.0;
    for (int i = 0; i < nn; ++i) {
      s += j[i] * j[i];
      a += std::abs(j[i]);
    }
    const double w = p_.w[static_cast<std::size_t>(r)];
    double t = w * s + w * std::abs(p_.b[static_cast<std::size_t>(r)]) * a;
    if (!std::isfinite(t)) t = std::numeric_limits<double>::infinity();
    if (t > largest) {
      largest = t;
      worst = r;
    }
  }
  return worst;
}

// The safe answer of a numerical failure: the box point nearest to 0, nothing active.
template <int N>
void Core<N>::fail_numerically(Fault fault) noexcept {
  const int nn = n();
  for (int i = 0; i < ld(); ++i)
    x_[static_cast<std::size_t>(i)] = 0.0;
  for (int i = 0; i < nn; ++i) {
    const auto is = static_cast<std::size_t>(i);
    x_[is] = std::clamp(0.0, p_.lb[is], p_.ub[is]);
    bstate_[is] = Activity::inactive;
  }
  for (int r = 0; r < mg_; ++r)
    rstate_[static_cast<std::size_t>(r)] = Activity::inactive;
  for (int k = 0; k < me_; ++k)
    estate_[static_cast<std::size_t>(k)] = Activity::inactive;
  use_rows_ = true;
  q_ = 0;
  fault_ = fault;
}

template class Core<0>;
template class Core<7>;

}  // namespace detail

class Solver::Impl {
 public:
  Impl(const Dimensions& d, const Settings& s) : dims(d), settings(s) {
    if (dims.n == 7) {
      core = std::make_unique<detail::Core<7>>(dims, settings);
    } else {
      core = std::make_unique<detail::Core<0>>(dims, settings);
    }
    const auto n = static_cast<std::size_t>(dims.n);
    const auto m = static_cast<std::size_t>(dims.m_soft_max);
    const auto mg = static_cast<std::size_t>(dims.m_general_max);
    result.x.assign(n, 0.0);
    result.soft_residual.assign(m, 0.0);
    result.row_value.assign(mg, 0.0);
    result.bound_violation.assign(n, 0.0);
    result.row_violation.assign(mg, 0.0);
    result.bound_multiplier.assign(n, 0.0);
    result.row_multiplier.assign(mg, 0.0);
    const auto me = static_cast<std::size_t>(dims.m_elastic_max);
    result.elastic_value.assign(me, 0.0);
    result.elastic_slack.assign(me, 0.0);
    result.elastic_multiplier.assign(me, 0.0);
    result.working_set = WorkingSet(dims.n, dims.m_general_max, dims.m_elastic_max);
    last = WorkingSet(dims.n, dims.m_general_max, dims.m_elastic_max);
  }

  const Result& solve(const ProblemView& p, const WorkingSet* initial) noexcept {
    Fault fault;
    if (detail::check_input(p, dims, fault) != SolveStatus::optimal) {
      // Invalid input: all zeros, nothing active, the fault named.
      std::fill(result.x.begin(), result.x.end(), 0.0);
      std::fill(result.soft_residual.begin(), result.soft_residual.end(), 0.0);
      std::fill(result.row_value.begin(), result.row_value.end(), 0.0);
      std::fill(result.bound_violation.begin(), result.bound_violation.end(), 0.0);
      std::fill(result.row_violation.begin(), result.row_violation.end(), 0.0);
      std::fill(result.bound_multiplier.begin(), result.bound_multiplier.end(), 0.0);
      std::fill(result.row_multiplier.begin(), result.row_multiplier.end(), 0.0);
      std::fill(result.elastic_value.begin(), result.elastic_value.end(), 0.0);
      std::fill(result.elastic_slack.begin(), result.elastic_slack.end(), 0.0);
      std::fill(result.elastic_multiplier.begin(), result.elastic_multiplier.end(), 0.0);
      result.working_set.clear();
      result.elastic_passes = 0;
      result.status = SolveStatus::invalid_input;
      result.fault = fault;
      result.iterations = 0;
      result.regularized = false;
      result.objective = 0.0;
      result.max_violation = 0.0;
      last.clear();
      return result;
    }
    core->solve(p, initial, result);
    if (result.status == SolveStatus::optimal) {
      std::copy(result.working_set.bounds.begin(), result.working_set.bounds.end(),
                last.bounds.begin());
      std::copy(result.working_set.rows.begin(), result.working_set.rows.end(), last.rows.begin());
      std::copy(result.working_set.elastic.begin(), result.working_set.elastic.end(),
                last.elastic.begin());
    } else {
      last.clear();
    }
    return result;
  }

  Dimensions dims;
  Settings settings;
  std::unique_ptr<detail::CoreBase> core;
  Result result;
  WorkingSet last;
};

namespace {
Dimensions checked(Dimensions dims) {
  if (dims.n < 1 || dims.m_soft_max < 0 || dims.m_general_max < 0 || dims.m_elastic_max < 0) {
    throw Error("qp::Solver: invalid dimensions n = " + std::to_string(dims.n) +
                ", m_soft_max = " + std::to_string(dims.m_soft_max) +
                ", m_general_max = " + std::to_string(dims.m_general_max) + ", m_elastic_max = " +
                std::to_string(dims.m_elastic_max) + " (need n ≥ 1, sizes ≥ 0)");
  }
  return dims;
}
Settings checked(Settings s) {
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (s.max_iterations < 0 || !positive(s.feasibility_tolerance) ||
      !positive(s.dependency_tolerance) || !positive(s.regularization) || s.refinement_passes < 0 ||
      s.elastic_passes < 1) {
    throw Error(
        "qp::Solver: invalid settings (tolerances and regularization must be finite and "
        "> 0, max_iterations and refinement_passes ≥ 0, elastic_passes ≥ 1)");
  }
  return s;
}
}  // namespace

Solver::Solver(Dimensions dims, Settings settings)
    : impl_(std::make_unique<Impl>(checked(dims), checked(settings))) {}
Solver::~Solver() = default;
Solver::Solver(Solver&&) noexcept = default;
Solver& Solver::operator=(Solver&&) noexcept = default;

const Result& Solver::solve(const ProblemView& problem) noexcept {
  return impl_->solve(problem, nullptr);
}
const Result& Solver::solve(const ProblemView& problem, const WorkingSet& initial) noexcept {
  return impl_->solve(problem, &initial);
}
const Result& Solver::solve_warm(const ProblemView& problem) noexcept {
  return impl_->solve(problem, &impl_->last);
}
const Result& Solver::result() const noexcept {
  return impl_->result;
}
const WorkingSet& Solver::working_set() const noexcept {
  return impl_->last;
}
WorkingSet Solver::make_working_set() const {
  return WorkingSet(impl_->dims.n, impl_->dims.m_general_max, impl_->dims.m_elastic_max);
}
int Solver::iteration_bound() const noexcept {
  const Dimensions& d = impl_->dims;
  const Settings& s = impl_->settings;
  const int per_pass =
      2 * detail::effective_max_iterations(d, s) + 3 * d.n * (s.refinement_passes + 2);
  return d.m_elastic_max > 0 ? per_pass * s.elastic_passes : per_pass;
}
const Dimensions& Solver::dimensions() const noexcept {
  return impl_->dims;
}
const Settings& Solver::settings() const noexcept {
  return impl_->settings;
}
SolveStatus Solver::validate(const ProblemView& problem, Fault* fault) const noexcept {
  Fault f;
  const SolveStatus s = detail::check_input(problem, impl_->dims, f);
  if (fault != nullptr) *fault = f;
  return s;
}

}  // namespace baton::qp
