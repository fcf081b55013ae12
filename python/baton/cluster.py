"""Campaigns and parameter sweeps on a Dask distributed cluster (docs/python.md).

A campaign is split into shards (`baton campaign --shard K/N`), each shard runs as one task on a
worker, and the client merges the shards' trials.csv and summary.json exactly as `baton campaign
merge` does (the same sim.read_campaigns and sim.write_campaign): the merged outputs are
byte-identical to a single-machine run of the same campaign. Workers need only baton installed
(they load the Panda from their own baton.MODELS_DIR); what crosses the network is the campaign's
options and each shard's two output texts.

A sweep runs one such campaign per setting of the skill's parameters (a grid or a random set) and
tabulates and plots success and handover time per setting.
"""

import itertools
import json
import os
import pathlib
import tempfile
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
import yaml

from . import _baton
from .campaign import CampaignResult, setup


def _parameter_text(params):
    """(YAML text, its source name, the info.params entry) of a campaign's `params`."""
    if params is None:
        return "", "parameters", ""
    if isinstance(params, dict):
        return json.dumps(params), "<dict>", ""
    if isinstance(params, (str, os.PathLike)):
        path = os.fspath(params)
        try:
            return pathlib.Path(path).read_text(), path, path
        except OSError as e:
            raise _baton.Error(f"baton: cannot read the parameter file '{path}': {e.strerror}") from e
    raise TypeError("params: expected None, a dict of the parameter file's sections or a file "
                    f"path, got {type(params).__name__} (a handover.Parameters object cannot be "
                    "sent to workers)")


def _skill_parameters(text, source):
    """The skill's parameters as `baton campaign --params` reads them: over the defaults, with
    robot_to_human off unless the file sets it."""
    handover = _baton.handover
    if not text:
        parameters = handover.Parameters()
        parameters.robot_to_human = False
        return parameters
    parameters = handover.Parameters.from_yaml(text, source)
    try:
        root = yaml.safe_load(text)
    except yaml.YAMLError:
        root = None
    if not (isinstance(root, dict) and "robot_to_human" in root):
        parameters.robot_to_human = False
    return parameters


@lru_cache(maxsize=None)
def _panda():
    return _baton.model.RobotModel.panda()


def _campaign_setup(request):
    text, source, info_params = request["params"]
    return setup(request["protocol"], request["n"], request["seed"],
                 _skill_parameters(text, source), request.get("shard"),
                 request["bidirectional"], request["linear"], 1, info_params,
                 request.get("world"))


def run_shard(request):
    """One shard of a campaign on a worker: {"trials.csv": text, "summary.json": text}, the files
    `baton campaign --shard K/N` writes. `request` is a dict of plain values (picklable)."""
    prot, options, info = _campaign_setup(request)
    rows = _baton.sim.run_campaign(_panda(), prot, options)
    summary = _baton.sim.summarize(info, rows)
    return {"trials.csv": _baton.sim.rows_csv(rows), "summary.json": summary.to_json(options.shard)}


def _threads(client):
    return max(1, sum(client.nthreads().values()))


def _world_name(world):
    """`world` (None, a sim.WorldKind or its name) as a picklable name or None."""
    return world.name if isinstance(world, _baton.sim.WorldKind) else world


def _request(protocol, n, seed, params, bidirectional, linear, world):
    request = {"protocol": os.fspath(protocol), "n": n, "seed": seed,
               "params": _parameter_text(params), "bidirectional": bidirectional,
               "linear": linear, "world": _world_name(world)}
    _, _, info = _campaign_setup(request)  # bad options fail here, before any task is sent
    return request, info.offers


def _submit(client, request, offers, shards):
    count = max(1, min(shards, offers))
    futures = []
    for k in range(1, count + 1):
        futures.append(client.submit(run_shard, dict(request, shard=f"{k}/{count}"), pure=False))
    return futures


def _merge(outputs, out):
    """Writes each shard's outputs into out/shards/K-of-N/ and merges them into out/ as
    `baton campaign merge out/shards/* --out out` does; the CampaignResult."""
    count = len(outputs)
    dirs = []
    for k, files in enumerate(outputs, start=1):
        folder = pathlib.Path(out) / "shards" / f"{k}-of-{count}"
        folder.mkdir(parents=True, exist_ok=True)
        for name, text in files.items():
            (folder / name).write_text(text)
        dirs.append(str(folder))
    info, rows = _baton.sim.read_campaigns(dirs)
    summary = _baton.sim.write_campaign(str(out), info, rows)
    return CampaignResult(info, rows, summary)


def _merge_into(outputs, out):
    if out is not None:
        return _merge(outputs, out)
    with tempfile.TemporaryDirectory(prefix="baton-campaign-") as tmp:
        return _merge(outputs, tmp)


def campaign(client, protocol="paper28", n=None, seed=1, params=None, shards=None,
             bidirectional=False, linear=False, out=None, world=None):
    """Runs a campaign as `baton campaign --protocol PROTOCOL [--n N] --seed SEED [--params FILE]
    [--bidirectional] [--linear] [--world WORLD]` on the Dask cluster of `client` (a
    distributed.Client), split into `shards` tasks (default: one per worker thread, at most one
    per trial). world: None (the protocol's), a sim.WorldKind or "kinematic"/"mujoco" (physics
    campaigns are where a cluster pays: a MuJoCo paper28 trial costs ≈ 9× a kinematic one,
    docs/python.md).

    params: None (the defaults, robot_to_human off), a parameter file's path (read here, sent as
    text; summary.json names it, as the CLI's does) or a dict of its sections
    ({"reaching": {"speed": 0.3}}); robot_to_human is off unless they set it or `bidirectional`.
    out: the folder for trials.csv and summary.json (and the shards' in out/shards/); None keeps
    nothing on disk. Returns a CampaignResult; raises baton.Error for bad options before any task
    runs.
    """
    request, offers = _request(protocol, n, seed, params, bidirectional, linear, world)
    futures = _submit(client, request, offers, shards if shards else _threads(client))
    return _merge_into(client.gather(futures), out)


# Parameter sweeps.


def grid(axes):
    """Every combination of the values of `axes` ({"reaching.speed": [0.3, 0.4], ...}, keys as
    `section.key` of the parameter file): a list of settings {"reaching.speed": 0.3, ...}."""
    keys = list(axes)
    return [dict(zip(keys, values)) for values in itertools.product(*(axes[k] for k in keys))]


def random_settings(ranges, count, seed=1):
    """`count` settings drawn uniformly from `ranges` ({"reaching.speed": (0.2, 0.6), ...}) with
    numpy's default generator seeded with `seed` (the same settings for the same seed)."""
    rng = np.random.default_rng(seed)
    return [{k: float(rng.uniform(lo, hi)) for k, (lo, hi) in ranges.items()}
            for _ in range(count)]


def sections(setting, base=None):
    """A setting {"reaching.speed": 0.3} as the parameter file's sections over `base`
    ({"reaching": {"speed": 0.3}}); a key without a dot is a top-level one (robot_to_human)."""
    result = json.loads(json.dumps(base or {}))
    for key, value in setting.items():
        section, _, name = key.rpartition(".")
        target = result.setdefault(section, {}) if section else result
        target[name] = value.item() if isinstance(value, np.generic) else value
    return result


@dataclass
class SweepPoint:
    """One setting of a sweep, its parameter file and its campaign's result."""

    setting: dict
    params_file: str
    result: CampaignResult = field(repr=False)

    def row(self):
        """The setting and its outcome as one flat dict (a row of sweep.csv)."""
        s = self.result.summary
        ht = s.to_dict()["handover_time_s"]
        row = dict(self.setting)
        row.update({"trials": s.trials, "successes": s.successes, "excluded": s.excluded,
                    "success_rate": s.success_rate, "handover_time_median_s": ht["median"],
                    "handover_time_mean_s": ht["mean"], "handover_time_std_s": ht["std"]})
        return row


def sweep(client, settings, out, protocol="paper28", n=None, seed=1, base=None, shards=None,
          bidirectional=False, linear=False, world=None):
    """One campaign per setting on the cluster of `client`, all shards of all settings in flight
    at once. Setting i's parameters (`base` with the setting over it) are written to
    out/setting-ii/params.yaml and its campaign to out/setting-ii/ (trials.csv, summary.json naming
    that file): `baton campaign --params out/setting-ii/params.yaml` with the same options
    reproduces it byte for byte. shards: per setting (default: the worker threads shared out over
    the settings). Writes out/sweep.csv (sweep_table's rows); returns the SweepPoints."""
    if not settings:
        raise ValueError("settings: no setting to run")
    out = pathlib.Path(out)
    if shards is None:
        shards = -(-_threads(client) // len(settings))
    pending = []
    for i, setting in enumerate(settings):
        folder = out / f"setting-{i:02d}"
        folder.mkdir(parents=True, exist_ok=True)
        params_file = folder / "params.yaml"
        params_file.write_text(yaml.safe_dump(sections(setting, base), sort_keys=False))
        request, offers = _request(protocol, n, seed, str(params_file), bidirectional, linear,
                                   world)
        pending.append((setting, str(params_file), folder, _submit(client, request, offers, shards)))
    points = [SweepPoint(setting, params_file, _merge(client.gather(futures), folder))
              for setting, params_file, folder, futures in pending]
    write_table(out / "sweep.csv", points)
    return points


def sweep_table(points):
    """The sweep's rows (SweepPoint.row()): the setting, trials, successes, success rate and the
    handover time's median, mean and std [s] over the successful trials."""
    return [p.row() for p in points]


def _csv_value(value):
    if value is None:
        return ""
    if isinstance(value, float):
        return repr(value)
    return str(value)


def write_table(file, points):
    """Writes sweep_table(points) as CSV (numbers in the shortest form that reads back exactly)."""
    rows = sweep_table(points)
    columns = list(rows[0])
    lines = [",".join(columns)]
    for row in rows:
        lines.append(",".join(_csv_value(row[c]) for c in columns))
    pathlib.Path(file).write_text("\n".join(lines) + "\n")


def plot_sweep(points, file, title=None):
    """A matplotlib figure of the sweep (PNG, or what `file`'s suffix says): the success rate per
    setting (bars) and the handover times of its successful trials (box plots)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    labels = ["\n".join(f"{k.rpartition('.')[2]}={v:.3g}" if isinstance(v, float)
                        else f"{k.rpartition('.')[2]}={v}" for k, v in p.setting.items())
              for p in points]
    x = np.arange(len(points))
    fig, (top, bottom) = plt.subplots(2, 1, sharex=True,
                                      figsize=(max(6.0, 0.9 * len(points) + 2.0), 6.5))
    top.bar(x, [100.0 * p.result.summary.success_rate for p in points], color="#1f77b4")
    top.set_ylabel("success [%]")
    top.set_ylim(0, 100)
    times = [[r.handover_time_s for r in p.result.rows if r.success and r.handover_time_s is not None]
             for p in points]
    bottom.boxplot([t if t else [np.nan] for t in times], positions=x, widths=0.6)
    bottom.set_ylabel("handover time [s]")
    bottom.set_xticks(x)
    bottom.set_xticklabels(labels, fontsize=8)
    if title:
        top.set_title(title)
    fig.tight_layout()
    fig.savefig(file, dpi=100)
    plt.close(fig)
