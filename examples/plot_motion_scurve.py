"""
A jerk-limited S-curve move
===========================

``[reference] kind = "scurve"``: each axis's minimum-time double-S within its speed,
acceleration and jerk limits (Biagiotti & Melchiorri §3.4); the slowest axis sets the duration
and the other runs its own profile stretched to it, so both end together and every limit holds.
Here x travels 150 mm and y 400 mm: y is the slower and reaches its speed and acceleration
limits; x runs its own profile stretched to y's duration and stays below its limits.
``straight = true`` puts both axes on one shared profile (the straight line; here y binds it
too, so it takes the same time).
"""

import matplotlib.pyplot as plt
import numpy as np

from scarapid.scenario.format import section_from_table

table = {"kind": "scurve", "start_m": [0.45, -0.15], "end_m": [0.30, 0.25], "v_max_m_s": [0.5, 0.8],
         "a_max_m_s2": [4.0, 4.0], "j_max_m_s3": [60.0, 80.0]}
ref = section_from_table("reference", table)
for axis, p in zip("xy", ref.profiles()):
    print(f"{axis}: T_j = {p.T_j:.4f} s, T_a = {p.T_a:.4f} s, T_v = {p.T_v:.4f} s, peak speed {p.v_lim:.4f} m/s, "
          f"peak acceleration {p.a_lim:.4f} m/s^2, jerk {p.jerk:.4f} m/s^3")
straight = section_from_table("reference", {**table, "straight": True})
print(f"duration {ref.horizon():.4f} s per axis, {straight.horizon():.4f} s on the straight line")

t = np.linspace(-0.05, ref.horizon() + 0.05, 2001)
_, V, A = ref.path().evaluate(t)
J = ref.path().jerk(t)

# %%
# The speed, acceleration and jerk of each axis against its limits (dashed).

fig, axes = plt.subplots(3, 1, figsize=(7, 7), sharex=True, layout="constrained")
limits = (table["v_max_m_s"], table["a_max_m_s2"], table["j_max_m_s3"])
for ax, y, lim, label in zip(axes, (V, A, J), limits, ("velocity [m/s]", "acceleration [m/s^2]", "jerk [m/s^3]")):
    for i, (axis, color) in enumerate(zip("xy", ("C0", "C1"))):
        ax.plot(t, y[:, i], color=color, label=axis)
        ax.axhline(lim[i], color=color, ls="--", lw=0.8)
        ax.axhline(-lim[i], color=color, ls="--", lw=0.8)
    ax.set_ylabel(label)
    ax.grid(True, alpha=0.3)
axes[0].legend()
axes[-1].set_xlabel("time t [s]")
axes[0].set_title("S-curve per axis, synchronised (limits dashed)")
plt.show()
