"""Load study (critical m3) and the tuner (SPEC §4, issue items 5-6)."""

import numpy as np
import pytest

from scarapid.kernels import evaluate
from scarapid.zhang import config, study
from scarapid.zhang import load_study as LS
from scarapid.zhang import tune as TU
from scarapid.zhang.drive import J_eff_of, drive_of, gains_of


@pytest.fixture(scope="module")
def preset():
    return config.scenario(config.load())


def test_routh_limit_is_where_the_joint_polynomial_loses_stability(preset):
    s = preset
    crit = LS.routh_critical_m3(s)
    for k in range(2):
        for m, stable in ((crit[k] * (1 - 1e-6), True), (crit[k] * (1 + 1e-6), False)):
            sk = LS.with_m3(s, m)
            J, dr, g = J_eff_of(sk), drive_of(sk), gains_of(sk)
            roots = np.roots([J[k], dr.B_eff[k] + g.KD[k], g.KP[k], g.KI[k]])
            assert (np.max(roots.real) < 0) == stable
    # J_eff(m3) = J_m + r^2 D_kk(m3) reproduces the preset at m3 = 2 kg
    np.testing.assert_allclose(J_eff_of(LS.with_m3(s, 2.0)), [0.0060831, 0.0026601], rtol=1e-12)


def test_decoupled_linearisation_limit_equals_routh(preset):
    s = preset.with_({"controller.coupling": 0.0})
    t = LS.path_samples(s, 5)
    lin = LS.linear_critical_m3(s, t, 150.0)
    np.testing.assert_allclose(lin, np.min(LS.routh_critical_m3(s)), rtol=1e-8)


def test_reference_state_is_exact_tracking():
    # at rest after the move (gravity on) the linearisation point is an equilibrium of the loop, and
    # along the move its rates equal the reference's, so linearising there is consistent
    for conv in ("physical", "paper"):
        s = config.scenario(config.load(overrides={"arm": {"convention": conv}}))
        p = s.plan.p.reshape(1, -1)
        t = np.array([0.1, 0.5, 0.9, LS.rest_time(s)])
        x = LS.reference_state(s, t)
        f = evaluate(s.rhs, t.reshape(-1, 1), x, np.zeros((1, 2)), p)[0]
        ref = s.reference_at(t)
        np.testing.assert_allclose(f[:, 0:2], ref["q_d_dot"], rtol=0, atol=1e-15)
        np.testing.assert_allclose(f[:, 2:4], ref["q_d_ddot"], rtol=1e-10, atol=1e-10)
        np.testing.assert_allclose(f[:, 4:6], 0.0, atol=1e-15)
        np.testing.assert_allclose(f[-1], 0.0, atol=1e-12)


def test_nonlinear_bisection_brackets_the_linear_estimate(preset):
    s = preset
    # decoupled (and no gravity): the loop is linear, so the bracket must contain the Routh value
    s0 = s.with_({"controller.coupling": 0.0})
    nl = LS.nonlinear_critical_m3(s0, 150.0, hold=6.0, tol=0.05, n_threads=2)
    routh = np.min(LS.routh_critical_m3(s0))
    assert nl["stable_kg"] <= routh <= nl["unstable_kg"]
    assert nl["unstable_kg"] - nl["stable_kg"] <= 0.05
    assert np.min(LS.routh_critical_m3(s)) == routh


@pytest.mark.parametrize("convention", ["physical", "paper"])
def test_coupled_nonlinear_limit_is_near_the_rest_linearisation(convention):
    s = config.scenario(config.load(overrides={"arm": {"convention": convention}}))
    lin = LS.linear_critical_m3(s, np.array([LS.rest_time(s)]), 150.0)[0]
    nl = LS.nonlinear_critical_m3(s, 150.0, hold=6.0, tol=0.05, n_threads=2)
    # the move leaves a finite (about 0.02-0.05 rad) oscillation, so the nonlinear limit sits a little
    # above the small-signal one: within 0.2 %, never below it
    assert lin <= nl["unstable_kg"]
    assert nl["stable_kg"] <= lin * 1.002
    assert lin < np.min(LS.routh_critical_m3(s))  # the coupling lowers the limit


def test_tuner_design_meets_requirements_in_independent_resimulation(preset):
    s = preset
    cfg = config.load()
    b = study.bounds_from(cfg)
    r = TU.tune(s, b, popsize=6, maxiter=8, seed=1, n_threads=2, robust_n=5)
    d, g = r["design"], r["gains"]
    # gains are Eq. 29 of the returned design and inside the bounds
    KP, KI, KD = TU.gains_of(np.concatenate([d.p, d.zeta, d.omega_n]).reshape(1, -1), J_eff_of(s), drive_of(s).B_eff)
    np.testing.assert_allclose(g.KP, KP[0], rtol=1e-14)
    assert (
        np.all(g.KP <= b.KP_max)
        and np.all(g.KI <= b.KI_max)
        and np.all(0 < g.KD)
        and np.all(g.KD <= b.KD_max)
    )
    # independent re-simulation: formulation II, adaptive, tight tolerances
    chk = TU.with_gains(s, g).with_(
        controller={"formulation": "II"}, simulation={"method": "dopri5", "rtol": 1e-11, "atol": 1e-13}
    ).run()
    assert chk.metrics["e_tf_mm"] <= 2.5 and chk.metrics["J_mm2"] <= 2.5
    margin = min(1 - chk.metrics["e_tf_mm"] / 2.5, 1 - chk.metrics["J_mm2"] / 2.5)
    assert margin == pytest.approx(r["margin"], abs=1e-4)
    # better than the printed gains on the same plant
    base = s.run()
    assert margin > min(1 - base.metrics["e_tf_mm"] / 2.5, 1 - base.metrics["J_mm2"] / 2.5)
    assert len(r["robustness"]["m3_kg"]) == 5 and r["robustness"]["m3_kg"][-1] == pytest.approx(4.0)
