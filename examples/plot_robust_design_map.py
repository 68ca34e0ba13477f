"""
Is my controller robust? The design map of your own arm
=======================================================

``examples/my_arm_uncertain.toml`` is the two-link arm of ``my_arm.toml`` with an operating set:
the payload anywhere in [0, 3] kg and both link masses known to +-10 %. Its error dynamics,
linearised along the move, are bounded element by element over that set (the sampled box), and
Theorem 1's max eig Z(rho, eta) is mapped over the Riccati design's (rho, eta): the map
``scarapid design-map examples/my_arm_uncertain.toml --n 60`` draws. A point is certified
where max eig Z < 0.
"""

from pathlib import Path

import numpy as np

import scarapid
from scarapid.design.riccati import zgrid
from scarapid.robust.commands import contour_plot

# run as a script, or by sphinx-gallery (no __file__; the working directory is examples/)
here = Path(__file__).resolve().parent if "__file__" in globals() else Path.cwd()
sc = scarapid.load_scenario(here / "my_arm_uncertain.toml")
bounds = sc.error_bounds()  # the sampled, refined element-wise bounds over the operating set
print(f"window {bounds.window_s} s, payload {bounds.mp_range_kg} kg, parameters {bounds.param_ranges}")

rho, eta = np.linspace(0.1, 10.0, 60), np.linspace(1.0, 200.0, 60)
grid = zgrid(rho, eta, bx=bounds.box())
print(f"{grid.n_negative} of {grid.max_eig.size} points certified; best max eig Z = {grid.minimum:.6g} "
      f"at (rho, eta) = {grid.argmin}")

# %%
# No point of the map is certified: the box treats every element of A and B as varying
# independently over its whole range, so some of its corners are unstable closed loops for
# every gain (``scarapid certify`` counts them). The certificate that holds for this arm is the
# LMI on the sampled true closed loops (see the guide page "Is my controller robust?").

fig = contour_plot(grid, grid.argmin)
