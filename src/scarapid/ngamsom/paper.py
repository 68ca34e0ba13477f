"""The numbers printed in Ngamsom's paper (§4), for comparison only."""

from __future__ import annotations

import numpy as np

#: nominal rows 5-6, columns 4-6 of A (A*)
A_STAR = np.array([[-0.30, -0.28, -0.42], [-2.56, -4.26, -2.49]])
#: nominal rows 5-6 of B (B*)
B_STAR = np.array([[-2.18, 1.74], [1.74, -8.98]])
#: Table 1: upper bounds of Delta A* (lower bounds 0)
TABLE1 = np.array([[1.75, 2.38, 2.00], [3.18, 4.70, 3.23]])
#: Table 2: upper bounds of Delta B* (lower bounds 0)
TABLE2 = np.array([[0.97, 1.92], [1.92, 5.08]])
#: the chosen design point and its printed max eig Z
RHO_STAR, ETA_STAR, MAX_EIG_Z = 3.0, 90.0, -0.04
#: the printed gain
K = np.array(
    [
        [-156.0, -10.9, -294.0, -5.5, -173.0, 2.4],
        [10.9, -156.0, 14.9, -260.0, 28.0, -150.0],
    ]
)
#: simulation claims: error band after 6 s (rad), torque bound after the
#: transient (N*m), initial torque bound in case 2 (N*m)
ERROR_BAND_RAD = 0.02
TORQUE_AFTER_TRANSIENT_NM = 7.5
CASE2_INITIAL_TORQUE_NM = 14.5
#: payload law: m_p = 0.3 m2 (sin t + 1), stated m_p,max = 0.6 m2; c_p
MP_FACTOR, CP = 0.3, 0.005
