"""
Every example scenario, run
===========================

The TOML files in ``examples/`` cross the two papers' arms, references and controllers. Each is
loaded (strictly validated), run in compiled code and judged by its own requirement; the figure
shows each run's tracking error.
"""

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import scarapid

# run as a script, or by sphinx-gallery (no __file__; the working directory is examples/)
here = Path(__file__).resolve().parent if "__file__" in globals() else Path.cwd()
files = sorted(here.glob("*.toml"))

rows = []
fig, axes = plt.subplots(len(files), 1, figsize=(8, 2.2 * len(files)), layout="constrained")
for ax, path in zip(np.atleast_1d(axes), files):
    res = scarapid.load_scenario(path).run()
    m = res.metrics
    if res.tip_error is not None:
        ax.plot(res.t, 1e3 * np.linalg.norm(res.tip_error, axis=1), label="|tip error|")
        ax.set_ylabel("tip error [mm]")
        err = f"|e(t_f)| = {m['e_tf_mm']:.3g} mm, J = {m['J_mm2']:.3g} mm^2"
    else:
        for k in range(2):
            ax.plot(res.t, res.e[:, k], label=f"e{k + 1}")
        ax.set_ylabel("joint error [rad]")
        err = f"max |e| = {max(m['max_abs_e_rad']):.3g} rad"
    ax.set_xlabel("time t [s]")
    ax.set_title(f"{path.stem} ({res.rhs})", fontsize=9)
    ax.legend(fontsize=7)
    ax.grid(True, alpha=0.3)
    met = m["requirement_met"]
    rows.append((path.stem, err, f"{max(m['max_abs_tau_Nm']):.3g} N*m",
                 "-" if met is None else ("met" if met else "not met")))

# %%
# The metrics of every run (units in each entry):

width = max(len(r[0]) for r in rows)
for name, err, tau, met in rows:
    print(f"{name:<{width}}  {err:<42}  max |tau| = {tau:<10}  requirement {met}")
