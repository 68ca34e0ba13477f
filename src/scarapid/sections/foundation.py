"""Foundation section: the Zhang arm's free response (Fig. 5-6 kind) and energy drift."""

from __future__ import annotations

from typing import TYPE_CHECKING, Unpack, cast

import numpy as np

import scarapid
from scarapid._io import figure_writer

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from scarapid._io import Writer
    from scarapid._typing import FloatArray, JSONDict
    from scarapid.model import Arm
    from scarapid.simulate import SimulationResult, _IntegratorKeywords

TITLE = "Open-loop free response of the Adept 550 model"

#: gripper start position of the Zhang preset path (m) and the initial joint rates (rad/s)
START = (0.480, 0.254)
QD0 = (1.0, -1.0)
HORIZON = 2.0


def free_response(
    arm: Arm, method: str = "dopri5", **opts: Unpack[_IntegratorKeywords]
) -> tuple[SimulationResult, float]:
    """Free motion of the arm for 2 s, the energy drift and the figure.

    Parameters
    ----------
    arm : Arm
        The arm.
    method : str
        Integration method.
    **opts : keyword arguments
        Passed to :meth:`scarapid.Arm.simulate`.
    """
    q0 = arm.ik(START)
    x0 = np.concatenate([q0, QD0])
    t = np.linspace(0.0, HORIZON, 2001)
    res = arm.simulate(t, x0, **opts) if method == "dopri5" else arm.simulate(t, x0, method=method, **opts)
    T, V = arm.energy(res.x[:, :2], res.x[:, 2:])
    E = cast("FloatArray", T + V)  # a batch of states: one energy per time
    res.outputs["energy_J"] = E
    drift = float(np.max(np.abs(E - E[0])) / abs(E[0]))
    return res, drift


def section() -> tuple[str, JSONDict, dict[str, Writer]]:
    """The foundation section: (markdown, metrics, files)."""
    rows: list[str] = []
    metrics: JSONDict = {}
    runs: dict[str, SimulationResult] = {}
    for conv in ("physical", "paper"):
        arm = scarapid.model("zhang", convention=conv)
        ref, drift_ref = free_response(arm, rtol=1e-10, atol=1e-12)
        ab4, drift_ab4 = free_response(arm, method="ab4", dt=1e-3)
        err = float(np.max(np.abs(ab4.x[:, :2] - ref.x[:, :2])))
        metrics[conv] = {
            "energy_drift_rel_dopri5": drift_ref,
            "energy_drift_rel_ab4_1ms": drift_ab4,
            "ab4_vs_dopri5_max_angle_err_rad": err,
            "dopri5_steps": ref.stats["n_steps"],
        }
        rows.append(
            f"| {conv} | {arm.params['I1']:.4f}, {arm.params['I2']:.4f} | {arm.params['g_plane']:g} | "
            f"{drift_ref:.2e} | {drift_ab4:.2e} | {err:.2e} |"
        )
        runs[conv] = ref
    md = f"""
Free, undamped motion of the Zhang arm (m1 = 10 kg, m2 = 5 kg, m3 = 2 kg: assumed masses) from the
gripper position ({1e3 * START[0]:.0f}, {1e3 * START[1]:.0f}) mm (elbow branch +1) with link rates
{QD0} rad/s, over {HORIZON:g} s, for both model conventions. The physical convention has no gravity
(a SCARA moves in a horizontal plane), so energy is kinetic only; the paper convention adds the 7/12
rod coefficient and in-plane gravity (g = 9.81 m/s^2), so the arm swings.

![free response](free_response.png)

| convention | I1, I2 [kg m^2] | g_plane [m/s^2] | energy drift, DP5 rtol 1e-10 | energy drift, AB4 1 ms \
| max angle gap AB4 vs DP5 [rad] |
|---|---|---|---|---|---|
{chr(10).join(rows)}

Energy drift is max |E(t) - E(0)| / |E(0)| over the run; DP5 is the adaptive Dormand-Prince 5(4) method.
"""
    return md, metrics, {"free_response.png": figure_writer(lambda: _figure(runs))}


def _figure(runs: dict[str, SimulationResult]) -> Figure:
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(10, 6), sharex=True, layout="constrained")
    for col, (conv, ref) in enumerate(runs.items()):
        for k, lab in enumerate(("beta1", "beta2")):
            axes[0, col].plot(ref.t, ref.x[:, k], label=lab)
            axes[1, col].plot(ref.t, ref.x[:, 2 + k], label=f"{lab} rate")
        axes[0, col].set_title(f"convention={conv}")
        axes[0, col].set_ylabel("link angle [rad]")
        axes[1, col].set_ylabel("angular velocity [rad/s]")
        axes[1, col].set_xlabel("time t [s]")
        for ax in axes[:, col]:
            ax.grid(True, alpha=0.3)
            ax.legend()
    return fig
