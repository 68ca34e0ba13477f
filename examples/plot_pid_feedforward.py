"""
PID with model feed-forward on Zhang's move
===========================================

The joint-torque PID placed by Zhang's Eq. 29 (p = 40 1/s, zeta = 0.9, omega_n = 40 rad/s) on
Zhang's LSPB move with the 2 kg tip mass: alone (``kind = "pid"``), and with the inverse dynamics
of the reference fed forward (``kind = "pid_ff"``), T_c = M_hat(q_d) q_d_ddot + h_hat(q_d, q_d_dot)
- K x, once with the internal model's payload exact and once without it (``estimate = "nominal"``).
The kind is not shipped: its closed loop is derived and compiled the first time it runs, then
cached.
"""

import matplotlib.pyplot as plt
import numpy as np

import scarapid

pid = {"kind": "pid", "design": "pole_placement", "p_per_s": [40.0, 40.0], "zeta": [0.9, 0.9],
       "omega_n_rad_s": [40.0, 40.0]}
base = scarapid.load_scenario("zhang").with_(
    controller=pid, simulation={"method": "dopri5", "rtol": 1e-10, "atol": 1e-12, "t_end": 1.5, "output_dt": 1e-3}
)
runs = {
    "pid": base,
    "pid_ff, nominal model (no payload)": base.with_(controller={**pid, "kind": "pid_ff", "estimate": "nominal"}),
    "pid_ff, exact model": base.with_(controller={**pid, "kind": "pid_ff", "estimate": "exact"}),
}

fig, (ax_q, ax_tip) = plt.subplots(2, 1, figsize=(8, 6), sharex=True, layout="constrained")
for label, sc in runs.items():
    res = sc.run()
    e = np.max(np.abs(res.e), axis=1)
    ax_q.semilogy(res.t, np.maximum(e, 1e-16), label=label)
    ax_tip.semilogy(res.t, np.maximum(1e3 * np.linalg.norm(res.tip_error, axis=1), 1e-13), label=label)
    m = res.metrics
    print(f"{label:<36} |e(t_f)| = {m['e_tf_mm']:.3g} mm, J = {m['J_mm2']:.3g} mm^2, "
          f"max |e| = {max(m['max_abs_e_rad']):.3g} rad, max |tau| = {max(m['max_abs_tau_Nm']):.3g} N*m")
for t in (1 / 3, 2 / 3, 1.0):  # the blends' ends: the reference's acceleration jumps there
    for ax in (ax_q, ax_tip):
        ax.axvline(t, color="0.8", lw=0.8, zorder=0)
ax_q.set_ylabel("max joint error |e_k| [rad]")
ax_tip.set_ylabel("tip error |P - P_d| [mm]")
ax_tip.set_xlabel("time t [s]")
ax_q.set_title("Zhang's LSPB move, 2 kg at the tip (grey: ends of the blends)")
ax_q.legend(fontsize=8)
for ax in (ax_q, ax_tip):
    ax.grid(True, which="both", alpha=0.3)

# %%
# With the exact model the error stays at the integrator's rounding: e = 0 is an exact solution of
# the loop, the feed-forward supplying all the torque the move needs. Without the payload in the
# model the PID corrects what the feed-forward misses, a fraction of its error alone (printed above).
