"""06 — a parameter sweep on a Dask cluster: a grid of the skill's reaching speed and contact
threshold, one campaign per setting, every campaign split into shards that run as tasks on the
cluster's workers and merged as `baton campaign merge` merges them. It prints a table of success
and handover time per setting and draws them with matplotlib (sweep.png); each setting's folder
holds its params.yaml, trials.csv and summary.json (`baton campaign --params
OUT/setting-ii/params.yaml` reproduces it byte for byte), and sweep.csv the table.

Without a scheduler address it starts a local cluster of 2 worker processes on loopback.

Run: PYTHONPATH=build/release/python python3 python/examples/06_sweep.py [OUT_DIR [SCHEDULER]]
"""

import os
import sys
import time

import distributed

from baton import cluster

PROTOCOL = "workspace"  # offers uniform over the handover envelope, every person variation
TRIALS = 24             # per setting: small, to run in seconds; use hundreds for a study
GRID = {"reaching.speed": [0.25, 0.4, 0.55], "thresholds.contact": [1.0, 2.5]}


def run(client, out):
    settings = cluster.grid(GRID)
    workers = len(client.scheduler_info()["workers"])
    print(f"{len(settings)} settings × {TRIALS} {PROTOCOL} trials on {workers} Dask worker(s)")
    start = time.perf_counter()
    points = cluster.sweep(client, settings, out, protocol=PROTOCOL, n=TRIALS, seed=1)
    print(f"ran {len(settings) * TRIALS} trials in {time.perf_counter() - start:.1f} s wall time")

    print(f"\n{'speed [m/s]':>11} {'contact [N]':>11} {'success':>12} {'median [s]':>10} "
          f"{'mean ± std [s]':>15}")
    for row in cluster.sweep_table(points):
        median = row["handover_time_median_s"]
        mean, std = row["handover_time_mean_s"], row["handover_time_std_s"]
        print(f"{row['reaching.speed']:>11.2f} {row['thresholds.contact']:>11.1f} "
              f"{row['successes']:>4}/{row['trials'] - row['excluded']:<3} "
              f"{100 * row['success_rate']:>3.0f}% {median:>10.2f} {mean:>8.2f} ± {std:.2f}")
    figure = os.path.join(out, "sweep.png")
    cluster.plot_sweep(points, figure, title=f"{PROTOCOL}, {TRIALS} trials per setting")
    print(f"\nwrote {out}/sweep.csv, {figure} and setting-00 … setting-{len(points) - 1:02d}/")
    assert len(points) == len(settings)
    assert all(p.result.summary.trials == TRIALS for p in points)
    assert os.path.getsize(figure) > 0


def main():
    print(__doc__)
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join("out", "python_sweep")
    if len(sys.argv) > 2:
        with distributed.Client(sys.argv[2]) as client:
            run(client, out)
        return
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None) as local:
        with distributed.Client(local) as client:
            run(client, out)


if __name__ == "__main__":
    main()
