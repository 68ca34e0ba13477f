"""Coupled closed loop (SPEC §4): formulations I and II, integrators, divergence, conventions."""

from dataclasses import replace

import numpy as np
import pytest

from scarapid.errors import IntegrationError
from scarapid.kernels import as_matrix, evaluate
from scarapid.zhang import closed_loop as cl
from scarapid.zhang import config


def build(**arm):
    return config.build(config.load(overrides={"arm": arm} if arm else None))


@pytest.fixture(scope="module")
def preset():
    return build()


def spec_rhs_I(t, x, s: cl.Setup):
    """SPEC §4 (I) typed from the text: c = (m2/2 + m3) L1 L2, d1, d2 with Eq. 28's gravity terms."""
    P = s.arm.params
    m1, m2, m3, L1, L2, g = P["m1"], P["m2"], P["m_p"], P["L1"], P["L2"], P["g_plane"]
    ref = cl.reference(s.p(), [t])
    b, bd, z = x[0:2], x[2:4], x[4:6]
    e, ed = ref["beta_d"][0] - b, ref["beta_d_dot"][0] - bd
    c = (m2 / 2 + m3) * L1 * L2
    D = b[1] - b[0]
    grav = np.array([(m1 / 2 + m2 + m3) * g * L1 * np.cos(b[0]), (m2 / 2 + m3) * g * L2 * np.cos(b[1])])
    r2 = s.drive.r**2
    A = np.array([[s.J_eff[0], r2 * c * np.cos(D)], [r2 * c * np.cos(D), s.J_eff[1]]])
    vel = np.array([-c * np.sin(D) * bd[1] ** 2, c * np.sin(D) * bd[0] ** 2])
    u = s.gains.KP * e + s.gains.KD * ed + s.gains.KI * z
    bdd = np.linalg.solve(A, u - s.drive.B_eff * bd - r2 * (vel + grav))
    return np.concatenate([bd, bdd, e])


@pytest.mark.parametrize("convention", ["physical", "paper"])
def test_generated_rhs_matches_spec_text(convention):
    s = build(convention=convention)[0]
    rng = np.random.default_rng(11)
    p = s.p().reshape(1, -1)
    for _ in range(50):
        t = rng.uniform(-0.1, 1.1)
        x = np.concatenate([rng.uniform(-np.pi, np.pi, 2), rng.uniform(-3, 3, 2), rng.uniform(-0.1, 0.1, 2)])
        got = evaluate("zhang_closed_loop_rhs", np.array([[t]]), x.reshape(1, -1), p)[0][0]
        np.testing.assert_allclose(got, spec_rhs_I(t, x, s), rtol=1e-11, atol=1e-11)


def test_formulation_II_is_the_time_derivative_of_I(preset):
    s = preset[0]
    p = s.p().reshape(1, -1)
    rng = np.random.default_rng(5)
    h = 1e-6
    for t in rng.uniform(0.05, 0.95, 10):
        x = np.concatenate([rng.uniform(0.5, 2.0, 2), rng.uniform(-2, 2, 2), rng.uniform(-0.05, 0.05, 2)])

        def f(tt, xx):
            return evaluate("zhang_closed_loop_rhs", np.array([[tt]]), xx.reshape(1, -1), p)[0][0]

        k = f(t, x)
        jerk_fd = (f(t + h, x + h * k)[2:4] - f(t - h, x - h * k)[2:4]) / (2 * h)
        X = np.concatenate([x[:4], k[2:4]])
        got = evaluate("zhang_closed_loop_x3_rhs", np.array([[t]]), X.reshape(1, -1), p)[0][0]
        np.testing.assert_allclose(got[:4], X[2:6], rtol=0, atol=0)
        np.testing.assert_allclose(got[4:], jerk_fd, rtol=1e-6, atol=1e-5)


def test_jacobian_matches_finite_differences(preset):
    s = preset[0]
    p = s.p().reshape(1, -1)
    x = np.array([1.0, 0.2, 0.3, -0.4, 0.01, -0.02])
    t = np.array([[0.4]])
    A = as_matrix(evaluate("zhang_closed_loop_jac", t, x.reshape(1, -1), p)[0], (6, 6))[0]
    h = 1e-6
    for j in range(6):
        dx = np.zeros(6)
        dx[j] = h
        fp = evaluate("zhang_closed_loop_rhs", t, (x + dx).reshape(1, -1), p)[0][0]
        fm = evaluate("zhang_closed_loop_rhs", t, (x - dx).reshape(1, -1), p)[0][0]
        np.testing.assert_allclose(A[:, j], (fp - fm) / (2 * h), rtol=1e-6, atol=1e-6)


def test_formulations_agree_and_ab4_matches_adaptive(preset):
    s, req = preset[0], preset[1]
    tight = dict(method="dopri5", rtol=1e-12, atol=1e-14, requirement=req)
    r1 = cl.simulate(s, formulation="I", **tight)
    r2 = cl.simulate(s, formulation="II", **tight)
    assert abs(r1.metrics["e_tf_mm"] - r2.metrics["e_tf_mm"]) < 1e-6
    assert np.max(np.abs(r1.e_mm - r2.e_mm)) < 1e-6
    ab4 = cl.simulate(s, formulation="I", method="ab4", dt=1e-3, requirement=req)
    assert abs(ab4.metrics["e_tf_mm"] - r1.metrics["e_tf_mm"]) < 1e-3
    assert np.max(np.abs(ab4.e_mm - r1.e_mm)) < 1e-3
    # the run starts on the path, at rest
    assert np.all(np.abs(r1.e_mm[0]) < 1e-12) and np.all(r1.x[0, 2:] == 0)


def test_ab4_at_10ms_is_reported_as_diverged(preset):
    s = preset[0]
    with pytest.raises(IntegrationError, match=r"diverged at step \d+ \(t = "):
        cl.simulate(s, method="ab4", dt=1e-2, requirement=cl.Requirement(N=100))


def test_preset_uses_the_printed_gains_and_is_evaluated(preset):
    s, req = preset[0], preset[1]
    assert s.gains.as_dict() == {"KP": [9.003, 3.937], "KI": [72.997, 31.917], "KD": [0.302, 0.076]}
    run = cl.simulate(s, requirement=req)
    # J and |e(t_f)| recomputed from the error samples by hand
    e = run.e_mm
    assert run.metrics["e_tf_mm"] == pytest.approx(np.hypot(*e[-1]), rel=1e-14)
    assert run.metrics["J_mm2"] == pytest.approx(np.sum(e[1:] ** 2) / (2 * 1000), rel=1e-12)
    # the error is the planned point minus the tip position of the simulated angles
    tip = s.arm.fk(run.x[:, :2])
    np.testing.assert_allclose(e, 1e3 * (s.path.evaluate(run.t)[0] - tip), rtol=0, atol=1e-10)
    s_ = cl.run_summary(run, req)
    assert s_["requirement_met"] == {"e_tf": run.metrics["e_tf_mm"] <= 2.5, "J": run.metrics["J_mm2"] <= 2.5}


def test_paper_convention_adds_gravity_and_raises_the_error():
    phys, paper = build()[0], build(convention="paper")[0]
    assert phys.arm.params["g_plane"] == 0 and paper.arm.params["g_plane"] == pytest.approx(9.81)
    # both conventions keep J_eff at the preset (J_m and r adapt to each D_kk)
    np.testing.assert_allclose(paper.J_eff, phys.J_eff, rtol=1e-12)
    rp, rq = cl.simulate(phys), cl.simulate(paper)
    # gravity alone (paper convention with g switched off) versus on
    nog = replace(paper, arm=paper.arm.with_params(g_plane=0.0))
    rn = cl.simulate(nog)
    assert rq.metrics["J_mm2"] > rn.metrics["J_mm2"]
    assert rq.metrics["max_e_mm"] > rn.metrics["max_e_mm"]
    assert rq.metrics["J_mm2"] > rp.metrics["J_mm2"]


def test_decoupled_linearisation_is_the_per_joint_polynomial(preset):
    s = replace(preset[0], coupling=0.0)
    p = s.p().reshape(1, -1)
    A = as_matrix(
        evaluate("zhang_closed_loop_jac", np.array([[0.5]]), np.array([[1, 0.2, 0.3, -0.1, 0, 0]]), p)[0],
        (6, 6),
    )[0]
    got = np.sort_complex(np.linalg.eigvals(A))
    want = np.sort_complex(
        np.concatenate(
            [
                np.roots([s.J_eff[k], s.drive.B_eff[k] + s.gains.KD[k], s.gains.KP[k], s.gains.KI[k]])
                for k in range(2)
            ]
        )
    )
    np.testing.assert_allclose(got, want, rtol=1e-9)


def test_drive_torques_agree_between_formulations(preset):
    s, req = preset[0], preset[1]
    tight = dict(method="dopri5", rtol=1e-12, atol=1e-14, requirement=req)
    V1 = cl.simulate(s, formulation="I", **tight).torques()
    V2 = cl.simulate(s, formulation="II", **tight).torques()  # z recovered from the residual of I
    np.testing.assert_allclose(V2, V1, rtol=0, atol=1e-6 * np.max(np.abs(V1)))
    # at rest on the path at t = 0 the drive torque is zero (no gravity in the physical convention)
    assert np.all(V1[0] == 0)


def paper_eq36(t, X, s: cl.Setup):
    """Eq. 36 typed from the paper's Eq. 31-32, with SPEC §4's corrections (K_PID beta once,
    C_PID = -(K_D beta_ddot^d + K_P beta_dot^d + K_I beta^d)); C_k = 0 (damping lives in B_eff)."""
    P = s.arm.params
    m1, m2, m3, L1, L2, g = P["m1"], P["m2"], P["m_p"], P["L1"], P["L2"], P["g_plane"]
    c, r2 = (m2 / 2 + m3) * L1 * L2, s.drive.r**2
    b, bd, bdd = X[0:2], X[2:4], X[4:6]
    D = b[1] - b[0]
    J, B, KP, KI, KD = s.J_eff, s.drive.B_eff, s.gains.KP, s.gains.KI, s.gains.KD
    D_pid = np.array([[J[0], r2 * c * np.cos(D)], [r2 * c * np.cos(D), J[1]]])
    H_pid = np.array(
        [
            [B[0] + KD[0], -c * np.sin(D) * (3 * bd[1] - bd[0]) * r2],
            [-c * np.sin(D) * (bd[1] - 3 * bd[0]) * r2, B[1] + KD[1]],
        ]
    )
    G_pid = np.array(
        [
            [
                KP[0] - (m1 / 2 + m2 + m3) * g * L1 * np.sin(b[0]) * r2,
                -c * np.cos(D) * bd[1] * (bd[1] - bd[0]) * r2,
            ],
            [
                c * np.cos(D) * bd[0] * (bd[1] - bd[0]) * r2,
                KP[1] - (m2 / 2 + m3) * g * L2 * np.sin(b[1]) * r2,
            ],
        ]
    )
    ref = cl.reference(s.p(), [t])
    C_pid = -(KD * ref["beta_d_ddot"][0] + KP * ref["beta_d_dot"][0] + KI * ref["beta_d"][0])
    jerk = np.linalg.solve(D_pid, -(H_pid @ bdd + G_pid @ bd + KI * b + C_pid))
    return np.concatenate([bd, bdd, jerk])


@pytest.mark.parametrize("convention", ["physical", "paper"])
def test_formulation_II_matches_the_corrected_paper_eq36(convention):
    s = build(convention=convention)[0]
    p = s.p().reshape(1, -1)
    rng = np.random.default_rng(23)
    for _ in range(40):
        t = rng.uniform(0.0, 1.0)
        X = np.concatenate([rng.uniform(-np.pi, np.pi, 2), rng.uniform(-3, 3, 2), rng.uniform(-20, 20, 2)])
        got = evaluate("zhang_closed_loop_x3_rhs", np.array([[t]]), X.reshape(1, -1), p)[0][0]
        np.testing.assert_allclose(got, paper_eq36(t, X, s), rtol=1e-10, atol=1e-9)


def test_run_plot_draws_the_error(preset):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    run = cl.simulate(preset[0], requirement=preset[1])
    ax = run.plot()
    y = ax.lines[2].get_ydata()
    np.testing.assert_array_equal(y, np.linalg.norm(run.e_mm, axis=1))
    assert ax.get_xlabel() == "time t [s]" and "mm" in ax.get_ylabel()
    plt.close(ax.figure)
