"""Coupled closed loop (SPEC §4): formulations I and II, integrators, divergence, conventions."""

import numpy as np
import pytest

from scarapid.errors import IntegrationError
from scarapid.kernels import as_matrix, evaluate
from scarapid.scenario.loops import closed_loop_entry
from scarapid.zhang import config, study
from scarapid.zhang.drive import J_eff_of, drive_of, gains_of

RHS_I, RHS_II = "zhang_lspb_drive_pid_rhs", "zhang_lspb_drive_pid_x3_rhs"
U0 = np.zeros((1, 2))  # no disturbance torque


def build(**arm):
    return config.scenario(config.load(overrides={"arm": arm} if arm else None))


@pytest.fixture(scope="module")
def preset():
    return build()


def f(name, sc, t, x):
    """The generated closed loop at one (t, x)."""
    return evaluate(name, np.array([[t]]), np.asarray(x).reshape(1, -1), U0, sc.plan.p.reshape(1, -1))[0][0]


def simulate(sc, formulation="I", **simulation):
    return sc.with_(controller={"formulation": formulation}, simulation=simulation).run()


def e_mm(run):
    return 1e3 * run.tip_error


def spec_rhs_I(t, x, s):
    """SPEC §4 (I) typed from the text: c = (m2/2 + m3) L1 L2, d1, d2 with Eq. 28's gravity terms."""
    P = s.arm.params
    m1, m2, m3, L1, L2, g = P["m1"], P["m2"], s.payload.mass_kg, P["L1"], P["L2"], P["g_plane"]
    ref = s.reference_at([t])
    b, bd, z = x[0:2], x[2:4], x[4:6]
    e, ed = ref["q_d"][0] - b, ref["q_d_dot"][0] - bd
    c = (m2 / 2 + m3) * L1 * L2
    D = b[1] - b[0]
    grav = np.array([(m1 / 2 + m2 + m3) * g * L1 * np.cos(b[0]), (m2 / 2 + m3) * g * L2 * np.cos(b[1])])
    dr, gains, J = drive_of(s), gains_of(s), J_eff_of(s)
    r2 = dr.r**2
    A = np.array([[J[0], r2 * c * np.cos(D)], [r2 * c * np.cos(D), J[1]]])
    vel = np.array([-c * np.sin(D) * bd[1] ** 2, c * np.sin(D) * bd[0] ** 2])
    u = gains.KP * e + gains.KD * ed + gains.KI * z
    bdd = np.linalg.solve(A, u - dr.B_eff * bd - r2 * (vel + grav))
    return np.concatenate([bd, bdd, e])


@pytest.mark.parametrize("convention", ["physical", "paper"])
def test_generated_rhs_matches_spec_text(convention):
    s = build(convention=convention)
    rng = np.random.default_rng(11)
    for _ in range(50):
        t = rng.uniform(-0.1, 1.1)
        x = np.concatenate([rng.uniform(-np.pi, np.pi, 2), rng.uniform(-3, 3, 2), rng.uniform(-0.1, 0.1, 2)])
        np.testing.assert_allclose(f(RHS_I, s, t, x), spec_rhs_I(t, x, s), rtol=1e-11, atol=1e-11)


def test_formulation_II_is_the_time_derivative_of_I(preset):
    s = preset
    rng = np.random.default_rng(5)
    h = 1e-6
    for t in rng.uniform(0.05, 0.95, 10):
        x = np.concatenate([rng.uniform(0.5, 2.0, 2), rng.uniform(-2, 2, 2), rng.uniform(-0.05, 0.05, 2)])
        k = f(RHS_I, s, t, x)
        jerk_fd = (f(RHS_I, s, t + h, x + h * k)[2:4] - f(RHS_I, s, t - h, x - h * k)[2:4]) / (2 * h)
        X = np.concatenate([x[:4], k[2:4]])
        got = f(RHS_II, s, t, X)
        np.testing.assert_allclose(got[:4], X[2:6], rtol=0, atol=0)
        np.testing.assert_allclose(got[4:], jerk_fd, rtol=1e-6, atol=1e-5)


def test_jacobian_matches_finite_differences(preset):
    s = preset
    x = np.array([1.0, 0.2, 0.3, -0.4, 0.01, -0.02])
    A = as_matrix(f(closed_loop_entry(RHS_I)["jac_x"], s, 0.4, x).reshape(1, -1), (6, 6))[0]
    h = 1e-6
    for j in range(6):
        dx = np.zeros(6)
        dx[j] = h
        fp, fm = f(RHS_I, s, 0.4, x + dx), f(RHS_I, s, 0.4, x - dx)
        np.testing.assert_allclose(A[:, j], (fp - fm) / (2 * h), rtol=1e-6, atol=1e-6)


def test_formulations_agree_and_ab4_matches_adaptive(preset):
    s = preset
    tight = dict(method="dopri5", rtol=1e-12, atol=1e-14)
    r1 = simulate(s, "I", **tight)
    r2 = simulate(s, "II", **tight)
    assert abs(r1.metrics["e_tf_mm"] - r2.metrics["e_tf_mm"]) < 1e-6
    assert np.max(np.abs(e_mm(r1) - e_mm(r2))) < 1e-6
    ab4 = simulate(s, "I", method="ab4", dt=1e-3)
    assert abs(ab4.metrics["e_tf_mm"] - r1.metrics["e_tf_mm"]) < 1e-3
    assert np.max(np.abs(e_mm(ab4) - e_mm(r1))) < 1e-3
    # the run starts on the path, at rest
    assert np.all(np.abs(e_mm(r1)[0]) < 1e-12) and np.all(r1.x[0, 2:] == 0)


def test_ab4_at_10ms_is_reported_as_diverged(preset):
    with pytest.raises(IntegrationError, match=r"diverged at step \d+ \(t = "):
        preset.with_({"simulation.method": "ab4", "simulation.dt": 1e-2, "requirement.J_samples": 100}).run()


def test_preset_uses_the_printed_gains_and_is_evaluated(preset):
    s = preset
    assert gains_of(s).to_dict() == {"KP": [9.003, 3.937], "KI": [72.997, 31.917], "KD": [0.302, 0.076]}
    run = s.run()
    # J and |e(t_f)| recomputed from the error samples by hand
    e = e_mm(run)
    assert run.metrics["e_tf_mm"] == pytest.approx(np.hypot(*e[-1]), rel=1e-14)
    assert run.metrics["J_mm2"] == pytest.approx(np.sum(e[1:] ** 2) / (2 * 1000), rel=1e-12)
    # the error is the planned point minus the tip position of the simulated angles
    tip = s.arm.with_params(m_p=s.payload.mass_kg).fk(run.x[:, :2])
    np.testing.assert_allclose(e, 1e3 * (s.reference.path().evaluate(run.t)[0] - tip), rtol=0, atol=1e-10)
    s_ = study.run_summary(run)
    assert s_["requirement_met"] == {"e_tf": run.metrics["e_tf_mm"] <= 2.5, "J": run.metrics["J_mm2"] <= 2.5}


def test_paper_convention_adds_gravity_and_raises_the_error():
    phys, paper = build(), build(convention="paper")
    assert phys.arm.params["g_plane"] == 0 and paper.arm.params["g_plane"] == pytest.approx(9.81)
    # both conventions keep J_eff at the preset (J_m and r adapt to each D_kk)
    np.testing.assert_allclose(J_eff_of(paper), J_eff_of(phys), rtol=1e-12)
    rp, rq = phys.run(), paper.run()
    # gravity alone (paper convention with g switched off) versus on
    rn = paper.with_({"arm.g_plane": 0.0}).run()
    assert rq.metrics["J_mm2"] > rn.metrics["J_mm2"]
    assert rq.metrics["max_e_mm"] > rn.metrics["max_e_mm"]
    assert rq.metrics["J_mm2"] > rp.metrics["J_mm2"]


def test_decoupled_linearisation_is_the_per_joint_polynomial(preset):
    s = preset.with_({"controller.coupling": 0.0})
    A = as_matrix(f(closed_loop_entry(RHS_I)["jac_x"], s, 0.5, [1, 0.2, 0.3, -0.1, 0, 0]).reshape(1, -1), (6, 6))[0]
    J, dr, g = J_eff_of(s), drive_of(s), gains_of(s)
    got = np.sort_complex(np.linalg.eigvals(A))
    want = np.sort_complex(
        np.concatenate(
            [
                np.roots([J[k], dr.B_eff[k] + g.KD[k], g.KP[k], g.KI[k]])
                for k in range(2)
            ]
        )
    )
    np.testing.assert_allclose(got, want, rtol=1e-9)


def test_drive_torques_agree_between_formulations(preset):
    s = preset
    tight = dict(method="dopri5", rtol=1e-12, atol=1e-14)
    V1 = simulate(s, "I", **tight).tau
    V2 = simulate(s, "II", **tight).tau  # from the residual of I
    np.testing.assert_allclose(V2, V1, rtol=0, atol=1e-6 * np.max(np.abs(V1)))
    # at rest on the path at t = 0 the drive torque is zero (no gravity in the physical convention)
    assert np.all(V1[0] == 0)


def paper_eq36(t, X, s):
    """Eq. 36 typed from the paper's Eq. 31-32, with SPEC §4's corrections (K_PID beta once,
    C_PID = -(K_D beta_ddot^d + K_P beta_dot^d + K_I beta^d)); C_k = 0 (damping lives in B_eff)."""
    P = s.arm.params
    m1, m2, m3, L1, L2, g = P["m1"], P["m2"], s.payload.mass_kg, P["L1"], P["L2"], P["g_plane"]
    dr, gains = drive_of(s), gains_of(s)
    c, r2 = (m2 / 2 + m3) * L1 * L2, dr.r**2
    b, bd, bdd = X[0:2], X[2:4], X[4:6]
    D = b[1] - b[0]
    J, B, KP, KI, KD = J_eff_of(s), dr.B_eff, gains.KP, gains.KI, gains.KD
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
    ref = s.reference_at([t])
    C_pid = -(KD * ref["q_d_ddot"][0] + KP * ref["q_d_dot"][0] + KI * ref["q_d"][0])
    jerk = np.linalg.solve(D_pid, -(H_pid @ bdd + G_pid @ bd + KI * b + C_pid))
    return np.concatenate([bd, bdd, jerk])


@pytest.mark.parametrize("convention", ["physical", "paper"])
def test_formulation_II_matches_the_corrected_paper_eq36(convention):
    s = build(convention=convention)
    rng = np.random.default_rng(23)
    for _ in range(40):
        t = rng.uniform(0.0, 1.0)
        X = np.concatenate([rng.uniform(-np.pi, np.pi, 2), rng.uniform(-3, 3, 2), rng.uniform(-20, 20, 2)])
        np.testing.assert_allclose(f(RHS_II, s, t, X), paper_eq36(t, X, s), rtol=1e-10, atol=1e-9)


def test_run_plot_draws_the_error(preset):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    run = preset.run()
    ax = run.plot()[0]
    y = ax.lines[2].get_ydata()
    np.testing.assert_array_equal(y, np.linalg.norm(e_mm(run), axis=1))
    assert ax.get_xlabel() == "time t [s]" and "mm" in ax.get_ylabel()
    plt.close(ax.figure)
