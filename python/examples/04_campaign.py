"""04 — an evaluation campaign from Python: the paper's 28 offers (§4.2) run with 2 worker
threads, the rows of trials.csv as Python objects, and the summary as the CLI's summary.json
(a dict), and a matplotlib figure of the offers, successes and failures (offers.png), written
with the outputs to the folder given (default out/python_campaign).

Run: PYTHONPATH=build/release/python python3 python/examples/04_campaign.py [OUT_DIR]
"""

import os
import sys

import matplotlib
import matplotlib.pyplot as plt

import baton


def main():
    print(__doc__)
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join("out", "python_campaign")
    panda = baton.model.RobotModel.panda()
    result = baton.sim.campaign(panda, "paper28", jobs=2)
    summary = result.summary.to_dict()
    print(f"protocol {summary['protocol']}: {summary['successes']}/{summary['trials']} handovers "
          f"succeeded ({100 * summary['success_rate']:.1f} % of those a robot could win)")
    ht = summary["handover_time_s"]
    print(f"handover time: median {ht['median']:.2f} s, mean {ht['mean']:.2f} ± {ht['std']:.2f} s")
    for reason, count in summary["failures_by_reason"].items():
        print(f"  {count} × {reason}")
    baton.sim.write_campaign(out, result.info, result.rows)
    print(f"wrote {out}/trials.csv and {out}/summary.json")

    matplotlib.use("Agg")  # no display needed
    fig, ax = plt.subplots(figsize=(6, 5))
    for ok, marker, label in ((True, "o", "success"), (False, "x", "failure")):
        rows = [r for r in result.rows if r.success == ok]
        ax.scatter([r.offer_position[1] for r in rows], [r.offer_position[2] for r in rows],
                   marker=marker, label=label)
    ax.invert_xaxis()  # looking out along +x from the robot, its left (+y) is on the left
    ax.set_xlabel("y [m] (+: robot's left)")
    ax.set_ylabel("z [m]")
    ax.set_title("paper28 offers seen from the robot")
    ax.legend()
    figure = os.path.join(out, "offers.png")
    fig.savefig(figure, dpi=100)
    print(f"wrote {figure}")
    assert os.path.getsize(figure) > 0
    assert summary["trials"] == 28


if __name__ == "__main__":
    main()
