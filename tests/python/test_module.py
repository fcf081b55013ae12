"""The module itself: import, errors as baton.Error, argument checks, `cmake --install`."""

import os
import subprocess
import sys

import numpy as np
import pytest

import baton
from conftest import BINARY_DIR, SOURCE_DIR


def test_submodules_are_named_as_the_cpp_namespaces():
    import baton.control
    import baton.expr
    for name in ("expr", "model", "task", "qp", "control", "handover", "sim"):
        assert getattr(baton, name).__name__.endswith(name)
    assert baton.control is sys.modules["baton.control"]
    assert os.path.isdir(baton.MODELS_DIR)


def test_setup_errors_are_baton_errors_with_the_message():
    with pytest.raises(baton.Error, match="no-such.urdf"):
        baton.model.RobotModel.load("no-such.urdf", "no-such_limits.yaml")
    with pytest.raises(baton.Error, match="NaN is not finite"):
        baton.expr.constant(float("nan"))
    assert issubclass(baton.Error, RuntimeError)


def test_a_spec_error_names_the_constraint(panda):
    spec = baton.task.TaskSpec(panda)
    with pytest.raises(baton.Error, match="'too_fast'"):
        spec.add_target("too_fast", baton.expr.z(baton.expr.origin(panda.pose("panda_link8"))),
                        {"gain": 1e9})


def test_wrong_shapes_and_dtypes_name_the_argument(panda):
    with pytest.raises(ValueError, match=r"q: expected shape \(7,\), got \(3,\)"):
        panda.link_pose("panda_link8", np.zeros(3))
    with pytest.raises(ValueError, match=r"q: expected shape \(7,\), got \(7, 1\)"):
        panda.link_pose("panda_link8", np.zeros((7, 1)))
    with pytest.raises(TypeError, match="q: expected an array of real numbers, got dtype complex"):
        panda.link_pose("panda_link8", np.zeros(7, dtype=complex))
    with pytest.raises(TypeError, match="q: expected an array of numbers"):
        panda.link_pose("panda_link8", "0000000")
    with pytest.raises(TypeError, match="q: expected an array of numbers"):
        panda.link_pose("panda_link8", ["a"] * 7)
    with pytest.raises(ValueError, match="R: expected a rotation matrix"):
        baton.expr.Frame(np.ones((3, 3)), [0, 0, 0])
    with pytest.raises(ValueError, match=r"p: expected shape \(3,\)"):
        baton.expr.Frame(np.eye(3), [0, 0])
    with pytest.raises(ValueError, match="options: unknown key 'gian'"):
        baton.task.ConstraintOptions({"gian": 1.0})
    # Integer arrays and lists are converted.
    assert np.allclose(panda.link_pose("panda_link8", [0] * 7).p,
                       panda.link_pose("panda_link8", np.zeros(7)).p)


def test_cmake_install_puts_the_package_into_the_prefixs_site_packages(tmp_path):
    prefix = tmp_path / "prefix"
    subprocess.run(["cmake", "--install", str(BINARY_DIR), "--prefix", str(prefix)], check=True,
                   stdout=subprocess.DEVNULL)
    found = list(prefix.glob("lib/python3*/*-packages/baton/__init__.py"))
    assert len(found) == 1, list(prefix.rglob("__init__.py"))
    site = found[0].parent.parent
    env = dict(os.environ, PYTHONPATH=str(site))
    out = subprocess.run(
        ["/usr/bin/python3", "-c",
         "import baton; p = baton.model.RobotModel.panda(); "
         "print(baton.__file__); print(baton.MODELS_DIR); print(p.num_joints())"],
        env=env, check=True, capture_output=True, text=True, cwd=tmp_path).stdout.split()
    assert out[0].startswith(str(site))
    assert out[1] == str(prefix / "share" / "baton" / "models")
    assert out[2] == "7"
