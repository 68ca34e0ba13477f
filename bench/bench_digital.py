"""Digital controllers: the sampled loop against the continuous one, and against a Python control loop.

* ``digital_vs_continuous``: the Zhang preset (AB4, 1 ms) run as a 1 kHz digital controller against the
  same preset continuous, whole ``Scenario.run`` calls, timed alternately (ratio = continuous / digital;
  the target is >= 0.5, i.e. at most twice the cost per simulated second).
* ``digital_vs_python_loop``: a sampled, saturated joint PID on the Zhang arm and move, at 1 kHz with
  RK4, in the compiled loop against the same controller written in Python around the compiled plant
  (one ``scarapid.simulate`` call per sample). The two trajectories are checked to agree before timing.
"""

from __future__ import annotations

import numpy as np

import scarapid
from bench._timing import entry, median_of, paired_ratio

TS = 1e-3  # s
LIMITS = [8.0, 1.8]  # N*m, below the unlimited peaks (10.6, 2.2) N*m: the move saturates


def _python_loop(sc):
    """The digital PID of ``sc`` (backward Euler, no filter, no delay, saturation) as a Python loop.

    The plant is the compiled arm in joint coordinates (the uncontrolled loop of the same scenario:
    state (q, q_dot, an idle controller memory)) driven by the controller's torque as its input
    torque; the reference is evaluated once, vectorised.
    """
    plant = sc.with_({"controller": {"kind": "none", "sample_time_s": TS}, "actuator.torque_limit_Nm": None})
    pl = plant.plan
    K = sc.controller.gain(sc)
    lim = np.array(LIMITS)
    n = int(round(sc.t_end / TS))
    t = TS * np.arange(n + 1)
    ref = sc.reference_at(t)
    q_d, qd_d = ref["q_d"], ref["q_d_dot"]

    def run():
        x = pl.x0.copy()
        xi = np.zeros(2)
        y_prev = x[0:2] - TS * x[2:4]
        u = np.zeros(5)  # (input torque, no noise, no sample: the plant's own controller stays idle)
        q = np.empty((n + 1, 2))
        for k in range(n + 1):
            y = x[0:2]  # measured angles
            q[k] = y
            if k == n:
                break
            e = q_d[k] - y
            ed = qd_d[k] - (y - y_prev) / TS
            xi = xi + TS * e
            u[:2] = np.clip(-K @ np.concatenate([xi, e, ed]), -lim, lim)
            y_prev = y
            x = scarapid.simulate(pl.rhs, t[k : k + 2], x, pl.p, u=u, method="rk4", dt=TS).x[-1]
        return q

    return run


def run() -> dict:
    zhang = scarapid.load_scenario("zhang")
    digital = zhang.with_({"controller.sample_time_s": TS})
    ratio, t_digital, t_cont = paired_ratio(digital.run, zhang.run, pairs=31)
    out = {
        "digital_vs_continuous": entry(
            t_digital, t_cont / t_digital,
            f"the Zhang preset continuous (AB4 1 ms, 1 s move): {t_cont:.4g} s per run; ours: the same at "
            f"T_s = {TS * 1e3:g} ms (ratio = continuous / digital, target >= 0.5)", 31, paired_ratio=ratio,
        ),
    }
    joint = zhang.with_({"controller": {"kind": "pid", "design": "pole_placement", "p_per_s": [40.0, 40.0],
                                        "zeta": [1.0, 1.0], "omega_n_rad_s": [40.0, 40.0],
                                        "sample_time_s": TS},
                         "actuator.torque_limit_Nm": LIMITS, "simulation.method": "rk4"})
    python = _python_loop(joint)
    compiled = joint.run()
    assert np.all(np.any(np.abs(compiled.tau) == LIMITS, axis=0))  # both joints saturate
    np.testing.assert_allclose(python(), compiled.q, rtol=0, atol=1e-9)  # the same controller, the same plant
    ours = median_of(joint.run, 31)
    base = median_of(python, 5)
    steps = int(round(joint.t_end / TS))
    out["digital_vs_python_loop"] = entry(
        ours, base / ours,
        f"a Python PID loop around the compiled plant (one simulate call per {TS * 1e3:g} ms sample): "
        f"{base:.4g} s per run, {1e6 * base / steps:.3g} us per sample; ours {1e6 * ours / steps:.3g} us per "
        "sample", 31,
    )
    return out
