"""baton from Python: constraint-based robot control and human-robot object handovers.

The submodules are named as baton's C++ namespaces: ``baton.expr``, ``baton.model``,
``baton.task``, ``baton.qp``, ``baton.control``, ``baton.handover``, ``baton.sim``. Setup errors
raise ``baton.Error`` with baton's message (naming the file, key or constraint at fault); wrong
array shapes raise ``ValueError`` and wrong types ``TypeError``, naming the argument. See
docs/python.md.
"""

import sys as _sys

from . import _baton
from ._baton import Error, control, expr, handover, model, qp, sim, task
from ._config import MODELS_DIR
from .campaign import CampaignResult, campaign
from .recording import read_recording, record_trial

for _name in ("expr", "model", "task", "qp", "control", "handover", "sim"):
    _sys.modules[__name__ + "." + _name] = getattr(_baton, _name)

sim.read_recording = read_recording
sim.record_trial = record_trial
sim.campaign = campaign
sim.CampaignResult = CampaignResult

__all__ = ["Error", "MODELS_DIR", "control", "expr", "handover", "model", "qp", "sim", "task"]
