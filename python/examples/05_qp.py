"""05 — baton's QP solver on numpy data: a weighted least-squares problem with a box and one
inequality row, solved and checked against its KKT conditions; an infeasible pair of hard rows
reports the row at fault.

Run: PYTHONPATH=build/release/python python3 python/examples/05_qp.py
"""

import numpy as np

import baton


def main():
    print(__doc__)
    qp = baton.qp
    rng = np.random.default_rng(1)
    J = rng.normal(size=(4, 3))
    b = rng.normal(size=4)
    # min ½‖J x − b‖² + ½·1e-3‖x‖²  s.t. −0.5 ≤ x ≤ 0.5, x0 + x1 + x2 ≤ 0.2
    problem = qp.Problem(J, b, mu=1e-3, lb=[-0.5] * 3, ub=[0.5] * 3,
                         A=[[1.0, 1.0, 1.0]], lA=[-qp.kInfinity], uA=[0.2])
    result = qp.solve(problem)
    print(f"{result.describe()}: x = {np.round(result.x, 6)}, objective {result.objective:.6f}")
    # KKT: H x + g = bound multipliers + Aᵀ row multipliers.
    H = J.T @ J + 1e-3 * np.eye(3)
    g = -J.T @ b
    residual = H @ result.x + g - result.bound_multiplier - result.row_multiplier[0] * np.ones(3)
    print(f"stationarity residual {np.abs(residual).max():.2e}")
    assert result.ok() and np.abs(residual).max() < 1e-9

    conflict = qp.Problem(J, b, A=[[1.0, 0.0, 0.0], [1.0, 0.0, 0.0]], lA=[1.0, -qp.kInfinity],
                          uA=[qp.kInfinity, 0.0])
    bad = qp.solve(conflict)
    print(f"conflicting rows: {bad.describe()} (status {bad.status.name}, row {bad.fault.row})")
    assert bad.status == qp.SolveStatus.infeasible


if __name__ == "__main__":
    main()
