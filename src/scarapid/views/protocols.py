"""What the views read of a result: the attributes of a simulation, a scenario run and a batch of runs.

:class:`~scarapid.SimulationResult`, :class:`~scarapid.ScenarioResult` and
:class:`~scarapid.BatchScenarioResult` satisfy these Protocols; the views need nothing else of them.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, Protocol

from scarapid._typing import FloatArray


class Named(Protocol):
    """Anything with a name (a scenario)."""

    @property
    def name(self) -> str:
        """The name ("" for an unnamed one)."""


class SimulationLike(Protocol):
    """A simulation of a generated right-hand side (:class:`~scarapid.SimulationResult`)."""

    @property
    def t(self) -> FloatArray:
        """Output times (n_times,), s."""

    @property
    def x(self) -> FloatArray:
        """States (n_times, n_states)."""

    @property
    def u(self) -> FloatArray | None:
        """The input (n_times, nu) at the output times, or None."""

    @property
    def rhs(self) -> str:
        """The generated right-hand side that was integrated."""

    @property
    def method(self) -> str:
        """The integrator."""

    @property
    def digest(self) -> str:
        """Manifest digest of the generated code."""

    @property
    def params(self) -> Mapping[str, float]:
        """Parameter values by name."""

    @property
    def state_names(self) -> Sequence[str]:
        """Names of the states."""

    @property
    def input_names(self) -> Sequence[str]:
        """Names of the inputs."""


class ScenarioRunLike(Protocol):
    """One run of a scenario's closed loop (:class:`~scarapid.ScenarioResult`)."""

    @property
    def scenario(self) -> Named | None:
        """The scenario that was run."""

    @property
    def t(self) -> FloatArray:
        """Output times (n_times,), s."""

    @property
    def x(self) -> FloatArray | None:
        """The closed loop's states (n_times, n_states), or None."""

    @property
    def state_names(self) -> Sequence[str]:
        """Names of the closed loop's states."""

    @property
    def rhs(self) -> str:
        """The generated closed loop that was integrated."""

    @property
    def digest(self) -> str:
        """Manifest digest of the generated code."""

    @property
    def signals(self) -> Mapping[str, FloatArray | None]:
        """The signals by name (q, qd, tau, q_ref, e, tip, payload, disturbance, ...), time first."""

    @property
    def e(self) -> FloatArray:
        """Joint tracking error (n_times, 2), rad."""

    @property
    def tau(self) -> FloatArray:
        """Actuator torque (n_times, 2), N*m."""

    @property
    def tip_error(self) -> FloatArray | None:
        """Tip error (n_times, 2), m, for a Cartesian reference (else None)."""


class HasMetrics(Protocol):
    """Anything with metrics by name (a scenario run)."""

    @property
    def metrics(self) -> Mapping[str, Any]:
        """Metric name -> value (a number, a per-joint list or a mapping)."""


class BatchLike(Protocol):
    """Many runs (:class:`~scarapid.BatchScenarioResult`)."""

    @property
    def results(self) -> Sequence[HasMetrics]:
        """The runs, in order."""

    @property
    def controller_params(self) -> Mapping[str, Mapping[str, Any]]:
        """The controller's parameters each run used: name -> {"unit", "values"} (None where absent)."""
