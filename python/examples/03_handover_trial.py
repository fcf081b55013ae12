"""03 — a simulated bidirectional handover from Python (the paper's Fig. 7 sequence): the skill's
parameters from a dict (the keys of the YAML parameter file, docs/handover.md), one trial run with
recording on, its TrialSummary, and the recorded trial as numpy columns.

Run: PYTHONPATH=build/release/python python3 python/examples/03_handover_trial.py
"""

import os

import numpy as np

import baton


def main():
    print(__doc__)
    panda = baton.model.RobotModel.panda()
    parameters = baton.handover.Parameters.from_dict({
        "reaching": {"speed": 0.4, "profile": "minimum_jerk"},
        "passing": {"desired_force": [0.0, 0.0, 4.0]},
    })
    print(f"reaching gains: translation {parameters.reaching.gain_translation}, "
          f"rotation {parameters.reaching.gain_rotation}; F_des {parameters.passing.desired_force} N")

    trial = baton.sim.load_trial(os.path.join(baton.MODELS_DIR, "scenarios", "demo_fig7.yaml"))
    summary, recording = baton.sim.record_trial(panda, trial, parameters)

    print(f"\n{summary.scenario}: {'success' if summary.success else summary.failure}, "
          f"{summary.duration_s:.2f} s simulated in {summary.cycles} cycles")
    print("phases:")
    for tr in summary.transitions:
        print(f"  {tr.t:6.2f} s  {tr.from_state.name:17s} -> {tr.to_state.name:17s} ({tr.reason.name})")
    print(f"handover time (paper): {summary.handover_time_s:.2f} s; "
          f"give time: {summary.give_time_s:.2f} s")
    print(f"max contact force {summary.max_contact_force_n:.1f} N")

    t = recording["t"]
    distance = recording["hand_object_distance"]
    qd = np.stack([recording[f"qd{i}"] for i in range(1, 8)], axis=1)
    print(f"\nrecording: {len(t)} rows, {len(recording)} columns "
          f"(t from {t[0]:.3f} to {t[-1]:.3f} s)")
    print(f"  closest hand-object distance {distance.min() * 1000:.1f} mm, "
          f"largest joint speed {np.abs(qd).max():.2f} rad/s")
    assert summary.success, summary.failure
    assert len(t) == summary.cycles


if __name__ == "__main__":
    main()
