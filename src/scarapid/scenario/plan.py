"""One run, resolved: what a compiled batch needs, and what its result needs to be read.

:meth:`scarapid.Scenario.plan` builds the :class:`Plan` of a scenario; the batches
(:func:`scarapid.scenario.core.execute`), the results (:mod:`scarapid.scenario.results`) and the
linearisation (:mod:`scarapid.scenario.linear`) read it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

from scarapid._typing import FloatArray
from scarapid.simulate import SimOptions


@dataclass(frozen=True)
class Plan:
    """One run, resolved: what the compiled batch needs, and what the result needs to be read."""

    rhs: str
    timepts: FloatArray
    breaks: FloatArray
    u: FloatArray  # (n_segments, 2) disturbance torque per segment, N*m
    x0: FloatArray
    p: FloatArray
    options: SimOptions
    t_move: float | None  # end of a Cartesian move (for e(t_f) and J), s
    #: the names of the controller's entries of ``p`` (its law's, not its sampling's)
    controller_params: tuple[str, ...] = ()
    #: :meth:`group_key`, when the grids were resolved with it (shared by every plan on them)
    key: tuple[str, bytes, bytes, SimOptions] | None = field(default=None, compare=False, repr=False)

    def group_key(self) -> tuple[str, bytes, bytes, SimOptions]:
        """Plans with equal keys run in one compiled batch."""
        if self.key is not None:
            return self.key
        return (self.rhs, self.timepts.tobytes(), self.breaks.tobytes(), self.options)


class HasPlan(Protocol):
    """Something that resolves into a plan (:class:`scarapid.Scenario` is one)."""

    @property
    def plan(self) -> Plan:
        """The resolved run."""
