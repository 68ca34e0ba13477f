"""
Loop shaping: each joint's PID from a crossover frequency and a phase margin
============================================================================

``examples/loop_shaping_pid_on_zhang_move.toml`` designs a 1 kHz digital PID per joint with
``design = "loop_shaping"``: the gains whose loop on the decoupled plant 1 / (M_kk s^2 + C_k s) at the
start of Zhang's move, sampled with the zero-order hold, the one-sample delay, the Tustin integral
and the filtered derivative the controller runs, crosses 0 dB at ``crossover_rad_s`` (60 and 80
rad/s) with ``phase_margin_deg`` (50 and 45 deg). The Bode plot shows each joint's designed loop and
the loop the scenario itself linearises at t = 0 (``scarapid.control.sampled_loop``: the coupled
arm, cut at that joint's torque with the other joint's PID closed).
"""

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import scarapid
from scarapid.control import sampled_loop

# run as a script, or by sphinx-gallery (no __file__; the working directory is examples/)
here = Path(__file__).resolve().parent if "__file__" in globals() else Path.cwd()
sc = scarapid.load_scenario(here / "loop_shaping_pid_on_zhang_move.toml")
design = sc.controller.loop_shaping_of(sc)
for k, j in enumerate(design.joints):
    print(f"joint {k + 1}: J = {j.J:.4g} kg*m^2, K_P = {j.KP:.6g} N*m/rad, K_I = {j.KI:.6g} N*m/(rad*s), "
          f"K_D = {j.KD:.6g} N*m*s/rad")

# %%
# ``Scenario.margins`` gives the margins of the scenario's own sampled loop, each joint cut at its
# torque with the other closed. At the start of this move the arm's coupling is strong
# (M_12^2 / (M_11 M_22) = 0.48), so these loops are not the decoupled ones the design shaped: joint
# 1 crosses lower, joint 2 far higher.

margins = sc.margins(0.0)
print("| joint | designed | the scenario's loop at t = 0 |")
print("|---|---|---|")
for k, (j, m) in enumerate(zip(design.joints, margins)):
    print(f"| {k + 1} | {j.crossover_rad_s:g} rad/s, {j.phase_margin_deg:g}° | "
          f"{m['gain_crossover_rad_s']:.1f} rad/s, {m['phase_margin_deg']:.1f}° |")

# %%
# The Bode plot of each joint's loop gain L: the designed loop (solid) crosses 0 dB at the
# crossover asked for, where its phase is the margin above -180 deg; the scenario's coupled loop
# (dashed) is what the run sees.

Ts = sc.controller.sample_time_s
w = np.geomspace(1.0, np.pi / Ts, 1500)[:-1]
z = np.exp(1j * w * Ts)
loop = sampled_loop(sc, 0.0)
fig, axes = plt.subplots(2, 2, sharex=True, figsize=(10, 6.5), layout="constrained")
for k, j in enumerate(design.joints):
    L = loop.loop_gain(k)
    A, B, C = (np.asarray(M) for M in (L.A, L.B, L.C))
    coupled = (C @ np.linalg.solve(z[:, None, None] * np.eye(A.shape[0]) - A, B))[:, 0, 0]
    wc, pm = j.crossover_rad_s, j.phase_margin_deg
    at = int(np.argmin(np.abs(w - wc)))
    for resp, style, label in ((j.response(w), "-", "designed (decoupled plant)"),
                               (coupled, "--", "scenario's loop at t = 0 (coupled arm)")):
        phase = np.degrees(np.unwrap(np.angle(resp)))
        phase -= 360.0 * np.ceil(phase[at] / 360.0)  # the branch with the phase at crossover in (-360, 0] deg
        axes[0, k].semilogx(w, 20 * np.log10(np.abs(resp)), style, label=label)
        axes[1, k].semilogx(w, phase, style, label=label)
    axes[0, k].axhline(0.0, color="k", lw=0.6)
    axes[1, k].axhline(-180.0, color="k", lw=0.6)
    for ax in axes[:, k]:
        ax.axvline(wc, color="0.5", lw=0.6, ls=":")
    axes[1, k].annotate(f"PM = {pm:g}°", (wc, -180.0 + pm), xytext=(8, 8), textcoords="offset points")
    axes[1, k].plot([wc, wc], [-180.0, -180.0 + pm], color="C0", lw=2)
    axes[0, k].set_title(f"joint {k + 1}: crossover {wc:g} rad/s, phase margin {pm:g}°")
    axes[0, k].set_ylabel("magnitude |L| (dB)")
    axes[1, k].set_ylabel("phase arg L (deg)")
    axes[1, k].set_xlabel("frequency ω (rad/s)")
    axes[1, k].set_ylim(-400.0, -60.0)
    for ax in axes[:, k]:
        ax.grid(True, which="both", alpha=0.3)
axes[0, 0].legend(loc="lower left")
fig.suptitle("Loop gain of each joint, 1 kHz digital PID from design = \"loop_shaping\" (Zhang's move, t = 0)")
