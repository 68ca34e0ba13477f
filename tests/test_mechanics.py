"""The derived dynamics against the papers' printed forms and physical laws."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

import scarapid
from codegen.models import arm as arm_mod
from tests.samplers import arm_params

N = 200


def _params(rng, model, n=N):
    p = arm_params(rng, model, n)
    return p, [dict(zip(arm_mod.NAMES, row)) for row in p]


def test_ngamsom_matches_printed_eq1(rng):
    """Ngamsom Eq. 1 (M and C) with a1, a2, a3 as printed."""
    p, prm = _params(rng, "ngamsom")
    q = rng.uniform(-np.pi, np.pi, (N, 2))
    qd = rng.uniform(-3, 3, (N, 2))
    M = scarapid.kernels.as_matrix(scarapid.evaluate("ngamsom_mass_matrix", q, p)[0], (2, 2))
    p0 = p.copy()
    names = list(arm_mod.NAMES)
    p0[:, [names.index("g_plane"), names.index("C1"), names.index("C2")]] = 0  # Eq. 1 has neither
    h = scarapid.evaluate("ngamsom_bias", q, qd, p0)[0]
    for i, d in enumerate(prm):
        a1 = d["m1"] * d["Lc1"] ** 2 + (d["m2"] + d["m_p"]) * d["L1"] ** 2 + d["I1"]
        a2 = d["m2"] * d["Lc2"] ** 2 + d["m_p"] * d["L2"] ** 2 + d["I2"] + d["I_p"]
        a3 = d["L1"] * (d["m2"] * d["Lc2"] + d["m_p"] * d["L2"])
        c2, s2 = np.cos(q[i, 1]), np.sin(q[i, 1])
        want_M = [[a1 + a2 + 2 * a3 * c2, a2 + a3 * c2], [a2 + a3 * c2, a2]]
        want_C = [-a3 * (2 * qd[i, 0] * qd[i, 1] + qd[i, 1] ** 2) * s2, a3 * qd[i, 0] ** 2 * s2]
        np.testing.assert_allclose(M[i], want_M, rtol=1e-12)
        np.testing.assert_allclose(h[i], want_C, rtol=1e-11, atol=1e-12 * np.abs(want_M).max())


def _zhang_printed(convention):
    """Zhang's Eq. 21-22 (spring dropped, Eq. 15 corrected) as CasADi expressions."""
    p, prm = arm_mod.param_symbols()
    b, bd = ca.SX.sym("b", 2), ca.SX.sym("bd", 2)
    m1, m2, m3, L1, L2, g = (prm[k] for k in ("m1", "m2", "m_p", "L1", "L2", "g_plane"))
    k = ca.SX(7.0 / 12.0) if convention == "paper" else ca.SX(1.0 / 3.0)
    c = (m2 / 2 + m3) * L1 * L2
    D = ca.vertcat(
        ca.horzcat((k * m1 + m2 + m3) * L1**2, c * ca.cos(b[1] - b[0])),
        ca.horzcat(c * ca.cos(b[1] - b[0]), (k * m2 + m3) * L2**2),
    )
    H = ca.vertcat(ca.horzcat(0, -c * ca.sin(b[1] - b[0]) * bd[1]), ca.horzcat(c * ca.sin(b[1] - b[0]) * bd[0], 0))
    G = ca.vertcat((m1 / 2 + m2 + m3) * g * L1 * ca.cos(b[0]), (m2 / 2 + m3) * g * L2 * ca.cos(b[1]))
    return p, prm, b, bd, D, ca.mtimes(H, bd), G


@pytest.mark.parametrize("convention", ["paper", "physical"])
def test_zhang_matches_printed_eq21_22(convention):
    """Derived D, H*bd, G equal Eq. 21-22 as expressions, with uniform-rod parameters substituted.

    The paper convention is I = m L^2/3 (hence 7/12) with gravity; the physical
    one I = m L^2/12 (hence 1/3). The check is symbolic: the difference of the
    two expression graphs, simplified by CasADi, must vanish identically; where
    CasADi cannot simplify it, it is evaluated at 2000 random points instead.
    """
    p, prm, b, bd, D, Hbd, G = _zhang_printed(convention)
    rod = 1.0 / 3.0 if convention == "paper" else 1.0 / 12.0
    sub = dict(prm)
    sub.update(
        Lc1=prm["L1"] / 2,
        Lc2=prm["L2"] / 2,
        I1=rod * prm["m1"] * prm["L1"] ** 2,
        I2=rod * prm["m2"] * prm["L2"] ** 2,
        I_p=ca.SX(0),
        C1=ca.SX(0),
        C2=ca.SX(0),
    )
    if convention == "physical":
        sub["g_plane"] = ca.SX(0)
        G = ca.SX.zeros(2, 1)
    arm = arm_mod.TwoLinkArm("absolute")
    diffs = [arm.mass_matrix(b, sub) - D, arm.coriolis_vector(b, bd, sub) - Hbd, arm.gravity(b, sub) - G]
    f = ca.Function("diff", [b, bd, p], [ca.vec(d) for d in diffs])
    rng = np.random.default_rng(7)
    pts = rng.uniform(0.1, 3.0, (2000, arm_mod.NAMES.__len__()))
    bb, bbd = rng.uniform(-np.pi, np.pi, (2000, 2)), rng.uniform(-5, 5, (2000, 2))
    for out in f.map(2000)(bb.T, bbd.T, pts.T):
        assert np.max(np.abs(np.asarray(out))) < 1e-12


def test_physical_convention_has_one_third_and_no_gravity():
    arm = scarapid.model("zhang")
    m1, m2, m3, L1, L2 = (arm.params[k] for k in ("m1", "m2", "m_p", "L1", "L2"))
    D = arm.mass_matrix([0.3, 1.1])
    assert D[0, 0] == pytest.approx((m1 / 3 + m2 + m3) * L1**2, rel=1e-14)
    assert D[1, 1] == pytest.approx((m2 / 3 + m3) * L2**2, rel=1e-14)
    np.testing.assert_array_equal(arm.gravity([0.3, 1.1]), [0.0, 0.0])
    paper = scarapid.model("zhang", convention="paper")
    assert paper.mass_matrix([0.3, 1.1])[0, 0] == pytest.approx((7 * m1 / 12 + m2 + m3) * L1**2, rel=1e-14)
    assert paper.params["g_plane"] == 9.81


@pytest.mark.parametrize("model", ["zhang", "ngamsom"])
def test_mass_matrix_symmetric_positive_definite(model, rng):
    p, _ = _params(rng, model)
    q = rng.uniform(-10, 10, (N, 2))
    M = scarapid.kernels.as_matrix(scarapid.evaluate(f"{model}_mass_matrix", q, p)[0], (2, 2))
    np.testing.assert_array_equal(M, M.transpose(0, 2, 1))
    assert np.all(np.linalg.eigvalsh(M) > 0)


@pytest.mark.parametrize("model", ["zhang", "ngamsom"])
def test_mdot_minus_2c_is_skew(model, rng):
    """N = Mdot - 2C is skew-symmetric; Mdot by central differences along qd."""
    p, _ = _params(rng, model)
    q, qd = rng.uniform(-np.pi, np.pi, (N, 2)), rng.uniform(-3, 3, (N, 2))
    h = 1e-6
    Mp = scarapid.kernels.as_matrix(scarapid.evaluate(f"{model}_mass_matrix", q + h * qd, p)[0], (2, 2))
    Mm = scarapid.kernels.as_matrix(scarapid.evaluate(f"{model}_mass_matrix", q - h * qd, p)[0], (2, 2))
    C = scarapid.kernels.as_matrix(scarapid.evaluate(f"{model}_coriolis_matrix", q, qd, p)[0], (2, 2))
    Nmat = (Mp - Mm) / (2 * h) - 2 * C
    scale = np.abs(C).max()
    assert np.max(np.abs(Nmat + Nmat.transpose(0, 2, 1))) < 1e-7 * scale
    # and C qd + gravity + damping reproduces the bias vector
    g = scarapid.evaluate(f"{model}_gravity", q, p)[0]
    bias = scarapid.evaluate(f"{model}_bias", q, qd, p)[0]
    names = list(arm_mod.NAMES)
    damp = qd * p[:, [names.index("C1"), names.index("C2")]]
    np.testing.assert_allclose(
        np.einsum("nij,nj->ni", C, qd) + g + damp, bias, rtol=1e-10, atol=1e-12 * np.abs(bias).max()
    )


@pytest.mark.parametrize("coords", ["relative", "absolute"])
def test_lagrange_form_equals_christoffel_form(coords, rng):
    """d/dt(dT/dqd) - dT/dq (Lagrange, from T) equals C(q, qd) qd (Christoffel, from M)."""
    arm = arm_mod.TwoLinkArm(coords)
    p, prm = arm_mod.param_symbols()
    q, qd = ca.SX.sym("q", 2), ca.SX.sym("qd", 2)
    diff = arm.coriolis_vector(q, qd, prm) - ca.mtimes(arm.coriolis_matrix(q, qd, prm), qd)
    f = ca.Function("d", [q, qd, p], [diff]).map(1000)
    pts = arm_params(rng, "zhang", 1000)
    out = f(rng.uniform(-np.pi, np.pi, (2, 1000)), rng.uniform(-3, 3, (2, 1000)), pts.T)
    assert np.max(np.abs(np.asarray(out))) < 1e-13


@pytest.mark.parametrize("model", ["zhang", "ngamsom"])
def test_inverse_after_forward_dynamics_is_identity(model, rng):
    p, _ = _params(rng, model)
    q, qd, tau = rng.uniform(-np.pi, np.pi, (N, 2)), rng.uniform(-3, 3, (N, 2)), rng.uniform(-20, 20, (N, 2))
    qdd = scarapid.evaluate(f"{model}_forward_dynamics", q, qd, tau, p)[0]
    back = scarapid.evaluate(f"{model}_inverse_dynamics", q, qd, qdd, p)[0]
    np.testing.assert_allclose(back, tau, rtol=1e-11, atol=1e-11 * np.abs(tau).max())


@pytest.mark.parametrize("model", ["zhang", "ngamsom"])
def test_power_balance(model, rng):
    """dE/dt = tau.qd - damping power, with dE/dt from the kinetic/potential energy kernels."""
    p, _ = _params(rng, model)
    q, qd, tau = rng.uniform(-np.pi, np.pi, (N, 2)), rng.uniform(-3, 3, (N, 2)), rng.uniform(-5, 5, (N, 2))
    qdd = scarapid.evaluate(f"{model}_forward_dynamics", q, qd, tau, p)[0]
    h = 1e-6

    def energy(qq, vv):
        T, V = scarapid.evaluate(f"{model}_energy", qq, vv, p)
        return (T + V)[:, 0]

    dE = (energy(q + h * qd, qd + h * qdd) - energy(q - h * qd, qd - h * qdd)) / (2 * h)
    names = list(arm_mod.NAMES)
    c = p[:, [names.index("C1"), names.index("C2")]]
    power = np.sum(tau * qd, axis=1) - np.sum(c * qd**2, axis=1)
    np.testing.assert_allclose(dE, power, rtol=1e-6, atol=1e-6 * np.abs(power).max())


@pytest.mark.parametrize("model", ["zhang", "ngamsom"])
def test_energy_conserved_in_free_motion(model):
    """Undamped, unforced: relative energy drift below 1e-8 over 2 s (adaptive, rtol 1e-10)."""
    arm = scarapid.model(model, convention="paper" if model == "zhang" else None, C1=0, C2=0)
    t = np.linspace(0, 2, 401)
    res = arm.simulate(t, [0.4, 1.2, 2.0, -3.0], rtol=1e-10, atol=1e-12)
    T, V = arm.energy(res.x[:, :2], res.x[:, 2:])
    E = T + V
    scale = np.max(T) + np.max(np.abs(V))  # E(0) may be near 0 when gravity is on
    assert np.max(np.abs(E - E[0])) / scale < 1e-8


def _mujoco_xml(d):
    """A two-link planar arm in MJCF: hinges about z, gravity along -y, payload welded at the tip."""
    # MuJoCo checks the triangle inequality of principal inertias; the x/y ones play no role in
    # planar motion about z, so each body gets a spherical inertia with the model's z value.
    ip = max(d["I_p"], 1e-12)
    return f"""
<mujoco>
  <option gravity="0 {-d["g_plane"]} 0" integrator="RK4"/>
  <worldbody>
    <body name="link1">
      <joint name="j1" type="hinge" axis="0 0 1" damping="0"/>
      <inertial pos="{d["Lc1"]} 0 0" mass="{d["m1"]}" diaginertia="{d["I1"]} {d["I1"]} {d["I1"]}"/>
      <body name="link2" pos="{d["L1"]} 0 0">
        <joint name="j2" type="hinge" axis="0 0 1" damping="0"/>
        <inertial pos="{d["Lc2"]} 0 0" mass="{d["m2"]}" diaginertia="{d["I2"]} {d["I2"]} {d["I2"]}"/>
        <body name="payload" pos="{d["L2"]} 0 0">
          <inertial pos="0 0 0" mass="{max(d["m_p"], 1e-12)}" diaginertia="{ip} {ip} {ip}"/>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>"""


@pytest.mark.parametrize("model", ["ngamsom", "zhang"])
def test_against_mujoco(model, rng):
    """Mass matrix and bias forces agree with MuJoCo's rigid-body engine at random states and parameters."""
    mujoco = pytest.importorskip("mujoco")
    names = list(arm_mod.NAMES)
    S = np.array([[1.0, 0.0], [1.0, 1.0]])  # beta = S q_rel
    Sinv = np.linalg.inv(S)
    for _ in range(5):
        p = arm_params(rng, model, 1)
        p[0, [names.index("C1"), names.index("C2")]] = 0.0  # MuJoCo puts damping in passive forces
        d = dict(zip(names, p[0]))
        m = mujoco.MjModel.from_xml_string(_mujoco_xml(d))
        data = mujoco.MjData(m)
        for _ in range(20):
            q_rel = rng.uniform(-np.pi, np.pi, 2)
            qd_rel = rng.uniform(-3, 3, 2)
            data.qpos[:] = q_rel
            data.qvel[:] = qd_rel
            mujoco.mj_forward(m, data)
            M_mj = np.zeros((2, 2))
            mujoco.mj_fullM(m, data, M_mj)
            b_mj = data.qfrc_bias.copy()
            if model == "ngamsom":
                q, qd = q_rel, qd_rel
                M_want, b_want = M_mj, b_mj
            else:  # absolute angles: generalized forces transform with S^-T
                q, qd = S @ q_rel, S @ qd_rel
                M_want, b_want = Sinv.T @ M_mj @ Sinv, Sinv.T @ b_mj
            M = scarapid.kernels.as_matrix(scarapid.evaluate(f"{model}_mass_matrix", q[None], p)[0], (2, 2))[0]
            b = scarapid.evaluate(f"{model}_bias", q[None], qd[None], p)[0][0]
            scale = np.abs(M_want).max()
            np.testing.assert_allclose(M, M_want, rtol=1e-8, atol=1e-8 * scale)
            np.testing.assert_allclose(b, b_want, rtol=1e-8, atol=1e-8 * (np.abs(b_want).max() + scale))
