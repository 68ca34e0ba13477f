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
from scarapid.bench.quick import LIMITS, TS, digital_joint_pid
from scarapid.bench.quick import python_pid_loop as _python_loop  # also timed by `scarapid bench --quick`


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
    joint = digital_joint_pid(zhang)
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
