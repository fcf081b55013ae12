#pragma once
// The QP of one control cycle: dimensions (the solver's capacity) and the problem data, as a
// non-owning view (per cycle) or an owning container (setup, instance files).

#include <limits>
#include <span>
#include <vector>

namespace baton::qp {

/// "No bound on this side": the one unbounded value across layers (task::kUnbounded is the same
/// +inf). −kUnbounded is accepted as a lower side, +kUnbounded as an upper side.
inline constexpr double kUnbounded = std::numeric_limits<double>::infinity();
/// A side (lb, ub, lA, uA, lE, uE) with magnitude ≥ kInfinity is absent, kUnbounded included; the
/// finite threshold is the instance files' convention (±1e20).
inline constexpr double kInfinity = 1e20;
/// Largest magnitude accepted in J, b, w, wq, μ and A (lb, ub, lA, uA: any finite value; beyond
/// kInfinity a side is absent). Larger finite values are rejected as invalid_input / out_of_range:
/// no control problem means them, and they are where overflow starts (w·‖j‖² ≤ 1e450 overflows).
inline constexpr double kMaxMagnitude = 1e150;
/// Regularisation attempts before a solve gives up with numerical_failure / not_factorizable: δ
/// grows ×100 per attempt from Settings::regularization·max(1, max diag H), so the last is 1e16
/// times the first.
inline constexpr int kMaxRegularizationSteps = 9;

/// Capacity of a solver, fixed at construction.
struct Dimensions {
  int n = 0;              ///< number of variables (exact: every problem has this n)
  int m_soft_max = 0;     ///< maximum number of soft rows (rows of J)
  int m_general_max = 0;  ///< maximum number of general rows (rows of A, equalities included)
  int m_elastic_max = 0;  ///< maximum number of elastic (soft inequality) rows (rows of E)
};

/// Non-owning view of one problem
///   minimize ½‖J x − b‖²_W + ½ μ ‖x‖²_Wq + ½ Σ_k wE_k dist(E_k x, [lE_k, uE_k])²
///   subject to lb ≤ x ≤ ub, lA ≤ A x ≤ uA,
/// where W = diag(w), Wq = diag(wq) and the first ne rows of A are equalities (lA == uA). The
/// elastic rows E are soft inequalities: the exact slack formulation lE ≤ E x − s ≤ uE with
/// ½ Σ wE s² in the objective, solved without the slack variables (docs/qp.md, "Elastic rows").
/// Matrices are row-major. The spans must stay valid during the solve call only.
struct ProblemView {
  int n = 0;                   ///< variables
  int m = 0;                   ///< soft rows
  int ne = 0;                  ///< hard equality rows (the first ne rows of A)
  int ni = 0;                  ///< general inequality rows (after the equalities)
  std::span<const double> J;   ///< soft-row Jacobian, m × n, row-major
  std::span<const double> b;   ///< soft-row targets, dim m
  std::span<const double> w;   ///< soft-row weights (diagonal of W) ≥ 0, dim m
  std::span<const double> wq;  ///< regularisation weights (diagonal of Wq) ≥ 0, dim n
  double mu = 0.0;             ///< regularisation factor μ ≥ 0
  std::span<const double> lb;  ///< lower bounds on x, dim n (≤ −kInfinity: none)
  std::span<const double> ub;  ///< upper bounds on x, dim n (≥ kInfinity: none)
  std::span<const double> A;   ///< general rows, (ne + ni) × n, row-major (may be empty)
  std::span<const double> lA;  ///< lower sides of the general rows, dim ne + ni
  std::span<const double> uA;  ///< upper sides of the general rows, dim ne + ni
  int me = 0;                  ///< elastic (soft inequality) rows
  std::span<const double> E;   ///< elastic rows, me × n, row-major (may be empty)
  std::span<const double> lE;  ///< lower sides of the elastic rows, dim me (≤ −kInfinity: none)
  std::span<const double> uE;  ///< upper sides of the elastic rows, dim me (≥ kInfinity: none)
  std::span<const double> wE;  ///< weights of the elastic rows' slacks ≥ 0, dim me

  /// Number of general rows.
  [[nodiscard]] int m_general() const noexcept { return ne + ni; }
};

/// Owning problem data (setup-time container; instance files hold these).
/// The fields mean what ProblemView's do.
struct Problem {
  int n = 0;               ///< variables
  int m = 0;               ///< soft rows
  int ne = 0;              ///< hard equality rows (the first ne rows of A)
  int ni = 0;              ///< general inequality rows (after the equalities)
  std::vector<double> J;   ///< soft-row Jacobian, m × n, row-major
  std::vector<double> b;   ///< soft-row targets, dim m
  std::vector<double> w;   ///< soft-row weights ≥ 0, dim m
  std::vector<double> wq;  ///< regularisation weights ≥ 0, dim n
  double mu = 0.0;         ///< regularisation factor μ ≥ 0
  std::vector<double> lb;  ///< lower bounds on x, dim n
  std::vector<double> ub;  ///< upper bounds on x, dim n
  std::vector<double> A;   ///< general rows, (ne + ni) × n, row-major
  std::vector<double> lA;  ///< lower sides of the general rows, dim ne + ni
  std::vector<double> uA;  ///< upper sides of the general rows, dim ne + ni
  int me = 0;              ///< elastic rows
  std::vector<double> E;   ///< elastic rows, me × n, row-major
  std::vector<double> lE;  ///< lower sides of the elastic rows, dim me
  std::vector<double> uE;  ///< upper sides of the elastic rows, dim me
  std::vector<double> wE;  ///< weights of the elastic rows' slacks ≥ 0, dim me

  /// A view of this problem (valid while *this lives and is not resized).
  [[nodiscard]] ProblemView view() const noexcept {
    return ProblemView{n, m, ne, ni, J, b, w, wq, mu, lb, ub, A, lA, uA, me, E, lE, uE, wE};
  }
};

}  // namespace baton::qp
