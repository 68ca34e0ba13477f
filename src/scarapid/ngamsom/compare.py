"""Comparison controllers on the same cases (SPEC §5, item 6).

* Sliding mode with a boundary layer: s = e_dot + lambda e,
  T_c = M_hat(q) (r_ddot + lambda e_dot + k sat(s / phi)) + h_hat(q, q_dot),
  so that s_dot = -k sat(s / phi) - M^-1 T_d + (model mismatch). M_hat, h_hat
  use a constant payload estimate mp_hat (default the mean payload k_mp).
  k must exceed |M^-1 T_d|: with |T_d| = 5 N*m and the rows of B (|B| row
  sums up to about 2.9 and 11 kg^-1 m^-2) that is about 15 and 55 rad/s^2;
  we use 30 and 80 rad/s^2, lambda = 10 1/s and phi = 0.05 rad/s.
* Computed-torque PID: T_c = M_hat (r_ddot + Kd e_dot + Kp e + Ki int e) + h_hat,
  with (s + 40)^3 per joint (a bandwidth well above the 10 rad/s fundamental of
  the disturbance): Kp = 4800, Kd = 120, Ki = 64000.
"""

from __future__ import annotations

from scarapid.ngamsom.simulate import PHASES, run

SMC_DEFAULT = {"lam1": 10.0, "lam2": 10.0, "ksm1": 30.0, "ksm2": 80.0, "phi": 0.05}
CTC_DEFAULT = {"kp1": 4800.0, "kp2": 4800.0, "kd1": 120.0, "kd2": 120.0, "ki1": 64000.0, "ki2": 64000.0}


def compare(case: int = 1, phases=PHASES, K=None, **options) -> dict:
    """Metrics of PID, sliding mode and computed torque per phase."""
    out = {}
    for ctrl in ("pid", "smc", "ctc"):
        out[ctrl] = {
            ph: run(case, ph, controller=ctrl, K=K if ctrl == "pid" else None, **options).metrics()
            for ph in phases
        }
    return out
