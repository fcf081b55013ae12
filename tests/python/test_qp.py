"""The QP solver on numpy data."""

import numpy as np
import pytest

import baton

qp = baton.qp


def test_box_and_row_constrained_least_squares_satisfies_kkt():
    rng = np.random.default_rng(7)
    for _ in range(20):
        n, m = 5, 7
        J = rng.normal(size=(m, n))
        b = rng.normal(size=m)
        w = rng.uniform(0.5, 2.0, m)
        A = rng.normal(size=(2, n))
        problem = qp.Problem(J, b, w=w, mu=1e-3, lb=-0.3 * np.ones(n), ub=0.3 * np.ones(n),
                             A=A, lA=[-0.1, -qp.kInfinity], uA=[0.1, 0.2])
        r = qp.solve(problem)
        assert r.ok(), r.describe()
        H = J.T @ np.diag(w) @ J + 1e-3 * np.eye(n)
        g = -J.T @ (w * b)
        assert np.allclose(H @ r.x + g, r.bound_multiplier + A.T @ r.row_multiplier, atol=1e-9)
        assert np.all(r.x >= -0.3 - 1e-12) and np.all(r.x <= 0.3 + 1e-12)
        assert r.soft_residual.shape == (m,)
        assert np.allclose(r.soft_residual, J @ r.x - b)


def test_equalities_warm_start_and_infeasibility():
    J = np.eye(3)
    b = np.array([1.0, 2.0, 3.0])
    solver = qp.Solver(qp.Dimensions(3, 3, 2))
    p = qp.Problem(J, b, A=[[1.0, 1.0, 1.0]], lA=[1.0], uA=[1.0], ne=1)
    r = solver.solve(p)
    assert r.ok() and r.x.sum() == pytest.approx(1.0, abs=1e-12)
    assert np.allclose(r.x, b - (b.sum() - 1.0) / 3.0)
    assert solver.solve_warm(p).iterations <= r.iterations
    bad = qp.Problem(J, b, A=[[1, 0, 0], [1, 0, 0]], lA=[1.0, -qp.kInfinity],
                     uA=[qp.kInfinity, 0.0])
    r = solver.solve(bad)
    assert r.status == qp.SolveStatus.infeasible
    assert r.fault.reason == qp.FaultReason.conflicting_constraint
    assert qp.to_string(r.status) == "hard constraints are infeasible"
    assert qp.to_string(r.fault.reason) == "conflicts with the active hard constraints"
    assert r.fault.row in (0, 1)
    assert "infeasible" in r.describe()


def test_bad_problems_are_rejected_with_the_field():
    with pytest.raises(ValueError, match=r"b: expected shape \(2,\), got \(3,\)"):
        qp.Problem(np.eye(2), [1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match=r"A: expected shape \(n, 2\)"):
        qp.Problem(np.eye(2), [1.0, 2.0], A=np.eye(3))
    with pytest.raises(ValueError, match="ne"):
        qp.Problem(np.eye(2), [1.0, 2.0], ne=1)
    r = qp.solve(qp.Problem(np.eye(2), [np.nan, 0.0]))
    assert r.status == qp.SolveStatus.invalid_input
    assert r.fault.field == qp.Field.b and r.fault.row == 0
    with pytest.raises(baton.Error):
        qp.Solver(qp.Dimensions(0))


def test_instance_files_solve_to_their_reference(panda):
    import glob
    import os
    files = sorted(glob.glob(os.path.join(baton.MODELS_DIR, "qp", "*.txt.gz")))
    assert files
    f = qp.read_instance_file(files[0])
    for inst in f.instances[:20]:
        r = qp.solve(inst.problem)
        assert r.ok()
        assert r.objective == pytest.approx(inst.fref, rel=1e-9, abs=1e-12)
