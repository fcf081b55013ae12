"""The handover skill's parameters, trials and campaigns from Python, equal to the CLI's."""

import filecmp
import json
import os
import subprocess

import numpy as np
import pytest

import baton
from conftest import BINARY_DIR, SOURCE_DIR

CLI = BINARY_DIR / "bin" / "baton"
SCENARIOS = SOURCE_DIR / "models" / "scenarios"


def test_parameters_from_a_dict_and_yaml():
    p = baton.handover.Parameters.from_dict({"reaching": {"gain_translation": 3.0},
                                             "passing": {"desired_force": [0, 0, 6.0]}})
    assert p.reaching.gain_translation == 3.0
    assert np.allclose(p.passing.desired_force, [0, 0, 6.0])
    assert p.reaching.gain_rotation == baton.handover.Parameters().reaching.gain_rotation
    y = baton.handover.Parameters.from_yaml("reaching:\n  gain_translation: 3.0\n")
    assert y.reaching.gain_translation == 3.0
    with pytest.raises(baton.Error, match="gain_transaltion"):
        baton.handover.Parameters.from_dict({"reaching": {"gain_transaltion": 3.0}})
    with pytest.raises(baton.Error, match="reaching.speed"):
        baton.handover.Parameters.from_dict({"reaching": {"speed": -1.0}})
    p.reaching.gain_translation = 2.0
    assert p.reaching.gain_translation == 2.0  # nested parameters are writable in place


def test_a_trial_from_python_equals_the_clis(tmp_path):
    scenario = SCENARIOS / "giver_default.yaml"
    cli_out = tmp_path / "cli"
    # Exit status 0: the trial succeeded, 2: it ran and failed (docs/sim.md); either way the
    # Python trial must equal it.
    status = subprocess.run([str(CLI), "simulate", str(scenario), "--seed", "3", "--out",
                             str(cli_out), "--no-figures"], stdout=subprocess.DEVNULL).returncode
    assert status in (0, 2)
    panda = baton.model.RobotModel.panda()
    spec = baton.sim.load_trial(scenario)
    baton.sim.set_seed(spec, 3)
    csv = tmp_path / "trial.csv"
    summary = baton.sim.run_trial(panda, spec, baton.handover.Parameters(), str(csv))
    baton.sim.write_summary(summary, str(tmp_path / "summary.json"))
    assert filecmp.cmp(tmp_path / "summary.json", cli_out / "summary.json", shallow=False)
    assert summary.to_json() + "\n" == (cli_out / "summary.json").read_text()
    assert filecmp.cmp(csv, cli_out / "trial.csv", shallow=False)
    d = summary.to_dict()
    assert d["success"] == summary.success and d["cycles"] == summary.cycles
    assert summary.success == (status == 0)

    recording = baton.sim.read_recording(str(csv))
    assert list(recording) == baton.sim.csv_columns()
    assert recording["t"].dtype == np.float64 and len(recording["t"]) == summary.cycles
    assert recording["state"].dtype.kind == "U"
    assert np.all(np.diff(recording["t"]) > 0)


def test_record_trial_and_a_trial_object(panda):
    spec = baton.sim.load_trial(SCENARIOS / "giver_default.yaml")
    summary, recording = baton.sim.record_trial(panda, spec)
    trial = baton.sim.Trial(panda, spec, baton.handover.Parameters())
    steps = 0
    while trial.step():
        steps += 1
    again = trial.finish()
    assert again.to_json() == summary.to_json()
    assert summary.success
    assert summary.handover_time_s is not None
    assert len(recording["q1"]) == summary.cycles
    with pytest.raises(baton.Error, match="nope.yaml"):
        baton.sim.load_trial("nope.yaml")
    with pytest.raises(baton.Error, match="speeed"):
        baton.sim.trial_from_string("human:\n  speeed: 1\n")


def test_a_campaign_from_python_equals_the_clis(tmp_path, panda):
    cli_out = tmp_path / "cli"
    subprocess.run([str(CLI), "campaign", "--protocol", "random", "--n", "12", "--seed", "5",
                    "--jobs", "2", "--out", str(cli_out), "--no-figures"], check=True,
                   stdout=subprocess.DEVNULL)
    result = baton.sim.campaign(panda, "random", n=12, seed=5, jobs=2)
    out = tmp_path / "py"
    baton.sim.write_campaign(str(out), result.info, result.rows)
    for name in ("trials.csv", "summary.json"):
        assert (out / name).read_text() == (cli_out / name).read_text(), name
    d = result.summary.to_dict()
    assert d == json.loads((cli_out / "summary.json").read_text())
    assert d["trials"] == 12 == len(result.rows)
    assert d["release_needs_pull"] == {"trials": result.summary.release_needs_pull,
                                       "failed": result.summary.release_needs_pull_failed}
    # Two shards merge into the same rows.
    shards = [baton.sim.campaign(panda, "random", n=12, seed=5, shard=f"{k}/2").rows
              for k in (1, 2)]
    merged = sorted(shards[0] + shards[1], key=lambda r: r.index)
    assert all(a == b for a, b in zip(merged, result.rows)) and len(merged) == 12
    assert baton.sim.rows_csv(merged) == (cli_out / "trials.csv").read_text()


needs_mujoco = pytest.mark.skipif(not baton.sim.has_mujoco, reason="built without MuJoCo")


@needs_mujoco
def test_a_physics_trial_from_python_equals_the_clis(tmp_path, panda):
    scenario = SCENARIOS / "giver_default.yaml"
    cli_out = tmp_path / "cli"
    cli = subprocess.run([str(CLI), "simulate", str(scenario), "--world", "mujoco", "--out",
                          str(cli_out), "--no-figures"], stdout=subprocess.DEVNULL)
    spec = baton.sim.load_trial(scenario)
    assert spec.stages[0].world == baton.sim.WorldKind.kinematic
    summary = baton.sim.run_trial(panda, spec, baton.handover.Parameters(), world="mujoco")
    assert summary.to_json() + "\n" == (cli_out / "summary.json").read_text()
    assert cli.returncode == (0 if summary.success else 2)  # 2: the trial ran and failed
    trial = baton.sim.Trial(panda, spec, world=baton.sim.WorldKind.mujoco)
    assert trial.world_name() == "mujoco"
    # The kinematic world gives another trial (the comparison can fail).
    kinematic = baton.sim.run_trial(panda, spec, baton.handover.Parameters())
    assert kinematic.to_json() != summary.to_json()


def test_a_bad_world_raises(panda):
    spec = baton.sim.load_trial(SCENARIOS / "giver_default.yaml")
    with pytest.raises(ValueError, match="'physics' is not a world"):
        baton.sim.run_trial(panda, spec, world="physics")
    with pytest.raises(TypeError, match="world"):
        baton.sim.Trial(panda, spec, world=3)
    with pytest.raises(ValueError, match="'physics' is not a world"):
        baton.sim.campaign(panda, "paper28", n=1, world="physics")


@needs_mujoco
def test_a_physics_campaign_from_python_equals_the_clis(tmp_path, panda):
    cli_out = tmp_path / "cli"
    subprocess.run([str(CLI), "campaign", "--protocol", "paper28", "--n", "3", "--world",
                    "mujoco", "--jobs", "2", "--out", str(cli_out), "--no-figures"], check=True,
                   stdout=subprocess.DEVNULL)
    result = baton.sim.campaign(panda, "paper28", n=3, jobs=2, world="mujoco")
    assert result.info.world == "mujoco"
    out = tmp_path / "py"
    baton.sim.write_campaign(str(out), result.info, result.rows)
    for name in ("trials.csv", "summary.json"):
        assert (out / name).read_text() == (cli_out / name).read_text(), name
    kinematic = baton.sim.campaign(panda, "paper28", n=3, jobs=2)
    assert kinematic.info.world == "kinematic"
    assert [r.handover_time_s for r in kinematic.rows] != [r.handover_time_s for r in result.rows]


def test_the_handover_skill_from_a_driver_loop(panda):
    skill = baton.handover.HandoverSkill(panda, baton.handover.Parameters())
    q = baton.model.panda_ready_configuration()
    skill.reset(q, 0.0)
    far = baton.expr.Frame(np.eye(3), [2.0, 0.0, 0.5])
    for k in range(100):
        out = skill.step(k * 1e-3, q, far, True)
        q = q + out.joint_velocity * 1e-3
    assert skill.state() == baton.handover.State.idle
    assert out.control_status == baton.control.Status.ok
    with pytest.raises(ValueError, match="q: expected shape"):
        skill.step(0.1, q[:3])
