"""
A quintic point-to-point move
=============================

``[reference] kind = "quintic"``: from rest to rest in ``t_f_s`` with zero velocity and
acceleration at both ends, start + (end - start)(10 u^3 - 15 u^4 + 6 u^5), u = t / t_f. Here a
straight tip move of the Adept 550 (tip space, through the inverse kinematics); ``q_start_rad``
and ``q_end_rad`` make it a joint-space move. The reference is planned from the same table a
scenario file holds; its numbers are what the generated ``ppoly_tip`` reference evaluates.
"""

import matplotlib.pyplot as plt
import numpy as np

from scarapid.scenario.format import section_from_table

ref = section_from_table("reference", {"kind": "quintic", "start_m": [0.45, -0.15], "end_m": [0.30, 0.25],
                                       "t_f_s": 0.8})
motion = ref.path()
print(f"{motion.n_pieces} piece, horizon {ref.horizon():g} s, kinks {ref.kinks(None)} s")

t = np.linspace(-0.1, 0.9, 1001)
P, V, A = motion.evaluate(t)
J = motion.jerk(t)

# %%
# The velocity and the acceleration start and end at zero (the acceleration is continuous); the
# jerk jumps at 0 and t_f, the times where the integrator restarts.

fig, axes = plt.subplots(4, 1, figsize=(7, 8), sharex=True, layout="constrained")
for ax, y, label in zip(axes, (P, V, A, J), ("position [m]", "velocity [m/s]", "acceleration [m/s^2]",
                                             "jerk [m/s^3]")):
    ax.plot(t, y[:, 0], label="x")
    ax.plot(t, y[:, 1], label="y")
    ax.set_ylabel(label)
    ax.grid(True, alpha=0.3)
axes[0].legend()
axes[-1].set_xlabel("time t [s]")
axes[0].set_title("quintic move (0.45, -0.15) m to (0.30, 0.25) m in 0.8 s")
plt.show()
