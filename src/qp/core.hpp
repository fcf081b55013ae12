#pragma once
// The solver's workspace and the declarations of its steps. Core<N> has the compile-time
// dimension N (N = 0: run-time n). Each step is defined in the header named after it.

#include <cstdint>
#include <vector>

#include "baton/qp/problem.hpp"
#include "baton/qp/result.hpp"
#include "baton/qp/solver.hpp"
#include "qp/simd.hpp"

namespace baton::qp::detail {

/// max(a, b) without libm's NaN handling (inlines to one instruction).
[[nodiscard]] inline double max2(double a, double b) noexcept {
  return a > b ? a : b;
}

/// Settings::max_iterations, or its default 10·(2n + 2·m_general_max) + 50.
[[nodiscard]] inline int effective_max_iterations(const Dimensions& d, const Settings& s) noexcept {
  return s.max_iterations > 0 ? s.max_iterations : 10 * (2 * d.n + 2 * d.m_general_max) + 50;
}

/// Type-erased interface of Core<N>.
class CoreBase {
 public:
  virtual ~CoreBase() = default;
  /// Solves `p` (already validated) from `initial` (nullptr: cold) into `out`.
  virtual void solve(const ProblemView& p, const WorkingSet* initial, Result& out) noexcept = 0;
};

/// What happened when trying to add one violated constraint.
enum class AddOutcome : std::uint8_t { added, skipped, infeasible, iteration_limit };

template <int N>
class Core final : public CoreBase {
 public:
  Core(const Dimensions& dims, const Settings& settings);
  void solve(const ProblemView& p, const WorkingSet* initial, Result& out) noexcept override;

 private:
  [[nodiscard]] int n() const noexcept {
    if constexpr (N > 0) {
      return N;
    } else {
      return n_;
    }
  }

  /// Leading dimension of the internal matrices: n rounded up to a multiple of 8 (one 512-bit
  /// register per column for n ≤ 8). Padding rows are kept at zero, so whole-column loops can
  /// run over ld() entries.
  [[nodiscard]] int ld() const noexcept {
    if constexpr (N > 0) {
      return (N + 7) / 8 * 8;
    } else {
      return (n_ + 7) / 8 * 8;
    }
  }

  // primal_dual_box.hpp
  bool solve_box(const WorkingSet* initial) noexcept;
  bool solve_fixed8(const V8* hc, double* lam) noexcept;
  // form_normal_equations.hpp
  void form_normal_equations(const ProblemView& p) noexcept;
  // factorize.hpp
  bool factorize(double shift) noexcept;
  void solve_unconstrained() noexcept;
  void reset_factorization() noexcept;
  // add_constraint.hpp / drop_constraint.hpp
  [[nodiscard]] double constraint_value(int k, int sign) const noexcept;
  [[nodiscard]] double constraint_rhs(int k, int sign) const noexcept;
  void compute_d(int k, int sign) noexcept;
  double compute_z_r() noexcept;
  void add_to_factorization(int k, int sign, bool equality, double rhs, double u) noexcept;
  void drop_from_factorization(int pos) noexcept;
  void set_state(int k, Activity a) noexcept;
  // dual_active_set.hpp
  SolveStatus run(const WorkingSet* initial) noexcept;
  SolveStatus add_equalities() noexcept;
  void add_working_set(const WorkingSet& initial) noexcept;
  void closed_form() noexcept;
  AddOutcome add_violated(int k, int sign) noexcept;
  [[nodiscard]] int most_violated(int& sign) const noexcept;
  [[nodiscard]] Fault conflict_fault(int k, int sign) const noexcept;
  // fill_result.hpp
  void fill_result(SolveStatus status, Result& out) noexcept;
  // solver.cpp
  SolveStatus solve_inner(const WorkingSet* initial) noexcept;
  [[nodiscard]] bool find_overflow() noexcept;
  [[nodiscard]] int largest_soft_row() const noexcept;
  void fail_numerically(Fault fault) noexcept;
  // elastic.hpp
  [[nodiscard]] bool check_elastic_overflow() noexcept;
  void start_elastic(const WorkingSet* initial) noexcept;
  void apply_elastic() noexcept;
  void elastic_values(const double* x, double* v) const noexcept;
  [[nodiscard]] bool update_elastic_state() noexcept;
  void elastic_state_along(double t) noexcept;
  [[nodiscard]] double line_search() noexcept;

  int n_;
  int m_max_;
  int mg_max_;
  int me_max_;
  Settings settings_;
  int max_iterations_;

  // The problem being solved (valid during solve()).
  ProblemView p_{};
  int mg_ = 0;
  int me_ = 0;
  bool use_rows_ = true;
  bool has_equalities_ = false;      // some row has lA == uA or some bound lb == ub
  bool has_row_equalities_ = false;  // some general row has lA == uA

  // Normal equations and factorisation (column-major, leading dimension n).
  std::vector<double> H_, L_, Jm_, R_;
  std::vector<double> inv_diag_;  // 1 / L[i, i]
  std::vector<double> g_, gcur_;
  double shift_ = 0.0;     // regularisation δ (0 when H is positive definite)
  bool factored_ = false;  // L_ holds the Cholesky factor of this solve's H + δI

  // Iterates and work vectors.
  std::vector<double> x_, xprev_, d_, z_, r_, u_, rhs_, tmp_, row_norm_;
  std::vector<double> hw_;  // add_to_factorization: the Householder reflection's 𝒥₂ v
  std::vector<int> act_;    // constraint index: bound i → i, row r → n + r
  std::vector<signed char> act_sign_;  // +1: lower side (nᵀx ≥ lo), −1: upper (−nᵀx ≥ −hi)
  std::vector<unsigned char> act_eq_;  // equality: never dropped, multiplier free
  std::vector<Activity> bstate_, rstate_;
  // Dependent and satisfied within tolerance: ignored while skip_[k] == drops_ + 1 (until the
  // next removal from the working set, which may let it become violated).
  std::vector<int> skip_;
  int drops_ = 0;
  WorkingSet warm_;  // working set carried between refinement passes
  // Elastic rows: H and g without their penalties, the previous pass's point and the line
  // search's direction, each row's norm, value, directional value and state.
  std::vector<double> H0_, g0_, xk_, dir_, hd_;
  std::vector<double> e_norm_, e_val_, e_dir_;
  std::vector<Activity> estate_;
  WorkingSet inner_;  // the inner working set carried between elastic passes
  int q_ = 0;
  int iterations_ = 0;
  int passes_ = 1;  // elastic passes of this solve
  Fault fault_{};
};

}  // namespace baton::qp::detail
