"""Figures of the Ngamsom section: the Z surface (Fig. 2) and time responses (Figs. 3, 6)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, cast

import numpy as np

from scarapid.ngamsom.simulate import case_of, control_torque, phase_of, tracking_error

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from mpl_toolkits.mplot3d import Axes3D  # type: ignore[import-untyped]  # mpl_toolkits ships no py.typed

    from scarapid.ngamsom.design import GridResult
    from scarapid.scenario import Scenario, ScenarioResult


def surface_plot(g: GridResult, mark: tuple[float, float, float] | None = None, ax: Axes3D | None = None) -> Axes3D:
    """3-D surface of max eig Z(rho, eta); returns the Axes.

    Marks the certified region (max eig Z < 0) and ``mark`` = (rho, eta, value).

    Parameters
    ----------
    g : GridResult
        The surface.
    ax : mpl_toolkits.mplot3d.Axes3D, optional
        3-D axes to draw on (default: a new figure).
    """
    import matplotlib.pyplot as plt  # matplotlib is optional: loaded when a figure is drawn

    if ax is None:
        fig = plt.figure(figsize=(7.5, 5.5))
        ax = fig.add_subplot(projection="3d")
    R, E = np.meshgrid(g.rho, g.eta, indexing="ij")
    Zc = np.clip(g.max_eig, None, np.percentile(g.max_eig, 99))
    ax.plot_surface(R, E, Zc, cmap="viridis", linewidth=0, antialiased=True, alpha=0.85)
    neg = g.max_eig < 0
    if np.any(neg):
        ax.scatter(R[neg], E[neg], g.max_eig[neg], s=2, c="red", label="max eig Z < 0 (certified)")
    if mark is not None:
        ax.scatter(
            [mark[0]],
            [mark[1]],
            [mark[2]],
            s=60,
            c="k",
            marker="o",
            label=f"(rho, eta) = ({mark[0]:g}, {mark[1]:g}): {mark[2]:.4g}",
        )
    ax.set_xlabel("rho (-)")
    ax.set_ylabel("eta (-)")
    ax.set_zlabel("max eig Z (-)")
    ax.set_title(f"max eig Z(rho, eta), data={g.data}, sign={g.sign}")
    if np.any(neg) or mark is not None:
        ax.legend(loc="upper right", fontsize=8)
    return ax


def response_plot(run: ScenarioResult, axes: Sequence[Axes] | None = None) -> Sequence[Axes]:
    """Errors, T_d, payload and torques, like Figs. 3 and 6.

    Parameters
    ----------
    run : ScenarioResult
        The simulation (:func:`scarapid.ngamsom.simulate.run`).
    axes : sequence of matplotlib Axes, optional
        Where to draw (default: a new figure).
    """
    import matplotlib.pyplot as plt  # matplotlib is optional: loaded when a figure is drawn

    if axes is None:
        _, axes = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    a0, a1, a2 = axes
    t, e, Tc, Td = run.t, tracking_error(run), control_torque(run), run.disturbance
    a0.plot(t, e[:, 0], "-.", label="e1 (rad)")
    a0.plot(t, e[:, 1], "-", label="e2 (rad)")
    a0.axhspan(-0.02, 0.02, color="0.9", label="+-0.02 rad")
    a0.set_ylabel("tracking error (rad)")
    a0.legend(fontsize=8, loc="upper right")
    a1.step(t, Td[:, 0], where="post", label="T_d1 (N*m)")
    a1.step(t, Td[:, 1], "--", where="post", label="T_d2 (N*m)")
    a1.plot(t, run.payload, label="m_p (kg)")
    a1.set_ylabel("T_d (N*m), m_p (kg)")
    a1.legend(fontsize=8, loc="upper right")
    a2.plot(t, Tc[:, 0], "-.", label="T_c1")
    a2.plot(t, Tc[:, 1], "-", label="T_c2")
    a2.set_ylabel("control torque (N*m)")
    a2.set_xlabel("time (s)")
    lim = max(15.0, 1.2 * np.abs(Tc[t > 0.5]).max())
    a2.set_ylim(-lim, lim)
    a2.legend(fontsize=8, loc="upper right")
    case, phase = case_of(run), phase_of(run)
    controller = cast("Scenario", run.scenario).controller.kind  # (case_of checked that the run has its scenario)
    a0.set_title(f"{controller.upper()} case {case}, phase {phase}")
    return axes
