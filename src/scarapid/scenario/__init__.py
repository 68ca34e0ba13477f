"""Scenarios: one closed-loop study declared once, with the papers as presets.

A scenario holds the arm, the reference, the controller, the payload, the
disturbance, the initial state, the simulation options and the requirement
(:mod:`scarapid.scenario.components`); :func:`load_scenario` builds one from a
TOML file, a preset or a mapping; :meth:`Scenario.run` simulates it in compiled
code and :func:`run_batch` runs many variations as compiled batches.
"""

from scarapid.scenario.core import Scenario, load_scenario, run_batch
from scarapid.scenario.results import BatchScenarioResult, ScenarioResult

__all__ = ["BatchScenarioResult", "Scenario", "ScenarioResult", "load_scenario", "run_batch"]
