"""Plots of results; every function returns the matplotlib Axes it drew on (matplotlib is imported on first use)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, cast

import numpy as np

from scarapid.views.protocols import Named, ScenarioRunLike, SimulationLike

if TYPE_CHECKING:
    from matplotlib.axes import Axes


def _axes(ax: Axes | None) -> Axes:
    if ax is None:
        import matplotlib.pyplot as plt  # the optional matplotlib, imported on first use

        _, ax = plt.subplots(figsize=(7, 4), layout="constrained")
    return ax


def time_response_plot(result: SimulationLike, ax: Axes | None = None, states: Sequence[str] | None = None) -> Axes:
    """States of a simulation against time (s).

    Parameters
    ----------
    result : SimulationResult
        The simulation.
    ax : matplotlib.axes.Axes, optional
        Axes to draw on (default: a new figure).
    states : list of str, optional
        Names of the states to draw (default: all).
    """
    ax = _axes(ax)
    idx = range(result.x.shape[1]) if states is None else [result.state_names.index(s) for s in states]
    for i in idx:
        ax.plot(result.t, result.x[:, i], label=result.state_names[i])
    ax.set_xlabel("time t [s]")
    ax.set_ylabel("state (rad, rad/s)")
    ax.set_title(f"{result.rhs} ({result.method})")
    ax.grid(True, alpha=0.3)
    ax.legend()
    return ax


def scenario_plot(result: ScenarioRunLike, axes: Sequence[Axes] | None = None) -> Sequence[Axes]:
    """Tracking error and actuator torque of a scenario run against time; returns the two Axes.

    Parameters
    ----------
    result : ScenarioResult
        A run with its signals.
    axes : sequence of two matplotlib Axes, optional
        Where to draw (default: a new figure).
    """
    import matplotlib.pyplot as plt  # the optional matplotlib, imported on first use

    if axes is None:
        _, axes = plt.subplots(2, 1, figsize=(7, 6), sharex=True, layout="constrained")
    ax_e, ax_t = axes
    if result.tip_error is not None:
        e_mm = 1e3 * result.tip_error
        for k, lab in enumerate(("e_x", "e_y")):
            ax_e.plot(result.t, e_mm[:, k], label=lab)
        ax_e.plot(result.t, np.linalg.norm(e_mm, axis=1), "k", label="|e|")
        ax_e.set_ylabel("tip error [mm]")
    n = result.tau.shape[1]
    # (a prismatic joint's error is in m and its force in N: said on the axes of a chain arm)
    linear = "" if n == 2 else "; m for a prismatic joint"
    if result.tip_error is None:
        for k in range(n):
            ax_e.plot(result.t, result.e[:, k], label=f"e{k + 1}")
        ax_e.set_ylabel(f"joint error [rad{linear}]")
    for k in range(n):
        ax_t.plot(result.t, result.tau[:, k], label=f"tau{k + 1}")
    ax_t.set_ylabel("actuator torque [N m]" if n == 2 else "actuator torque [N m; N for a prismatic joint]")
    for ax in axes:
        ax.set_xlabel("time t [s]")
    ax_e.set_title(f"{cast(Named, result.scenario).name or 'scenario'} ({result.rhs})")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    return axes
