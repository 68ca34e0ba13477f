"""The numbers printed in Zhang's paper (2010), for comparison only."""

from __future__ import annotations

#: the appendix gains (Eq. 29 with the design below, rounded)
PRINTED_GAINS = {"KP": [9.003, 3.937], "KI": [72.997, 31.917], "KD": [0.302, 0.076]}
#: the design poles that reproduce the appendix gains: p (1/s), zeta, omega_n (rad/s)
DESIGN = {"p": 30.0, "zeta": 0.9, "omega_n": 20.0}
#: how closely Eq. 29 with DESIGN reproduces the printed K_P and K_I (relative)
GAIN_TOLERANCE = 0.002
#: the printed denominator (s + 30)(s^2 + 40 s + 476), which puts omega_n where zeta omega_n belongs
PRINTED_DENOMINATOR = (30.0, 40.0, 476.0)
#: the printed results of the tracking simulation: |e(t_f)| (mm) and J (mm^2)
RESULTS = {"e_tf_mm": 1.94, "J_mm2": 2.38}
#: the requirement: |e(t_f)| <= 2.5 mm and J <= 2.5 mm^2
REQUIREMENT = {"e_tf_max_mm": 2.5, "J_max_mm2": 2.5}
#: the printed start of the move (m), beyond the Adept 550's reach
START_M = (0.508, 0.254)
