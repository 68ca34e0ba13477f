"""
A path through via points
=========================

``[reference] kind = "path"``: linear segments with parabolic blends at the via points
(Craig §7.3). It stops at the first and last waypoint (and where a dwell is given) and flies
by the others, passing ``|dv| t_b / 8`` from each; every linear segment lies on the line between
its waypoints. ``repeat = 2`` runs two cycles out and back.
"""

import matplotlib.pyplot as plt
import numpy as np

from scarapid.scenario.format import section_from_table

ref = section_from_table("reference", {
    "kind": "path", "waypoints_m": [[0.45, -0.15], [0.45, 0.10], [0.30, 0.25], [0.20, 0.20]],
    "durations_s": [0.6, 0.5, 0.4], "accel_m_s2": 4.0, "repeat": 2, "dwell_s": [0.1, 0.0, 0.0, 0.2],
})
via = ref.via()
for k, t_k, tol in zip(via.visits, via.times, via.tolerances):
    print(f"waypoint {k} at t = {t_k:.4f} s: passes {1e3 * tol:.3f} mm from it")
print(f"cycle {via.motion.period:.4f} s, {via.motion.n_pieces} pieces, horizon {ref.horizon():.4f} s")

t = np.linspace(0.0, ref.horizon(), 4001)
P, V, _ = via.motion.evaluate(t)
W = np.array(ref.waypoints_m)

# %%
# The tip path in the plane with the waypoints, and the speed along it.

fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(9, 4), layout="constrained")
ax1.plot(P[:, 0], P[:, 1], label="tip path")
ax1.plot(W[:, 0], W[:, 1], "o--", color="k", lw=0.8, label="waypoints")
ax1.set_xlabel("x [m]")
ax1.set_ylabel("y [m]")
ax1.set_aspect("equal")
ax1.grid(True, alpha=0.3)
ax1.legend()
ax2.plot(t, np.linalg.norm(V, axis=1))
ax2.set_xlabel("time t [s]")
ax2.set_ylabel("speed |v| [m/s]")
ax2.grid(True, alpha=0.3)
fig.suptitle("path through via points, two cycles out and back")
plt.show()
