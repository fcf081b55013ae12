"""Robot models (poses, Jacobians as numpy arrays) and expressions with operators and plans."""

import math

import numpy as np
import pytest

import baton
from baton import expr as E


def test_panda_model_and_ready_pose(panda):
    assert panda.num_joints() == 7
    assert [j.name for j in panda.joints()] == [f"panda_joint{i}" for i in range(1, 8)]
    assert panda.jerk_limits().shape == (7,)
    assert np.all(panda.position_lower() < panda.position_upper())
    q = baton.model.panda_ready_configuration()
    flange = panda.link_pose("panda_link8", q)
    assert np.allclose(flange.p, [0.3069, 0.0, 0.5903], atol=1e-4)
    assert np.allclose(flange.R[:, 2], [0, 0, -1], atol=1e-9)  # pointing down
    poses = panda.forward_kinematics(q)
    assert len(poses) == panda.num_links()
    assert np.allclose(poses[panda.link_index("panda_link8")].p, flange.p)


def test_jacobian_matches_finite_differences(panda):
    rng = np.random.default_rng(3)
    q = baton.model.panda_ready_configuration() + rng.uniform(-0.3, 0.3, 7)
    J = panda.jacobian("panda_grasp_centre", q)
    assert J.shape == (6, 7)
    h = 1e-6
    for i in range(7):
        dq = np.zeros(7)
        dq[i] = h
        plus = panda.link_pose("panda_grasp_centre", q + dq)
        minus = panda.link_pose("panda_grasp_centre", q - dq)
        assert np.allclose((plus.p - minus.p) / (2 * h), J[:3, i], atol=1e-7)
        dR = (plus.R - minus.R) / (2 * h) @ panda.link_pose("panda_grasp_centre", q).R.T
        omega = np.array([dR[2, 1], dR[0, 2], dR[1, 0]])
        assert np.allclose(omega, J[3:, i], atol=1e-6)


def test_expression_operators_and_plan_derivatives():
    a = E.variable("a", E.VariableKind.joint)
    b = E.variable("b", E.VariableKind.joint)
    s = 2.0 * a * b - a / b + 1 - E.sin(a) + abs(b) + E.sqrt(E.square(a))
    v = E.vector(a, b, 1.0)
    w = s * v + 3.0 * v - v / 2.0 - (-v)
    R = E.rot_z(a) * E.rot_x(b)
    F = E.frame(R, w) * E.frame(E.vector(0.0, 0.0, 0.1))
    d = E.dot(E.cross(v, w), E.normalized(v)) + E.norm(E.log(R)) + E.z(E.origin(F))
    builder = E.PlanBuilder([a, b])
    out_s, out_v, out_R, out_d = builder.add(s), builder.add(w), builder.add(R), builder.add(d)
    plan = builder.compile()

    def values(x):
        plan.set_variables(x)
        plan.evaluate()
        return plan.value(out_s), plan.value(out_v), plan.value(out_R), plan.value(out_d)

    x = np.array([0.3, 0.7])
    sv, wv, Rv, dv = values(x)
    a0, b0 = x
    assert sv == pytest.approx(2 * a0 * b0 - a0 / b0 + 1 - math.sin(a0) + b0 + a0, abs=1e-14)
    assert np.allclose(Rv[:, 0], [math.cos(a0), math.sin(a0), 0])
    J = plan.jacobian(out_d)
    h = 1e-6
    for i in range(2):
        e = np.zeros(2)
        e[i] = h
        fd = (values(x + e)[3] - values(x - e)[3]) / (2 * h)
        assert fd == pytest.approx(J[0, i], abs=1e-7)
    assert plan.jacobian(out_v).shape == (3, 2)


def test_inputs_time_and_constants():
    t = E.variable("t", E.VariableKind.time)
    goal = E.input_vector("goal")
    frame_in = E.input_frame("F")
    e = E.norm(goal - E.constant([1.0, 2.0, 2.0])) * E.min_jerk(t, 0.0, 1.0) + \
        E.x(E.origin(frame_in))
    builder = E.PlanBuilder([t])
    out = builder.add(e)
    plan = builder.compile()
    plan.set_input("goal", [1.0, 2.0, 5.0])
    plan.set_input("F", E.Frame(np.eye(3), [0.5, 0, 0]))
    plan.set_variables([1.0])
    plan.evaluate()
    assert plan.value(out) == pytest.approx(3.5)
    with pytest.raises(KeyError):
        plan.set_input("nope", 1.0)
    with pytest.raises(baton.Error, match="zero"):
        E.rot_axis([0, 0, 0], t)
    assert isinstance(E.constant(np.eye(3)), E.RotationExpr)
    assert isinstance(E.constant(E.Frame()), E.FrameExpr)


def test_the_panda_carries_its_robot_description(panda):
    d = panda.description()
    assert (d.flange, d.hand, d.tool) == ("panda_link8", "panda_hand", "panda_grasp_centre")
    assert d.never_collides("panda_link3", "panda_link1")
    assert ("panda_link5", "panda_hand") in d.avoid_self
    assert np.allclose(d.ready, baton.model.panda_ready_configuration())
    bare = baton.model.RobotModel.from_strings("<robot name='r'><link name='a'/></robot>",
                                               "joints: {}\n")
    assert not bare.has_description()
    with pytest.raises(Exception, match="has no robot description"):
        bare.description()
