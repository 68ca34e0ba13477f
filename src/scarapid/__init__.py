"""scarapid: symbolic SCARA mechanics compiled into verified kernels for PID design.

The public API::

    arm = scarapid.model("zhang")                 # validated parameters
    arm.mass_matrix([0.1, 0.5])                   # compiled, batched kernels
    res = arm.simulate(t, x0, tau=[0, 0])         # compiled integrators
    scarapid.simulate("zhang_rhs", t, x0, arm, u=[0, 0], method="ab4", dt=1e-3)
    res.to_control()                              # control.TimeResponseData, named signals
    scarapid.control.arm_system(arm)              # control.NonlinearIOSystem (imported on first use)
"""

from typing import TYPE_CHECKING

from scarapid import _deprecated  # noqa: F401  (installs the finder of moved module paths)
from scarapid._build import DIGEST, manifest
from scarapid._version import __version__
from scarapid.errors import (
    DesignError,
    IntegrationError,
    MissingDependencyError,
    ParameterError,
    ScarapidError,
    SingularityError,
    StaleBuildError,
    TrajectoryError,
    WorkspaceError,
)
from scarapid.kernels import evaluate, signature, signatures
from scarapid.model import Arm, model, model_names
from scarapid.scenario import BatchScenarioResult, Scenario, ScenarioResult, load_scenario, run_batch
from scarapid.scenario.presets import describe as presets
from scarapid.simulate import METHODS, BatchResult, SimOptions, SimulationResult, simulate, simulate_batch

if TYPE_CHECKING:
    from types import ModuleType


def __getattr__(name: str) -> "ModuleType":
    """``scarapid.control`` is imported on first use (it needs python-control)."""
    if name == "control":
        import importlib

        return importlib.import_module("scarapid.control")
    raise AttributeError(f"module 'scarapid' has no attribute {name!r}")


__all__ = [
    "DIGEST",
    "METHODS",
    "Arm",
    "BatchResult",
    "BatchScenarioResult",
    "DesignError",
    "MissingDependencyError",
    "IntegrationError",
    "ParameterError",
    "ScarapidError",
    "Scenario",
    "ScenarioResult",
    "SimOptions",
    "SimulationResult",
    "SingularityError",
    "StaleBuildError",
    "TrajectoryError",
    "WorkspaceError",
    "__version__",
    "evaluate",
    "load_scenario",
    "manifest",
    "model",
    "model_names",
    "presets",
    "run_batch",
    "signature",
    "signatures",
    "simulate",
    "simulate_batch",
]
