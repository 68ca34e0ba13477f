"""Scenarios: one closed-loop study declared once, with the papers as presets.

A scenario holds the arm, the reference, the controller, the payload, the
disturbance, the plant, the initial state, the simulation options and the
requirement: one module per family (:mod:`~scarapid.scenario.arm`,
:mod:`~scarapid.scenario.reference`, :mod:`~scarapid.scenario.controller`,
:mod:`~scarapid.scenario.payload`, :mod:`~scarapid.scenario.disturbance`,
:mod:`~scarapid.scenario.plant`, :mod:`~scarapid.scenario.options`), each family's
contract in :mod:`~scarapid.scenario.base` and the file format in
:mod:`~scarapid.scenario.format`. :func:`load_scenario` builds one from a TOML
file, a preset or a mapping; :meth:`Scenario.run` simulates it in compiled code
and :func:`run_batch` runs many variations as compiled batches.
"""

import importlib
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # the names' types for mypy; at run time each is imported on first use (start-up time)
    from scarapid.scenario.core import Scenario, load_scenario, run_batch
    from scarapid.scenario.results import BatchScenarioResult, ScenarioResult

#: public name -> its module: imported on first use, so that reading a preset (``scarapid presets``, the
#: command line's choices) loads neither the compiled extension nor the scenario's families (start-up time)
_LAZY = {
    "Scenario": "scarapid.scenario.core",
    "load_scenario": "scarapid.scenario.core",
    "run_batch": "scarapid.scenario.core",
    "BatchScenarioResult": "scarapid.scenario.results",
    "ScenarioResult": "scarapid.scenario.results",
}


def __getattr__(name: str) -> object:
    """The public names, imported on first use."""
    if name not in _LAZY:
        raise AttributeError(f"module 'scarapid.scenario' has no attribute {name!r}")
    value = getattr(importlib.import_module(_LAZY[name]), name)
    globals()[name] = value  # later look-ups find it without this function
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *_LAZY})


__all__ = ["BatchScenarioResult", "Scenario", "ScenarioResult", "load_scenario", "run_batch"]
