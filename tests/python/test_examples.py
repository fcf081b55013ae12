"""Each numbered Python example runs to its end (each checks that it reached its goal)."""

import os
import subprocess
import sys

import pytest

import baton

from conftest import SOURCE_DIR

# The folder holding the package under test (PYTHONPATH may be relative to another folder).
PACKAGE_PARENT = os.path.dirname(os.path.dirname(os.path.abspath(baton.__file__)))
EXAMPLES = sorted(p.name for p in (SOURCE_DIR / "python" / "examples").glob("[0-9][0-9]_*.py"))


def test_the_examples_are_numbered_from_01():
    assert EXAMPLES[:5] == ["01_model.py", "02_reach.py", "03_handover_trial.py",
                            "04_campaign.py", "05_qp.py"]


@pytest.mark.parametrize("name", EXAMPLES)
def test_example_runs(name, tmp_path):
    result = subprocess.run([sys.executable, str(SOURCE_DIR / "python" / "examples" / name), str(tmp_path)],
                            capture_output=True, text=True, cwd=tmp_path, timeout=300,
                            env=dict(os.environ, PYTHONPATH=PACKAGE_PARENT))
    assert result.returncode == 0, result.stdout[-2000:] + result.stderr[-2000:]
    assert len(result.stdout.splitlines()) > 5  # it explains what it shows
