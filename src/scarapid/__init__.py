"""scarapid: symbolic SCARA mechanics compiled into verified kernels for PID design.

The public API::

    arm = scarapid.model("zhang")                 # validated parameters
    arm.mass_matrix([0.1, 0.5])                   # compiled, batched kernels
    res = arm.simulate(t, x0, tau=[0, 0])         # compiled integrators
    scarapid.simulate("zhang_rhs", t, x0, arm, u=[0, 0], method="ab4", dt=1e-3)
    res.to_control()                              # control.TimeResponseData, named signals
    scarapid.control.arm_system(arm)              # control.NonlinearIOSystem (imported on first use)
    scarapid.build(scarapid.Family("models.zhang:spec"))  # a family the wheel does not ship, compiled and cached
    arm4 = scarapid.load_arm("scara4.toml")       # an arm as data (TOML or URDF), compiled at run time
"""

import importlib
import sys
from types import ModuleType
from typing import TYPE_CHECKING

from scarapid import _deprecated  # noqa: F401  (installs the finder of moved module paths; the standard library only)

if TYPE_CHECKING:  # the names' types for mypy; at run time each is imported on first use (start-up time)
    from scarapid import control as control  # python-control: imported on first use
    from scarapid._build import DIGEST, manifest
    from scarapid._runtime import Family, build
    from scarapid._version import __version__
    from scarapid.arms.compiled import load_arm
    from scarapid.errors import (
        BuildError,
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

#: public name -> (module, attribute): imported on first use, so that ``import scarapid`` (and the command
#: line's start) loads neither the compiled extension nor NumPy's users (start-up time)
_LAZY: dict[str, tuple[str, str]] = {
    **{n: ("scarapid._build", n) for n in ("DIGEST", "manifest")},
    **{n: ("scarapid._runtime", n) for n in ("Family", "build")},
    "__version__": ("scarapid._version", "__version__"),
    "load_arm": ("scarapid.arms.compiled", "load_arm"),
    **{n: ("scarapid.errors", n) for n in (
        "BuildError", "DesignError", "IntegrationError", "MissingDependencyError", "ParameterError", "ScarapidError",
        "SingularityError", "StaleBuildError", "TrajectoryError", "WorkspaceError",
    )},
    **{n: ("scarapid.kernels", n) for n in ("evaluate", "signature", "signatures")},
    **{n: ("scarapid.model", n) for n in ("Arm", "model", "model_names")},
    **{n: ("scarapid.scenario", n) for n in (
        "BatchScenarioResult", "Scenario", "ScenarioResult", "load_scenario", "run_batch",
    )},
    "presets": ("scarapid.scenario.presets", "describe"),
    **{n: ("scarapid.simulate", n) for n in (
        "METHODS", "BatchResult", "SimOptions", "SimulationResult", "simulate", "simulate_batch",
    )},
}


def _resolve(name: str) -> object:
    module, attr = _LAZY[name]
    value = getattr(importlib.import_module(module), attr)
    globals()[name] = value  # later look-ups find it without this function
    return value


def __getattr__(name: str) -> object:
    """The public names, imported on first use; ``scarapid.control`` needs python-control, and
    ``scarapid.controllers`` (your own laws) CasADi when a law is traced."""
    if name in _LAZY:
        return _resolve(name)
    if name in ("control", "controllers"):
        return importlib.import_module(f"scarapid.{name}")
    raise AttributeError(f"module 'scarapid' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted({*globals(), *_LAZY, "control", "controllers"})


class _Package(ModuleType):
    """The package's module: ``scarapid.model`` and ``scarapid.simulate`` stay the functions.

    Importing a submodule sets it as an attribute of the package; for a submodule named like one of
    its public functions, the function is kept instead (as when the package imported it eagerly).
    """

    def __setattr__(self, name: str, value: object) -> None:
        if isinstance(value, ModuleType) and name in _LAZY and value.__name__ == f"{__name__}.{name}":
            value = getattr(value, _LAZY[name][1])
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Package


__all__ = [
    "DIGEST",
    "METHODS",
    "Arm",
    "BatchResult",
    "BatchScenarioResult",
    "BuildError",
    "DesignError",
    "Family",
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
    "build",
    "evaluate",
    "load_arm",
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
