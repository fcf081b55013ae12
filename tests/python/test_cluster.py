"""Campaigns and sweeps on a Dask LocalCluster of 2 worker processes on loopback: the merged
outputs are byte-identical to a single-machine run's (the CLI's, unsharded)."""

import filecmp
import subprocess

import pytest

import baton
from baton import cluster
from conftest import BINARY_DIR

distributed = pytest.importorskip("distributed")
# distributed 2022.12 with Debian's tornado: a deprecation inside LocalCluster, not ours.
pytestmark = pytest.mark.filterwarnings("ignore:make_current is deprecated:DeprecationWarning")

CLI = BINARY_DIR / "bin" / "baton"


@pytest.fixture(scope="module")
def client():
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None) as local:
        with distributed.Client(local) as c:
            yield c


def cli_campaign(out, *options):
    subprocess.run([str(CLI), "campaign", *options, "--out", str(out), "--no-figures"],
                   check=True, stdout=subprocess.DEVNULL)


def same_outputs(a, b):
    return all(filecmp.cmp(a / f, b / f, shallow=False) for f in ("trials.csv", "summary.json"))


def test_a_campaign_on_two_workers_equals_the_single_machine_run(tmp_path, client):
    assert len(client.scheduler_info()["workers"]) == 2
    single = tmp_path / "single"
    cli_campaign(single, "--protocol", "random", "--n", "10", "--seed", "5")
    dask_out = tmp_path / "dask"
    with distributed.get_task_stream(client) as stream:
        result = cluster.campaign(client, "random", n=10, seed=5, shards=4, out=dask_out)
    assert len({task["worker"] for task in stream.data}) == 2  # the shards ran on both workers
    assert same_outputs(single, dask_out)
    assert [r.index for r in result.rows] == list(range(10))
    assert result.summary.trials == 10
    # The shards' folders merge with the CLI as well.
    shards = sorted((dask_out / "shards").iterdir())
    assert [s.name for s in shards] == ["1-of-4", "2-of-4", "3-of-4", "4-of-4"]
    merged = tmp_path / "merged"
    subprocess.run([str(CLI), "campaign", "merge", *map(str, shards), "--out", str(merged),
                    "--no-figures"], check=True, stdout=subprocess.DEVNULL)
    assert same_outputs(single, merged)
    # Another seed gives other outputs (the comparison can fail).
    other = tmp_path / "other"
    cluster.campaign(client, "random", n=10, seed=6, shards=2, out=other)
    assert not filecmp.cmp(single / "trials.csv", other / "trials.csv", shallow=False)


def test_a_parameter_file_and_a_bidirectional_campaign_equal_the_clis(tmp_path, client):
    params = tmp_path / "params.yaml"
    params.write_text("reaching:\n  speed: 0.3\nthresholds:\n  contact: 1.5\n")
    single = tmp_path / "single"
    cli_campaign(single, "--protocol", "paper28", "--n", "4", "--params", str(params),
                 "--bidirectional")
    dask_out = tmp_path / "dask"
    cluster.campaign(client, "paper28", n=4, params=str(params), bidirectional=True,
                     out=dask_out)
    assert same_outputs(single, dask_out)


@pytest.mark.skipif(not baton.sim.has_mujoco, reason="built without MuJoCo")
def test_a_physics_campaign_on_two_workers_equals_the_clis(tmp_path, client):
    single = tmp_path / "single"
    cli_campaign(single, "--protocol", "paper28", "--n", "4", "--world", "mujoco")
    dask_out = tmp_path / "dask"
    result = cluster.campaign(client, "paper28", n=4, shards=2, out=dask_out,
                              world=baton.sim.WorldKind.mujoco)
    assert result.info.world == "mujoco"
    assert same_outputs(single, dask_out)


def test_bad_options_raise_before_any_task(client):
    with pytest.raises(baton.Error, match="nope"):
        cluster.campaign(client, "nope")
    with pytest.raises(baton.Error, match="speeed"):
        cluster.campaign(client, "paper28", n=2, params={"reaching": {"speeed": 1}})
    with pytest.raises(TypeError, match="params"):
        cluster.campaign(client, "paper28", n=2, params=baton.handover.Parameters())


def test_settings_grid_and_random():
    g = cluster.grid({"reaching.speed": [0.3, 0.5], "thresholds.contact": [1.0, 2.0, 3.0]})
    assert len(g) == 6 and g[0] == {"reaching.speed": 0.3, "thresholds.contact": 1.0}
    r = cluster.random_settings({"reaching.speed": (0.2, 0.6)}, 5, seed=3)
    assert r == cluster.random_settings({"reaching.speed": (0.2, 0.6)}, 5, seed=3)
    assert r != cluster.random_settings({"reaching.speed": (0.2, 0.6)}, 5, seed=4)
    assert all(0.2 <= s["reaching.speed"] < 0.6 for s in r)
    assert cluster.sections({"reaching.speed": 0.3, "robot_to_human": True},
                            {"reaching": {"gain_translation": 3.0}}) == {
        "reaching": {"gain_translation": 3.0, "speed": 0.3}, "robot_to_human": True}


def test_a_sweep_reproduces_with_the_cli(tmp_path, client):
    settings = cluster.grid({"reaching.speed": [0.3, 0.6]})
    points = cluster.sweep(client, settings, tmp_path / "sweep", protocol="paper28", n=4)
    assert [p.setting for p in points] == settings
    table = (tmp_path / "sweep" / "sweep.csv").read_text().splitlines()
    assert table[0].startswith("reaching.speed,trials,successes,")
    assert len(table) == 3
    for i, p in enumerate(points):
        folder = tmp_path / "sweep" / f"setting-{i:02d}"
        assert p.params_file == str(folder / "params.yaml")
        cli = tmp_path / f"cli-{i}"
        cli_campaign(cli, "--protocol", "paper28", "--n", "4", "--params", p.params_file)
        assert same_outputs(folder, cli)
        assert p.row()["trials"] == 4
    # The two speeds give different campaigns (the sweep changes the skill).
    assert not filecmp.cmp(tmp_path / "sweep" / "setting-00" / "trials.csv",
                           tmp_path / "sweep" / "setting-01" / "trials.csv", shallow=False)
    figure = tmp_path / "sweep.png"
    cluster.plot_sweep(points, figure)
    assert figure.stat().st_size > 1000
