"""
How the tip mass degrades Zhang's loop
======================================

One compiled batch runs Zhang's preset with tip masses from 0 to 6 kg (the printed gains are
fixed). ``to_pandas`` turns the batch's metrics into a table, one row per run.
"""

import matplotlib.pyplot as plt
import numpy as np

import scarapid

sc = scarapid.load_scenario("zhang")
masses = np.linspace(0.0, 6.0, 13)
batch = scarapid.run_batch(sc, {"payload.mass_kg": masses}, signals=False)
table = batch.to_pandas()
table.insert(0, "m3_kg", masses)
print(table[["m3_kg", "e_tf_mm", "J_mm2", "max_e_mm", "requirement_met"]].to_string(index=False))

# %%
# The paper requires a tip error at t_f of at most 2.5 mm and J of at most 2.5 mm^2.

fig, ax = plt.subplots(figsize=(7, 4), layout="constrained")
ax.plot(masses, table["e_tf_mm"], "o-", label="|e(t_f)| [mm]")
ax.plot(masses, table["J_mm2"], "s-", label="J [mm^2]")
ax.axhline(sc.requirement.e_tf_max_mm, color="k", lw=0.8, ls="--", label="limit 2.5 (mm, mm^2)")
ax.set_xlabel("tip mass m3 [kg]")
ax.set_ylabel("|e(t_f)| [mm], J [mm^2]")
ax.set_title("Zhang's printed gains against the tip mass (AB4, 1 ms)")
ax.grid(True, alpha=0.3)
ax.legend()
