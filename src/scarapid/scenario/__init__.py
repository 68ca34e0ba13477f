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

from scarapid.scenario.core import Scenario, load_scenario, run_batch
from scarapid.scenario.results import BatchScenarioResult, ScenarioResult

__all__ = ["BatchScenarioResult", "Scenario", "ScenarioResult", "load_scenario", "run_batch"]
