"""02 — the paper's reaching (eq. 5–8), written in Python: the grasp centre follows a
minimum-jerk set point to a tilted rod; only the rotation about x and y of the rod frame {obj} is
constrained (the rod is symmetric about its axis z), with a low-weight row that keeps the rotation
about the axis on the planned goal. The spec is compiled once; each cycle runs in C++.

Run: PYTHONPATH=build/release/python python3 python/examples/02_reach.py
"""

import math

import numpy as np

import baton
from baton import expr as E


def add_reaching(spec, tool, p, group):
    """The reaching phase of handover::add_reaching (src/handover/phases.cpp), in Python."""
    inputs = baton.handover.ReachingInputs
    start = E.input_frame(inputs.start)
    goal = E.input_frame(inputs.goal)
    R_obj = E.input_rotation(inputs.object)
    t0 = E.input_scalar(inputs.t0)
    duration = E.input_scalar(inputs.duration)

    def profile(t, t0, T):
        if p.profile == baton.handover.Profile.minimum_jerk:
            return E.min_jerk(t, t0, T)
        return E.clamp((t - t0) / T, 0.0, 1.0)

    if p.standoff > 0.0:
        # Two segments: start → pre-grasp (turning), then pre-grasp → goal along x of the goal.
        turn = (1.0 - p.approach_share) * duration
        s1 = profile(spec.time(), t0, turn)
        s2 = profile(spec.time(), t0 + turn, p.approach_share * duration)
        approach = p.standoff * E.x_axis(E.rotation(goal))
        p_traj = E.lerp(E.origin(start), E.origin(goal) - approach, s1) + s2 * approach
        R_traj = E.slerp(E.rotation(start), E.rotation(goal), s1)
    else:
        s = profile(spec.time(), t0, duration)
        p_traj = E.lerp(E.origin(start), E.origin(goal), s)
        R_traj = E.slerp(E.rotation(start), E.rotation(goal), s)

    # eq. 5: the tool's position follows the set point.
    spec.add_target("reach.position", E.origin(tool) - p_traj,
                    {"gain": p.gain_translation, "weight": p.weight_translation, "group": group})
    # eq. 6–8: the rotation error in {traj}, taken to {obj}; its z (the rod's axis) left free.
    omega_error = E.log(E.inverse(R_traj) * E.rotation(tool))
    omega_error_obj = E.inverse(R_obj) * (R_traj * omega_error)
    spec.add_target("reach.rotation", omega_error_obj,
                    {"gain": p.gain_rotation, "weight": p.weight_rotation, "group": group},
                    components=(True, True, False))
    if p.weight_axis_rotation > 0.0:
        spec.add_group(group + ".axis", True)
        spec.add_target("reach.axis_rotation", omega_error_obj,
                        {"gain": p.gain_rotation, "weight": p.weight_axis_rotation,
                         "group": group + ".axis"},
                        components=(False, False, True))


def rod_pose(position=(0.40, 0.15, 0.40)):
    """{obj}: on the rod's axis (z along it), tilted 0.6 rad about (1, 0.5, 0), at `position`.

    (examples/13_reaching_a_rod.cpp puts it at (0.55, 0.25, 0.35) with the paper's straight-line
    set point; with the default pre-grasp standoff the Panda stretches there into a near-singular
    configuration and stops about 7 cm short, in C++ as in Python.)
    """
    axis = np.array([1.0, 0.5, 0.0]) / math.hypot(1.0, 0.5)
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    R = np.eye(3) + math.sin(0.6) * K + (1 - math.cos(0.6)) * K @ K
    return baton.expr.Frame(R, position)


def set_reach_inputs(controller, start, rod, duration=1.5):
    inputs = baton.handover.ReachingInputs
    goal_R = baton.handover.closest_symmetric_rotation(rod.R, start.R)
    controller.set_input(controller.input_frame(inputs.start), start)
    controller.set_input(controller.input_frame(inputs.goal), baton.expr.Frame(goal_R, rod.p))
    controller.set_input(controller.input_rotation(inputs.object), rod.R)
    controller.set_input(controller.input_scalar(inputs.t0), 0.0)
    controller.set_input(controller.input_scalar(inputs.duration), duration)


def main():
    print(__doc__)
    panda = baton.model.RobotModel.panda()
    tool = panda.pose("panda_grasp_centre")
    spec = baton.task.TaskSpec(panda)
    spec.add_group("reach")
    add_reaching(spec, tool, baton.handover.ReachingParameters(), "reach")
    controller = baton.control.Controller(spec)

    q = baton.model.panda_ready_configuration()
    start = panda.link_pose("panda_grasp_centre", q)
    rod = rod_pose()
    set_reach_inputs(controller, start, rod)
    controller.reset()

    print("  t [s]   distance to rod [m]   angle between z_tf and rod axis [deg]   status")
    for step in range(2501):
        t = step * 1e-3
        status = controller.update(q, t)
        q = q + controller.command() * 1e-3  # a kinematic robot: ideal velocity tracking
        if step % 250 == 0:
            tf = panda.link_pose("panda_grasp_centre", q)
            angle = math.degrees(math.acos(np.clip(tf.R[:, 2] @ rod.R[:, 2], -1, 1)))
            print(f"  {t:5.2f}   {np.linalg.norm(tf.p - rod.p):19.4f}   {angle:38.2f}   {status.name}")
    tf = panda.link_pose("panda_grasp_centre", q)
    distance = np.linalg.norm(tf.p - rod.p)
    angle = math.degrees(math.acos(np.clip(tf.R[:, 2] @ rod.R[:, 2], -1, 1)))
    print(f"\nreached: {distance * 1000:.2f} mm from the rod's centre, z_tf {angle:.2f}° off its axis")
    assert distance < 0.005 and angle < 1.0, "the reach did not reach the rod"


if __name__ == "__main__":
    main()
