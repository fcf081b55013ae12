"""A reaching spec written in Python (python/examples/02_reach.py) gives the same commands as the C++
one (handover::add_reaching) to 1e-12 over a whole trajectory, for the default parameters and the
paper's (linear, the axis free, no standoff)."""

import importlib.util

import numpy as np
import pytest

import baton
from conftest import SOURCE_DIR


def load_example(name):
    spec = importlib.util.spec_from_file_location(name, SOURCE_DIR / "python" / "examples" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


reach = load_example("02_reach")


def controller_for(panda, add, parameters):
    spec = baton.task.TaskSpec(panda)
    spec.add_group("reach")
    add(spec, panda.pose("panda_grasp_centre"), parameters, "reach")
    return spec, baton.control.Controller(spec)


@pytest.mark.parametrize("paper", [False, True])
@pytest.mark.parametrize("position", [(0.40, 0.15, 0.40), (0.55, 0.25, 0.35)])
def test_python_reaching_spec_equals_the_cpp_one(panda, paper, position):
    parameters = (baton.handover.ReachingParameters.paper() if paper
                  else baton.handover.ReachingParameters())
    spec_py, python = controller_for(panda, reach.add_reaching, parameters)
    spec_cpp, cpp = controller_for(panda, baton.handover.add_reaching, parameters)
    assert [r.name for r in spec_py.rows()] == [r.name for r in spec_cpp.rows()]
    q = baton.model.panda_ready_configuration()
    rod = reach.rod_pose(position)
    start = panda.link_pose("panda_grasp_centre", q)
    for c in (python, cpp):
        reach.set_reach_inputs(c, start, rod)
        c.reset()
    largest = 0.0
    moved = 0.0
    for k in range(2000):
        t = k * 1e-3
        assert python.update(q, t) == cpp.update(q, t)
        a, b = python.command(), cpp.command()
        largest = max(largest, np.abs(a - b).max())
        moved = max(moved, np.abs(b).max())
        q = q + b * 1e-3
    assert largest <= 1e-12
    assert moved > 0.1  # the commands compared are those of a real reach


def test_a_different_spec_gives_different_commands(panda):
    # The comparison can fail: another gain in the Python spec changes the commands.
    changed = baton.handover.ReachingParameters()
    changed.gain_translation = 2.5
    _, python = controller_for(panda, reach.add_reaching, changed)
    _, cpp = controller_for(panda, baton.handover.add_reaching,
                            baton.handover.ReachingParameters())
    q = baton.model.panda_ready_configuration()
    start = panda.link_pose("panda_grasp_centre", q)
    for c in (python, cpp):
        reach.set_reach_inputs(c, start, reach.rod_pose())
        c.reset()
    difference = 0.0
    for k in range(500):
        python.update(q, k * 1e-3)
        cpp.update(q, k * 1e-3)
        difference = max(difference, np.abs(python.command() - cpp.command()).max())
        q = q + cpp.command() * 1e-3
    assert difference > 1e-6
