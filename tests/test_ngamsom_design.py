"""Riccati design, Theorem 1, the compiled Z grid and the certificates (SPEC §5)."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import solve_continuous_are

from scarapid._build import core
from scarapid.errors import DesignError, ParameterError
from scarapid.ngamsom import certify as C
from scarapid.ngamsom import design as D
from scarapid.ngamsom import paper
from scarapid.ngamsom.bounds import default_mp_max
from scarapid.ngamsom.error_dynamics import linearization

RNG = np.random.default_rng(5)
BOX = D.box("paper")


def test_printed_gain_is_reproduced_at_3_90():
    d = D.design(3, 90)
    tol = np.maximum(0.01 * np.abs(paper.K), 0.5)
    assert np.all(np.abs(d.K - paper.K) <= tol), d.K - paper.K
    assert d.abar_hurwitz


def test_newton_kleinman_matches_scipy():
    A, B = np.ascontiguousarray(BOX.A.ravel()), np.ascontiguousarray(BOX.B.ravel())
    rhos = np.array([0.05, 0.07, 0.3, 1.0, 3.0, 10.0, 30.0])
    P = D.care(BOX.A, BOX.B, rhos[0]).ravel().copy()
    for r in rhos[1:]:
        out = np.empty(36)
        assert core.care_nk(A, B, r, P, out) > 0
        ref = solve_continuous_are(BOX.A, BOX.B, 2 * np.eye(6), np.eye(2) / (2 * r))
        np.testing.assert_allclose(out.reshape(6, 6), ref, rtol=1e-9, atol=1e-9 * np.abs(ref).max())
        P = out


@pytest.mark.parametrize("sign", ["correct", "paper"])
def test_z_is_affine_in_eta(sign):
    s = D.check_sign(sign)
    el = np.ascontiguousarray(BOX.elems)
    for rho in (0.5, 3.0, 8.0):
        P = D.care(BOX.A, BOX.B, rho)
        Z0, Z1 = D.z01(BOX, P, rho, s)
        c0, c1 = np.empty(36), np.empty(36)
        core.theorem1_z01(BOX.A.ravel().copy(), BOX.B.ravel().copy(), el, s, P.ravel().copy(), rho, c0, c1)
        np.testing.assert_allclose(c0.reshape(6, 6), Z0, rtol=1e-10, atol=1e-10 * np.abs(Z0).max())
        np.testing.assert_allclose(c1.reshape(6, 6), Z1, rtol=1e-10, atol=1e-10 * np.abs(Z1).max())
        for eta in (1.0, 17.0, 90.0, 250.0):
            Z = D.theorem1_z(BOX, P, eta * rho * BOX.B.T @ P, s)
            np.testing.assert_allclose(Z0 + eta * Z1, Z, rtol=1e-10, atol=1e-10 * np.abs(Z).max())


@pytest.mark.parametrize("data,sign", [("paper", "correct"), ("paper", "paper"), ("derived", "correct")])
def test_compiled_grid_equals_naive_theorem1(data, sign):
    bx = D.box(data)
    rho = np.linspace(0.2, 12, 9)
    eta = np.linspace(1, 300, 11)
    g = D.zgrid(rho, eta, bx=bx, sign=sign, chunk=4)
    s = D.check_sign(sign)
    for i, r in enumerate(rho):
        # the warm-started (and extrapolated) Newton-Kleinman chain finds the stabilising solution
        ref_P = solve_continuous_are(bx.A, bx.B, 2 * np.eye(6), np.eye(2) / (2 * r))
        np.testing.assert_allclose(g.P[i], ref_P, rtol=1e-9, atol=1e-9 * np.abs(ref_P).max())
        for j, e in enumerate(eta):
            P = D.care(bx.A, bx.B, r)
            Z = D.theorem1_z(bx, P, e * r * bx.B.T @ P, s)
            ref = np.linalg.eigvalsh(Z)[-1]
            # relative to the size of Z (eigenvalues are exact to that scale)
            assert abs(g.max_eig[i, j] - ref) <= 1e-9 * max(abs(ref), np.linalg.norm(Z, 2)), (r, e)


def test_grid_eigen_solver_on_a_fine_eta_axis_and_jacobi_vs_numpy():
    rho, eta = np.array([0.5, 3.0]), np.linspace(1, 400, 2000)
    g = D.zgrid(rho, eta, bx=BOX)
    ref = D.zgrid_numpy(rho, eta, bx=BOX)
    scale = np.abs(ref).max()
    assert np.max(np.abs(g.max_eig - ref)) <= 1e-9 * scale
    Z = RNG.normal(size=(300, 6, 6))
    Z = Z + Z.transpose(0, 2, 1)
    Z[:100] *= 1e4
    out = np.empty(300)
    core.max_eig_jacobi(np.ascontiguousarray(Z.reshape(300, 36)), out)
    ref = np.linalg.eigvalsh(Z)[:, -1]
    np.testing.assert_allclose(out, ref, rtol=1e-12, atol=1e-12 * np.abs(Z).max())


def test_correct_sign_certifies_no_point_of_the_printed_box():
    g = D.zgrid(np.linspace(0.05, 20, 120), np.linspace(1, 500, 120), bx=BOX, sign="correct")
    assert g.n_negative == 0 and g.minimum > 0
    # and the box has unstable frozen corners, so no quadratic certificate can exist at all
    assert C.frozen_corners(BOX, paper.K, "correct")["no_certificate_possible"]


def test_corner_matrices_take_a_nested_list_gain_and_check_its_shape():
    # K is array_like, as documented: a list gives the same corners as the array
    np.testing.assert_array_equal(C.corner_matrices(BOX, paper.K.tolist()), C.corner_matrices(BOX, paper.K))
    assert C.frozen_corners(BOX, paper.K.tolist()) == C.frozen_corners(BOX, paper.K)
    with pytest.raises(ParameterError, match=r"K must have shape \(2, 6\), got \(6, 2\)"):
        C.frozen_corners(BOX, paper.K.T)


def test_printed_minus_004_needs_the_reversed_sign_and_another_rho():
    d = D.design(3, 90, sign="paper")
    assert d.max_eig_Z < 0 and abs(d.max_eig_Z - paper.MAX_EIG_Z) > 0.5
    roots = D.match_printed_max_eig()
    assert roots and all(abs(r - 3) > 0.5 for r in roots)
    for r in roots:
        assert D.theorem1_point(BOX, r, 90, +1.0) == pytest.approx(-0.04, abs=1e-9)


@pytest.mark.parametrize(
    "rho,eta,sign", [(3, 90, "correct"), (3, 90, "paper"), (0.7, 5, "paper"), (9, 300, "correct")]
)
def test_vertex_test_never_exceeds_max_eig_Z(rho, eta, sign):
    d = D.design(rho, eta, sign=sign)
    v = C.vertex_test(BOX, d)
    assert v["vertex_max_eig"] <= d.max_eig_Z + 1e-9 * abs(d.max_eig_Z)
    # and it is the exact worst case: random interior points of the box never exceed it
    E = np.array(D.e_matrices(BOX, d.K, D.check_sign(sign)))
    for _ in range(200):
        lam = RNG.uniform(0, 1, 10) * BOX.elems[:, 3]
        Ac = BOX.A - BOX.B @ d.K + np.tensordot(lam, E, axes=1)
        S = d.P @ Ac
        assert np.linalg.eigvalsh(S + S.T)[-1] <= v["vertex_max_eig"] + 1e-9 * abs(v["vertex_max_eig"])


def test_lmi_certificate_holds_on_an_independent_denser_sample():
    res = C.lmi(paper.K, default_mp_max(), n_t=12, n_mp=3, n_verify=3000, seed=11, bisections=8)
    assert res.alpha is not None and res.alpha > 0
    # independent check here: A'P + PA + 2 a P <= 0 on fresh samples, a = 0.99 alpha
    t = RNG.uniform(0, 2 * np.pi, 2000)
    m = RNG.uniform(0, default_mp_max(), 2000)
    A, B = linearization(t, m)
    Acl = A - B @ paper.K
    S = np.einsum("ij,njk->nik", res.P, Acl)
    S = S + S.transpose(0, 2, 1) + 2 * 0.99 * res.alpha * res.P
    assert np.linalg.eigvalsh(S)[:, -1].max() <= 1e-9 * np.abs(S).max()
    assert res.alpha_verified > 0


def test_floquet_multipliers_match_scipy():
    fl = C.floquet(paper.K)
    k_mp = 0.3 * 3.45

    def f(t, y):
        A, B = linearization([t], [k_mp * (np.sin(t) + 1)])
        return ((A[0] - B[0] @ paper.K) @ y.reshape(6, 6)).ravel()

    sol = solve_ivp(f, (0, 2 * np.pi), np.eye(6).ravel(), method="Radau", rtol=1e-10, atol=1e-13)
    mu = np.sort(np.abs(np.linalg.eigvals(sol.y[:, -1].reshape(6, 6))))[::-1]
    np.testing.assert_allclose(fl["multipliers_abs"][:4], mu[:4], rtol=1e-5)
    assert fl["stable"]


def test_bad_design_inputs():
    with pytest.raises(ParameterError, match="rho must be > 0"):
        D.design(0, 90)
    with pytest.raises(ParameterError, match="rho must be > 0"):
        D.design(-1, 90)
    with pytest.raises(ParameterError, match="eta must be >= 1"):
        D.design(3, 0.5)
    with pytest.raises(ParameterError, match="empty"):
        D.zgrid([], [1, 2], bx=BOX)
    with pytest.raises(ParameterError, match="finite"):
        D.zgrid([1.0, np.nan], [1, 2], bx=BOX)
    with pytest.raises(ParameterError, match="finite"):
        D.zgrid([1.0, 2.0], [1, np.inf], bx=BOX)
    with pytest.raises(ParameterError, match="eta must be >= 1"):
        D.zgrid([1.0], [0.2, 2], bx=BOX)
    with pytest.raises(ParameterError, match="sign"):
        D.design(3, 90, sign="reversed")
    # an unstabilisable pair: no input reaches joint 2 and the integrators sit on the imaginary axis
    bad = D.make_box(paper.A_STAR, [[-2.18, 0.0], [0.0, 0.0]], paper.TABLE1, paper.TABLE2, "test")
    with pytest.raises(DesignError, match="no stabilising"):
        D.design(3, 90, bx=bad)
    with pytest.raises(DesignError, match="no stabilising"):
        D.zgrid([1.0, 2.0], [1.0], bx=bad)
    with pytest.raises(ParameterError, match="finite"):
        D.make_box(paper.A_STAR, paper.B_STAR, [[1, np.nan, 1], [1, 1, 1]], paper.TABLE2, "test")
    with pytest.raises(ParameterError, match=">= 0"):
        D.make_box(paper.A_STAR, paper.B_STAR, -paper.TABLE1, paper.TABLE2, "test")


def test_grid_threads_and_chunks_give_identical_results(capsys):
    rho, eta = np.linspace(0.1, 6, 23), np.linspace(1, 150, 31)
    g1 = D.zgrid(rho, eta, bx=BOX, n_threads=1, chunk=5)
    g2 = D.zgrid(rho, eta, bx=BOX, n_threads=2, chunk=5, progress=True)
    np.testing.assert_array_equal(g1.max_eig, g2.max_eig)  # threads split the rho rows only
    # another chunking restarts the warm-start chain: equal to rounding
    g3 = D.zgrid(rho, eta, bx=BOX, chunk=100)
    np.testing.assert_allclose(g3.max_eig, g1.max_eig, rtol=1e-12, atol=1e-12 * np.abs(g1.max_eig).max())
    err = capsys.readouterr().err  # only g2 forced its progress bar (into a non-terminal)
    assert err.count("Z grid:") >= 1 and "0/23 [" in err and "rho/s" in err
