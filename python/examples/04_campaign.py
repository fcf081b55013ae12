"""04 — an evaluation campaign from Python: the paper's 28 offers (§4.2) run with 2 worker
threads, the rows of trials.csv as Python objects, and the summary as the CLI's summary.json
(a dict). With matplotlib installed (python3-matplotlib) it also writes a figure of the offers,
successes and failures, to the folder given (default out/python_campaign).

Run: PYTHONPATH=build/release/python python3 python/examples/04_campaign.py [OUT_DIR]
"""

import os
import sys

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

    try:
        import matplotlib
    except ImportError:
        print("(matplotlib not installed: no figure)")
    else:
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(6, 5))
        for ok, marker, label in ((True, "o", "success"), (False, "x", "failure")):
            rows = [r for r in result.rows if r.success == ok]
            ax.scatter([r.offer_position[1] for r in rows], [r.offer_position[2] for r in rows],
                       marker=marker, label=label)
        ax.set_xlabel("y [m] (robot's left)")
        ax.set_ylabel("z [m]")
        ax.set_title("paper28 offers seen from the robot")
        ax.legend()
        fig.savefig(os.path.join(out, "offers.png"), dpi=100)
        print(f"wrote {out}/offers.png")
    assert summary["trials"] == 28


if __name__ == "__main__":
    main()
