"""Comparison controllers on the same cases (Ngamsom compares with sliding mode; computed torque added).

* Sliding mode with a boundary layer: s = e_dot + lambda e,
  T_c = M_hat(q) (r_ddot + lambda e_dot + k sat(s / phi)) + h_hat(q, q_dot),
  so that s_dot = -k sat(s / phi) - M^-1 T_d + (model mismatch). M_hat, h_hat
  use a constant payload estimate, the mean payload k_mp (``estimate = "mean"``).
  k must exceed |M^-1 T_d|: with |T_d| = 5 N*m and the rows of B (|B| row
  sums up to about 2.9 and 11 kg^-1 m^-2) that is about 15 and 55 rad/s^2;
  the defaults (``scarapid.scenario.controller.SlidingMode``) are 30 and 80
  rad/s^2, lambda = 10 1/s and phi = 0.05 rad/s.
* Computed-torque PID: T_c = M_hat (r_ddot + Kd e_dot + Kp e + Ki int e) + h_hat,
  with (s + 40)^3 per joint (a bandwidth well above the 10 rad/s fundamental of
  the disturbance): Kp = 4800, Kd = 120, Ki = 64000 (``ComputedTorque``).

Each controller runs its four phases as one compiled batch.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Unpack

from scarapid._typing import ArrayLike, JSONDict
from scarapid.ngamsom.simulate import CONTROLLERS, PHASES, _CompareOptions, paper_metrics, run_phases


def compare(
    case: int = 1,
    phases: Sequence[str] = PHASES,
    K: ArrayLike | None = None,
    **options: Unpack[_CompareOptions],
) -> dict[str, dict[str, JSONDict]]:
    """The paper's metrics of PID, sliding mode and computed torque per phase.

    Each is :func:`~scarapid.ngamsom.simulate.paper_metrics` of one run.

    Parameters
    ----------
    case : int
        Case 1 (q(0) = (1.5, -1.5) rad) or 2 (e(0) = (0.05, 0.05) rad).
    phases : sequence of str
        Starting signs of the two square-wave disturbances, each "++", "+-", "-+" or "--".
    K : array_like, shape (2, 6), optional
        PID gain, T_c = -K (int e, e, e_dot) (default: the printed K).
    **options : keyword arguments
        Passed to :func:`scenario` (method, tolerances, controller parameters, ...).
    """
    out: dict[str, dict[str, JSONDict]] = {}
    t_end = options.get("t_end")  # the metrics' horizon is the runs' (for RK4 too, whose runs may go beyond)
    for ctrl in CONTROLLERS:
        runs = run_phases(case, phases, controller=ctrl, K=K if ctrl == "pid" else None, **options)
        out[ctrl] = {ph: paper_metrics(r, t_end) for ph, r in runs.items()}
    return out
