"""Per-cycle cost of Controller.update() called from Python against the same call's time inside
C++ (Diagnostics.time_ns, measured by the controller around its own work), for the reaching spec
(the Panda's grasp centre, default parameters) on a moving trajectory — built once by the C++
handover.add_reaching and once by the Python add_reaching of examples/02_reach.py.

Run: PYTHONPATH=build/release/python /usr/bin/python3 python/bench/bench_update.py [CYCLES]
Prints medians and p99 in microseconds.
"""

import importlib.util
import os
import statistics
import sys
import time

import numpy as np

import baton


def percentile(values, p):
    s = sorted(values)
    return s[min(len(s) - 1, int(p / 100 * len(s)))]


def python_add_reaching():
    here = os.path.dirname(os.path.abspath(__file__))
    path = os.path.join(here, "..", "..", "examples", "02_reach.py")
    spec = importlib.util.spec_from_file_location("reach", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.add_reaching


def measure(panda, add, cycles):
    spec = baton.task.TaskSpec(panda)
    spec.add_group("reach")
    add(spec, panda.pose("panda_grasp_centre"), baton.handover.ReachingParameters(), "reach")
    c = baton.control.Controller(spec)
    q0 = baton.model.panda_ready_configuration()
    start = panda.link_pose("panda_grasp_centre", q0)
    inputs = baton.handover.ReachingInputs
    goal = baton.expr.Frame(start.R, start.p + [0.1, 0.1, -0.1])
    c.set_input(c.input_frame(inputs.start), start)
    c.set_input(c.input_frame(inputs.goal), goal)
    c.set_input(c.input_rotation(inputs.object), start.R)
    c.set_input(c.input_scalar(inputs.t0), 0.0)
    c.set_input(c.input_scalar(inputs.duration), 1.0)
    update, command, perf = c.update, c.command, time.perf_counter_ns
    python_ns, cpp_ns, loop_ns = [], [], []
    for repeat in range(2):  # the first pass warms up
        c.reset()
        q = q0.copy()
        python_ns.clear(), cpp_ns.clear(), loop_ns.clear()
        for k in range(cycles):
            t = (k % 2000) * 1e-3
            if k % 2000 == 0:
                c.reset()
                q = q0.copy()
            a = perf()
            update(q, t)
            b = perf()
            q += command() * 1e-3
            e = perf()
            python_ns.append(b - a)
            loop_ns.append(e - a)
            cpp_ns.append(c.diagnostics().time_ns)
    assert np.all(np.isfinite(q))
    return python_ns, cpp_ns, loop_ns


def main():
    cycles = int(sys.argv[1]) if len(sys.argv) > 1 else 20000
    panda = baton.model.RobotModel.panda()
    for label, add in (("C++ add_reaching", baton.handover.add_reaching),
                       ("Python add_reaching", python_add_reaching())):
        report(label, cycles, *measure(panda, add, cycles))


def report(label, cycles, python_ns, cpp_ns, loop_ns):
    py_med, cpp_med = statistics.median(python_ns), statistics.median(cpp_ns)
    print(f"{label}: {cycles} cycles, the reaching spec on the Panda's grasp centre")
    print(f"update() from Python:         median {py_med / 1000:.2f} us, "
          f"p99 {percentile(python_ns, 99) / 1000:.2f} us")
    print(f"the same call inside C++:     median {cpp_med / 1000:.2f} us, "
          f"p99 {percentile(cpp_ns, 99) / 1000:.2f} us (Diagnostics.time_ns)")
    print(f"overhead of the Python call:  median {(py_med - cpp_med) / 1000:.2f} us")
    print(f"update() + command() + q update in Python: median "
          f"{statistics.median(loop_ns) / 1000:.2f} us")


if __name__ == "__main__":
    main()
