"""Figures of the Zhang study; every function draws one figure and returns it."""

from __future__ import annotations

from types import ModuleType
from typing import TYPE_CHECKING, cast

import numpy as np

from scarapid._typing import BoolArray, FloatArray, JSONDict

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from scarapid.scenario import Scenario
    from scarapid.scenario.controller import DrivePid
    from scarapid.scenario.options import Requirement
    from scarapid.scenario.results import ScenarioResult


def _plt() -> ModuleType:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def tracking(run: ScenarioResult) -> dict[str, Figure]:
    """Path in the plane, error vs time, joint angles and drive torques, x(t) (Fig. 10-11).

    ``run`` is the :class:`~scarapid.ScenarioResult` of a drive-level PID scenario;
    returns {file stem suffix: figure}.
    """
    plt = _plt()
    P, actual, e_mm = run.tip_ref, run.tip, 1e3 * cast("FloatArray", run.tip_error)  # a Cartesian move
    req = cast("Scenario", run.scenario).requirement  # a run with signals has its scenario
    cl = cast("DrivePid", cast("Scenario", run.scenario).controller)
    figs: dict[str, Figure] = {}

    fig, ax = plt.subplots(figsize=(6.5, 4.5), layout="constrained")
    ax.plot(1e3 * P[:, 0], 1e3 * P[:, 1], "k--", label="planned")
    ax.plot(1e3 * actual[:, 0], 1e3 * actual[:, 1], label="actual (tip)")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.set_title("tip path in the arm plane")
    ax.grid(True, alpha=0.3)
    ax.legend()
    figs["path"] = fig

    fig, ax = plt.subplots(figsize=(6.5, 4), layout="constrained")
    ax.plot(run.t, e_mm[:, 0], label="e_x")
    ax.plot(run.t, e_mm[:, 1], label="e_y")
    ax.plot(run.t, np.linalg.norm(e_mm, axis=1), "k", label="|e|")
    if req.e_tf_max_mm is not None:
        ax.axhline(req.e_tf_max_mm, color="r", ls=":", label=f"{req.e_tf_max_mm:g} mm requirement at t_f")
    ax.set_xlabel("time t [s]")
    ax.set_ylabel("position error [mm]")
    ax.set_title(f"tracking error ({cast('Scenario', run.scenario).simulation.method}, formulation {cl.formulation})")
    ax.grid(True, alpha=0.3)
    ax.legend()
    figs["error"] = fig

    fig, axes = plt.subplots(2, 1, figsize=(7, 6), sharex=True, layout="constrained")
    for k in range(2):
        axes[0].plot(run.t, run.q[:, k], label=f"beta{k + 1}")
        axes[0].plot(run.t, run.q_ref[:, k], "--", label=f"beta{k + 1} desired")
        axes[1].plot(run.t, run.tau[:, k], label=f"V{k + 1}")
    axes[0].set_ylabel("link angle [rad]")
    axes[1].set_ylabel("motor drive torque V [N m]")
    axes[1].set_xlabel("time t [s]")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    figs["joints"] = fig

    fig, ax = plt.subplots(figsize=(6.5, 4), layout="constrained")
    ax.plot(run.t, 1e3 * P[:, 0], "k--", label="planned P_x (Fig. 10)")
    ax.plot(run.t, 1e3 * actual[:, 0], label="actual P_x (Fig. 11)")
    ax.set_xlabel("time t [s]")
    ax.set_ylabel("x [mm]")
    ax.set_title("Cartesian trajectory in x")
    ax.grid(True, alpha=0.3)
    ax.legend()
    figs["x"] = fig
    return figs


def load_study(scan: dict[str, FloatArray | BoolArray], crit: JSONDict, requirement: Requirement) -> Figure:
    """Settling time and largest eigenvalue real part vs m3, with J on a second panel; returns the figure.

    Parameters
    ----------
    scan : dict
        The scan of :func:`scarapid.zhang.load_study.scan`.
    crit : dict
        The critical tip masses (Routh, linearisation, nonlinear), kg.
    requirement : Requirement
        The scenario's requirement (for the J limit).
    """
    plt = _plt()
    m3 = np.asarray(scan["m3_kg"])
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), layout="constrained")
    ax = axes[0]
    ax.plot(m3, np.asarray(scan["settling_s"])[:, 0], label="joint 1 settling time (2 %, linear)")
    ax.plot(m3, np.asarray(scan["settling_s"])[:, 1], label="joint 2 settling time (2 %, linear)")
    ax.set_xlabel("tip mass m3 [kg]")
    ax.set_ylabel("settling time [s]")
    ax.grid(True, alpha=0.3)
    ax2 = ax.twinx()
    ax2.plot(m3, scan["sigma_max"], "k", label="max Re(eig), coupled (I) along the path")
    ax2.axhline(0, color="0.5", lw=0.8)
    ax2.set_ylabel("largest eigenvalue real part [1/s]")
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = ax2.get_legend_handles_labels()
    ax.legend(h1 + h2, l1 + l2, fontsize=8, loc="upper left")
    ax = axes[1]
    ax.semilogy(m3, scan["J_mm2"], label="J (AB4, 1 ms)")
    ax.semilogy(m3, scan["e_tf_mm"], label="|e(t_f)| [mm]")
    if requirement.J_max_mm2 is not None:
        ax.axhline(requirement.J_max_mm2, color="r", ls=":", label=f"requirement {requirement.J_max_mm2:g}")
    for k, v in enumerate(crit["routh"]):
        ax.axvline(v, color=f"C{k + 2}", ls="--", label=f"Routh critical m3, joint {k + 1}")
    ax.set_xlabel("tip mass m3 [kg]")
    ax.set_ylabel("J [mm^2] and |e(t_f)| [mm]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return cast("Figure", fig)  # plt.subplots, through the untyped module handle of _plt()
