"""Your own control law against the built-in one it rewrites (scarapid.controllers.custom).

- ``custom_vs_builtin``: computed torque with a PID outer loop written as a custom law (the law of
  ``tests/test_custom_law.py``) against the built-in ``ctc`` kind, on Ngamsom's case 1 over 1 s
  (dopri5, rtol 1e-10), a 2000-run lockstep batch (payload mean varied), one thread, timed in
  alternating pairs; ratio = built-in time / custom time. Target: >= 0.95. The custom family is built
  (or loaded) before the timing, into a temporary cache.
"""

from __future__ import annotations

import json
import os
import tempfile

import numpy as np

from bench._timing import entry, paired_ratio


def ctc_law(s):
    kp, kd, ki = s.params["kp"], s.params["kd"], s.params["ki"]
    e, ed = s.q_ref - s.q, s.qd_ref - s.qd
    return s.M(s.q) @ (s.qdd_ref + kd * ed + kp * e + ki * s.xi) + s.h(s.q, s.qd)


def run() -> dict:
    import scarapid

    scarapid.controllers.custom("bench_ctc", ctc_law, params={"kp": 4800.0, "kd": 120.0, "ki": 64000.0})
    with tempfile.TemporaryDirectory(prefix="scarapid-bench-cache-") as cache:
        os.environ["SCARAPID_CACHE"] = cache
        try:
            builtin = scarapid.load_scenario("ngamsom-case1", {"simulation.t_end": 1.0, "controller.kind": "ctc"})
            custom = builtin.with_(controller={"kind": "custom", "law": "bench_ctc"})
            plans = builtin.plan, custom.plan
        finally:
            del os.environ["SCARAPID_CACHE"]
        n = 2000
        rng = np.random.default_rng(7)
        mp = rng.uniform(0.5, 1.5, n)

        def batch(pl):
            p = np.tile(pl.p, (n, 1))
            p[:, list(scarapid.signature(pl.rhs).params).index("mp_mean")] = mp
            kw = {"u": pl.u, "breakpoints": pl.breaks, "options": pl.options, "n_threads": 1}
            return lambda: scarapid.simulate_batch(pl.rhs, pl.timepts, pl.x0, p, **kw)

        ours, theirs = batch(plans[1]), batch(plans[0])
        np.testing.assert_allclose(ours().x, theirs().x, rtol=0, atol=1e-9)  # the same law, rounding apart
        ratio, t_custom, t_builtin = paired_ratio(ours, theirs, pairs=9)
    return {"custom_vs_builtin": entry(t_custom, ratio, "the built-in ctc kernel of the same law (target >= 0.95)",
                                       n, baseline_s=t_builtin)}


if __name__ == "__main__":
    print(json.dumps(run(), indent=2))
