"""Drive and PID design (SPEC §4, Eq. 24-29): the appendix gains, back-out, J_m/r, transfer functions."""

import control
import numpy as np
import pytest

import scarapid
from scarapid.errors import DesignError, ParameterError
from scarapid.zhang import drive as DR

J_EFF = np.array([0.0060831, 0.0026601])
B_EFF = np.array([0.1, 0.1])
PRINTED = DR.Gains.of([9.003, 3.937], [72.997, 31.917], [0.302, 0.076])
PAPER_DESIGN = DR.PoleDesign.of(30.0, 0.9, 20.0)


def test_eq29_reproduces_the_appendix_gains():
    g = DR.design_gains(J_EFF, B_EFF, PAPER_DESIGN)
    for k in ("KP", "KI"):
        np.testing.assert_allclose(getattr(g, k), getattr(PRINTED, k), rtol=2e-3)
    # K_D: K_D1 = 0.30148 is within 0.2 % of 0.302; K_D2 = 0.07557 is 0.57 % below the printed 0.076
    # (it rounds to it). Both sit about 5e-4 N m s/rad below the print, as if B_eff were 0.0995.
    assert abs(g.KD[0] - 0.302) / 0.302 < 2e-3
    assert 5e-3 < abs(g.KD[1] - 0.076) / 0.076 < 6e-3
    np.testing.assert_allclose(g.KD, PRINTED.KD, rtol=0, atol=5.2e-4)


def test_design_places_the_poles():
    g = DR.design_gains(J_EFF, B_EFF, PAPER_DESIGN)
    for k in range(2):
        roots = np.sort_complex(np.roots(DR.characteristic(J_EFF, B_EFF, g, k)))
        want = np.sort_complex(PAPER_DESIGN.poles(k))
        np.testing.assert_allclose(roots, want, rtol=1e-10)
    # not the printed denominator (s + 30)(s^2 + 40 s + 476): that puts omega_n where zeta omega_n belongs
    den = np.polymul([1, 30], [1, 36, 400])
    np.testing.assert_allclose(DR.characteristic(J_EFF, B_EFF, g, 0) / J_EFF[0], den, rtol=1e-12)


def test_back_out_returns_the_design():
    rng = np.random.default_rng(3)
    for _ in range(20):
        d = DR.PoleDesign.of(rng.uniform(5, 80, 2), rng.uniform(0.3, 0.95, 2), rng.uniform(5, 50, 2))
        g = DR.design_gains(J_EFF, [0.01, 0.01], d)
        b = DR.back_out_poles(J_EFF, [0.01, 0.01], g)
        for k in ("p", "zeta", "omega_n"):
            np.testing.assert_allclose(getattr(b, k), getattr(d, k), rtol=1e-8)
    J, B, mismatch = DR.back_out_drive(PRINTED, PAPER_DESIGN)
    np.testing.assert_allclose(J, J_EFF, rtol=2e-3)
    np.testing.assert_allclose(B, B_EFF, rtol=1e-2)  # limited by K_D's three printed decimals
    assert np.all(mismatch < 2e-3)


def test_motor_inertia_and_gear_ratio_from_the_mass_matrix():
    arm = scarapid.model("zhang")  # m3 = 2 kg
    d = DR.solve_drive(J_EFF, B_EFF, arm)
    M = arm.mass_matrix([0.4, 1.3])
    # independent: uniform rods, D11 = (m1/3 + m2 + m3) L1^2, D22 = (m2/3 + m3) L2^2 (physical convention)
    D11, D22 = (10 / 3 + 5 + 2) * 0.3**2, (5 / 3 + 2) * 0.25**2
    np.testing.assert_allclose([M[0, 0], M[1, 1]], [D11, D22], rtol=1e-14)
    r2 = (J_EFF[0] - J_EFF[1]) / (D11 - D22)
    assert d.r == pytest.approx(np.sqrt(r2), rel=1e-12)
    assert d.J_m == pytest.approx(J_EFF[1] - r2 * D22, rel=1e-12)
    assert d.J_m > 0
    np.testing.assert_allclose(d.J_eff([D11, D22]), J_EFF, rtol=1e-12)
    with pytest.raises(DesignError, match="r\\^2"):
        DR.solve_drive([0.002, 0.006], B_EFF, arm)
    with pytest.raises(DesignError, match="J_m"):
        DR.solve_drive([0.0060831, 0.0001], B_EFF, arm)


def test_bad_design_inputs():
    for bad in ([0.0, 1.0], [-1.0, 1.0], [np.nan, 1.0]):
        with pytest.raises(ParameterError):
            DR.design_gains(bad, B_EFF, PAPER_DESIGN)
        with pytest.raises(ParameterError):
            DR.design_gains(J_EFF, bad, PAPER_DESIGN)
        with pytest.raises(ParameterError):
            DR.Gains.of(bad, [1, 1], [1, 1])
    with pytest.raises(DesignError, match="K_D"):
        DR.design_gains(J_EFF, [1.0, 1.0], PAPER_DESIGN)  # B_eff larger than the poles need


def test_transfer_functions_and_step_metrics():
    g = PRINTED
    for k in range(2):
        ref, dist = DR.transfer_functions(J_EFF, B_EFF, g, 0.07, k)
        assert isinstance(ref, control.TransferFunction)
        assert control.dcgain(ref) == pytest.approx(1.0, rel=1e-12)  # integral action: no steady error
        assert control.dcgain(dist) == pytest.approx(0.0, abs=1e-15)  # constant disturbance rejected
        np.testing.assert_allclose(
            np.sort_complex(ref.poles()),
            np.sort_complex(np.roots([J_EFF[k], B_EFF[k] + g.KD[k], g.KP[k], g.KI[k]])),
            rtol=1e-9,
        )
    rep = DR.joint_report(J_EFF, B_EFF, g, 0.07)
    for j in rep:
        st = j["step"]
        assert 0 < st["RiseTime"] < st["SettlingTime"] < 1.0
        assert st["Overshoot"] > 0  # zeros of K_D s^2 + K_P s + K_I: the design is not critically damped
        # check the settling time against a simulated step of the same transfer function
        ref, _ = DR.transfer_functions(J_EFF, B_EFF, g, 0.07, j["joint"] - 1)
        t = np.linspace(0, 2, 20001)
        y = control.step_response(ref, t).outputs
        outside = np.flatnonzero(np.abs(y - 1) > 0.02)
        assert t[outside[-1]] == pytest.approx(st["SettlingTime"], abs=5e-3)  # step_info uses its own grid
