"""
The standard SCARA cycle in the plane
=====================================

``[reference] kind = "adept_cycle"``: 25 mm up, 305 mm across, 25 mm down, and back. With
corner rounding r the across move starts when the up move has r still to rise and the down
move when the across move has r still to go. A two-joint planar arm runs the planar projection:
the across move and back, at rest at each end while the vertical moves would run. The vertical
motion z(t) is planned too (what a 4-axis arm would add).
"""

import matplotlib.pyplot as plt
import numpy as np

from scarapid.scenario.format import section_from_table

ref = section_from_table("reference", {"kind": "adept_cycle", "start_m": [0.40, -0.15], "heading_rad": np.pi / 2,
                                       "speed_m_s": 1.0, "accel_m_s2": 10.0, "rounding_m": 0.01, "cycles": 2})
cyc = ref.cycle()
print(f"vertical moves {cyc.t_vertical_s:.4f} s, across {cyc.t_across_s:.4f} s, cycle {cyc.motion.period:.4f} s")

t = np.linspace(0.0, ref.horizon(), 4001)
P, V, _ = cyc.motion.evaluate(t)
z = cyc.vertical.evaluate(t)[0][:, 0]
across = (P - np.array(ref.start_m)) @ np.array([0.0, 1.0])

# %%
# The across coordinate (what the planar arm runs) and the height (what it leaves out).

fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(7, 6), sharex=True, layout="constrained")
ax1.plot(t, 1e3 * across, label="across (planar reference)")
ax1.plot(t, 10 * 1e3 * z, label="height x 10 (not run by a planar arm)")
ax1.set_ylabel("distance [mm]")
ax1.grid(True, alpha=0.3)
ax1.legend()
ax2.plot(t, np.linalg.norm(V, axis=1))
ax2.set_xlabel("time t [s]")
ax2.set_ylabel("planar speed [m/s]")
ax2.grid(True, alpha=0.3)
ax1.set_title("Adept cycle, 2 cycles, rounding 10 mm")
plt.show()
