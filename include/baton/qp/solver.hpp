#pragma once
// baton's dense QP solver: Goldfarb–Idnani dual active set with the bounds as unit normals,
// Givens-updated factorisation, warm start from a working set. See docs/qp.md.
//
//   baton::qp::Solver solver({7, 12, 4});            // setup: allocates everything
//   baton::qp::ProblemView p{...};                   // per cycle: spans into the caller's data
//   const baton::qp::Result& r = solver.solve_warm(p);  // noexcept, allocation-free
//   if (!r.ok()) { /* r.status, r.fault name the culprit; r.x is still a safe answer */ }

#include <memory>

#include "baton/qp/problem.hpp"
#include "baton/qp/result.hpp"

namespace baton::qp {

/// Solver options (defaults suit joint-velocity QPs).
struct Settings {
  int max_iterations = 0;  ///< working-set changes per solve; 0: 10·(2n + 2·m_general_max) + 50
  /// A bound or row counts as satisfied when violated by at most this·(1 + |side|) (rows: scaled
  /// by ‖a‖).
  double feasibility_tolerance = 1e-11;
  /// A constraint linearly dependent on the active ones and violated by at most this·(1 + |side|)
  /// is treated as satisfied (round-off on duplicate rows); beyond it the problem is infeasible.
  double dependency_tolerance = 1e-8;
  /// Regularisation δ = this·max(1, max diag H) added when H is not positive definite.
  double regularization = 1e-8;
  /// Proximal refinement passes after a regularised solve (0: none).
  int refinement_passes = 8;
  /// Try primal–dual active-set iterations on the bounds first (problems without equality rows);
  /// the dual active-set method takes over when they do not converge. Off: dual method only.
  bool box_fast_path = true;
  /// Passes over the elastic rows per solve (each one inner solve, warm-started from the last);
  /// after the last without convergence the status is iteration_limit (docs/qp.md).
  int elastic_passes = 12;
};

/// baton's dense QP solver (docs/qp.md): a primal–dual box fast path, then the Goldfarb–Idnani
/// dual active-set method with warm starts. Construction allocates; every solve is noexcept and
/// allocation-free, with the work bounded by iteration_bound().
class Solver {
 public:
  /// Allocates all memory for problems up to `dims` (exactly dims.n variables). Throws
  /// baton::Error if dims or settings are invalid (n < 1, negative sizes, bad tolerances).
  explicit Solver(Dimensions dims, Settings settings = {});
  ~Solver();
  Solver(Solver&&) noexcept;             ///< takes over the other's memory
  Solver& operator=(Solver&&) noexcept;  ///< takes over the other's memory
  Solver(const Solver&) = delete;
  Solver& operator=(const Solver&) = delete;

  /// Solves from an empty working set (cold start).
  const Result& solve(const ProblemView& problem) noexcept;
  /// Solves starting from `initial` (entries for absent sides or dependent constraints are
  /// ignored; a wrong guess costs iterations, never correctness).
  const Result& solve(const ProblemView& problem, const WorkingSet& initial) noexcept;
  /// Solves starting from the working set of the previous solve (cold on the first call or after
  /// a failed solve).
  const Result& solve_warm(const ProblemView& problem) noexcept;

  /// The result of the last solve.
  [[nodiscard]] const Result& result() const noexcept;
  /// The working set of the last solve (what solve_warm starts from).
  [[nodiscard]] const WorkingSet& working_set() const noexcept;
  /// A working set sized for this solver, all inactive.
  [[nodiscard]] WorkingSet make_working_set() const;
  /// Worst case of Result::iterations (working-set changes) of any solve with this solver:
  /// 2·max_iterations + 3n·(refinement_passes + 2) (docs/qp.md, "Bounded work").
  [[nodiscard]] int iteration_bound() const noexcept;
  /// The capacity it was constructed for.
  [[nodiscard]] const Dimensions& dimensions() const noexcept;
  /// The settings it was constructed with.
  [[nodiscard]] const Settings& settings() const noexcept;

  /// Checks a problem against this solver without solving: returns optimal when valid, else
  /// invalid_input with the fault filled in (also done by every solve).
  [[nodiscard]] SolveStatus validate(const ProblemView& problem,
                                     Fault* fault = nullptr) const noexcept;

  class Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace baton::qp
