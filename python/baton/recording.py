"""The recorded trial (the per-cycle CSV of docs/sim.md) as a dict of numpy columns."""

import csv
import os
import tempfile

import numpy as np

from . import _baton


def read_recording(csv_file):
    """Reads a recorded trial (``trial.csv``) into a dict: column name -> numpy array.

    Numeric columns are float64 arrays; text columns (``state``, ``hand_state``, ``event``, ...)
    are arrays of str.
    """
    with open(csv_file, newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        cells = list(reader)
    columns = {}
    for j, name in enumerate(header):
        values = [row[j] for row in cells]
        try:
            columns[name] = np.array([float(v) for v in values], dtype=np.float64)
        except ValueError:
            columns[name] = np.array(values, dtype=str)
    return columns


def record_trial(model, spec, parameters=None):
    """Runs a trial with recording on: (TrialSummary, dict of numpy columns)."""
    if parameters is None:
        parameters = _baton.handover.Parameters()
    with tempfile.TemporaryDirectory(prefix="baton-trial-") as folder:
        path = os.path.join(folder, "trial.csv")
        summary = _baton.sim.run_trial(model, spec, parameters, path)
        return summary, read_recording(path)
