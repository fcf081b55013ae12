"""TaskSpec with every constraint form, monitors and groups; the Controller from Python."""

import gc

import numpy as np
import pytest

import baton
from baton import expr as E


def full_spec(panda):
    """One constraint of every form, a feature, a joint box, monitors and groups."""
    tool = panda.pose("panda_grasp_centre")
    p = E.origin(tool)
    spec = baton.task.TaskSpec(panda)
    spec.add_group("reach")
    spec.add_group("push", False)
    goal = E.input_vector("goal")
    spec.add_target("position", p - goal, {"gain": 2.0, "group": "reach"})
    spec.add_target("yaw", E.z(E.log(E.rotation(tool))), baton.task.ConstraintOptions(gain=1.0),
                    target=0.1)
    spec.add_bounds("height", E.z(p), 0.1, 1.0, {"gain": 5.0, "hard": True})
    force = E.input_vector("force")
    spec.add_measurement("admittance", p, force / 200.0, {"gain": 1.0, "group": "push"})
    spec.add_measurement("twist", E.rotation(tool), E.input_vector("moment"),
                         {"group": "push"})
    spec.add_measurement("lift", E.z(p), E.z(force) / 100.0, {"group": "push"})
    angle = spec.add_feature("angle", 0.5, -1.0, 1.0, 0.2)
    spec.add_target("feature", E.x(p) - 0.4 - 0.01 * angle, {"weight": 0.1})
    spec.add_joint_box("slow", -0.5 * np.ones(7), 0.5 * np.ones(7), "reach")
    spec.add_monitor("close", E.norm(p - goal), 0.05, baton.task.Crossing.falling)
    return spec


def test_every_constraint_form_compiles_and_runs(panda):
    spec = full_spec(panda)
    names = [c.name for c in spec.constraints()]
    assert names == ["position", "yaw", "height", "admittance", "twist", "lift", "feature"]
    assert [r.name for r in spec.rows()][:3] == ["position.x", "position.y", "position.z"]
    assert spec.rows()[3].target == pytest.approx(0.1)
    assert spec.constraints()[2].options.hard
    controller = baton.control.Controller(spec)
    q = baton.model.panda_ready_configuration()
    start = panda.link_pose("panda_grasp_centre", q).p
    goal = controller.input_vector("goal")
    controller.set_input(goal, start + [0.1, 0.0, 0.0])
    controller.set_input("force", [0.0, 0.0, 0.0])
    controller.set_input("moment", np.zeros(3))
    controller.reset()
    events = []
    for k in range(3000):
        status = controller.update(q, k * 1e-3)
        assert status == baton.control.Status.ok
        qd = controller.command()
        # The joint box, within what the jerk limit lets the limit box brake (docs/control.md).
        assert qd.shape == (7,) and np.all(np.abs(qd) <= 0.51)
        q = q + qd * 1e-3
        events += controller.diagnostics().event_names
    assert events == ["close"]
    assert np.linalg.norm(panda.link_pose("panda_grasp_centre", q).p - start - [0.1, 0, 0]) < 0.03
    assert controller.feature_values().shape == (1,)
    d = controller.diagnostics()
    assert d.row_active[spec.rows().__len__() - 1]
    assert not d.row_active[[r.name for r in spec.rows()].index("admittance.x")]
    controller.set_group_active("push", True)
    controller.set_input("force", [0.0, 0.0, 20.0])
    controller.update(q, 3.0)
    assert controller.group_active("push")
    assert controller.diagnostics().row_active[[r.name for r in spec.rows()].index("lift")]


def test_a_hard_conflict_names_the_constraint(panda):
    spec = baton.task.TaskSpec(panda)
    z = E.z(E.origin(panda.pose("panda_grasp_centre")))
    spec.add_target("up", z, {"gain": 10.0, "hard": True}, target=2.0)
    spec.add_target("down", z, {"gain": 10.0, "hard": True}, target=-1.0)
    controller = baton.control.Controller(spec)
    controller.reset()
    status = controller.update(baton.model.panda_ready_configuration(), 0.0)
    assert status == baton.control.Status.hard_conflict
    d = controller.diagnostics()
    assert d.fault_constraint in ("up", "down")
    assert d.fault_row_name == d.fault_constraint
    assert np.all(np.isfinite(controller.command()))


def test_bad_inputs_are_reported_never_a_crash(panda):
    spec = full_spec(panda)
    controller = baton.control.Controller(spec)
    controller.reset()
    q = baton.model.panda_ready_configuration()
    with pytest.raises(ValueError, match=r"q: expected shape \(7,\)"):
        controller.update(q[:6], 0.0)
    with pytest.raises(ValueError, match=r"value: expected shape \(3,\)"):
        controller.set_input(controller.input_vector("goal"), [1.0, 2.0])
    with pytest.raises(baton.Error, match="nope"):
        controller.set_input("nope", 1.0)
    with pytest.raises(baton.Error, match="nope"):
        controller.group("nope")
    controller.set_input("goal", [np.nan, 0.0, 0.0])
    assert controller.update(q, 0.0) == baton.control.Status.invalid_input
    assert controller.diagnostics().fault_input == "goal"
    controller.set_input("goal", [0.5, 0.0, 0.5])
    bad_q = q.copy()
    bad_q[2] = np.inf
    assert controller.update(bad_q, 0.001) == baton.control.Status.invalid_input
    assert controller.diagnostics().fault_input == "q"
    assert controller.diagnostics().fault_joint == 2
    assert np.all(np.isfinite(controller.command()))
    with pytest.raises(baton.Error, match="dt"):
        baton.control.Controller(spec, baton.control.ControllerSettings(dt=1.0))


def test_the_controller_keeps_its_spec_and_model_alive(panda):
    model = baton.model.RobotModel.panda()
    spec = baton.task.TaskSpec(model)
    tool = model.pose("panda_grasp_centre")
    spec.add_target("position", E.origin(tool) - E.input_vector("goal"), {"gain": 2.0})
    controller = baton.control.Controller(spec)
    del spec, model, tool
    gc.collect()
    q = baton.model.panda_ready_configuration()
    goal = panda.link_pose("panda_grasp_centre", q).p + [0.05, 0.05, -0.05]
    controller.set_input("goal", goal)
    controller.reset()
    for k in range(4000):
        assert controller.update(q, k * 1e-3) == baton.control.Status.ok
        q = q + controller.command() * 1e-3
    assert np.linalg.norm(panda.link_pose("panda_grasp_centre", q).p - goal) < 1e-3
    assert controller.spec().robot().num_joints() == 7
    assert [c.name for c in controller.spec().constraints()] == ["position"]
