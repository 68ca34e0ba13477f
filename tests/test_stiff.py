"""RODAS4, the stiff method: order, tolerance proportionality, dense output, stiff problems, limits.

References are independent of the method under test: Dormand-Prince at
rtol 1e-13, and the theory of a 4th-order method (errors fall 16x when the
step halves).
"""

from __future__ import annotations

import numpy as np
import pytest

import scarapid

X0 = np.array([0.4, 1.2, 2.0, -3.0])
TAU = np.array([0.5, -0.3])


@pytest.fixture(scope="module")
def arm():
    return scarapid.model("ngamsom")


def test_fourth_order_on_a_constant_step(arm):
    """h0 = hmax = h with tolerances that accept every step: error ratios 16 +- 3 per halving (measured 14.9-17.5)."""
    t = np.linspace(0, 1, 11)
    ref = arm.simulate(t, X0, tau=TAU, rtol=1e-13, atol=1e-15)
    errs = []
    for h in (0.02, 0.01, 0.005, 0.0025):
        res = arm.simulate(t, X0, tau=TAU, method="rodas4", h0=h, hmax=h, rtol=1e6, atol=1e6)
        assert res.stats["n_steps"] == round(1 / h) and res.stats["n_rejected"] == 0
        errs.append(np.abs(res.x - ref.x).max())
    ratios = [errs[i] / errs[i + 1] for i in range(3)]
    assert all(13 < r < 19 for r in ratios), ratios


def test_error_proportional_to_the_tolerance_on_the_dense_output(arm):
    """At 201 output times (dense output between steps) the error stays within 2x the local tolerance
    (measured 0.92-1.13x) and falls by 5-20x per decade of rtol (measured 8.3-12.6x)."""
    t = np.linspace(0, 2, 201)
    ref = arm.simulate(t, X0, tau=TAU, rtol=1e-13, atol=1e-15)
    errors = []
    for rtol in (1e-6, 1e-7, 1e-8, 1e-9, 1e-10):
        atol = 1e-2 * rtol
        res = arm.simulate(t, X0, tau=TAU, method="rodas4", rtol=rtol, atol=atol)
        err = np.abs(res.x - ref.x)
        assert np.max(err / (atol + rtol * np.abs(ref.x))) < 2.0, rtol
        errors.append(err.max())
    for a, b in zip(errors, errors[1:]):
        assert 5 < a / b < 20, errors


def test_stiff_damper_takes_few_steps_and_agrees(arm):
    """C/M ~ 1e4 1/s: Dormand-Prince is stability-bound (9702 steps), RODAS4 is not (355)."""
    stiff = scarapid.model("zhang").with_params(C1=5e3, C2=5e3)
    t = np.linspace(0, 1, 11)
    explicit = stiff.simulate(t, X0, method="dopri5", rtol=1e-8, atol=1e-10)
    implicit = stiff.simulate(t, X0, method="rodas4", rtol=1e-8, atol=1e-10)
    assert implicit.stats["n_steps"] * 20 < explicit.stats["n_steps"]
    np.testing.assert_allclose(implicit.x, explicit.x, rtol=0, atol=1e-8)


def test_breakpoints_restart_and_the_step_limit(arm):
    u = np.array([[0.5, -0.3], [-2.0, 1.0]])
    t = np.linspace(0, 1.5, 151)
    whole = arm.simulate(t, X0, tau=u, breakpoints=[0.7], method="rodas4", rtol=1e-10, atol=1e-12)
    ref = arm.simulate(t, X0, tau=u, breakpoints=[0.7], rtol=1e-13, atol=1e-15)
    np.testing.assert_allclose(whole.x, ref.x, rtol=0, atol=1e-8)
    with pytest.raises(scarapid.IntegrationError, match="rodas4.*step limit"):
        arm.simulate(t, X0, tau=u, breakpoints=[0.7], method="rodas4", max_steps=5)
