"""Error dynamics and bounds of SPEC §5 against independent formulations."""

import numpy as np
import pytest

from scarapid.ngamsom import paper
from scarapid.ngamsom.bounds import ELEMENTS, compute_bounds, default_mp_max
from scarapid.ngamsom.error_dynamics import arm, error_accel_numpy, linearization, perturbation

RNG = np.random.default_rng(20240611)


def printed_eq1(q, qd, mp, prm, cp=paper.CP):
    """M and C of the paper's Eq. 1 (typed in here on purpose, as the independent reference)."""
    m1, m2, L1, L2, Lc1, Lc2, I1, I2 = (prm[k] for k in ("m1", "m2", "L1", "L2", "Lc1", "Lc2", "I1", "I2"))
    Ip = cp * mp
    a1 = m1 * Lc1**2 + (m2 + mp) * L1**2 + I1
    a2 = m2 * Lc2**2 + mp * L2**2 + I2 + Ip
    a3 = L1 * (m2 * Lc2 + mp * L2)
    c2, s2 = np.cos(q[1]), np.sin(q[1])
    M = np.array([[a1 + a2 + 2 * a3 * c2, a2 + a3 * c2], [a2 + a3 * c2, a2]])
    C = np.array([-a3 * (2 * qd[0] * qd[1] + qd[1] ** 2) * s2, a3 * qd[0] ** 2 * s2])
    return M, C


def test_A_B_match_finite_differences_of_the_nonlinear_error_dynamics():
    h = 1e-6
    for _ in range(8):
        t, mp = RNG.uniform(0, 2 * np.pi), RNG.uniform(0, 4.14)
        A, B = linearization([t], [mp])
        z0 = np.zeros(2)
        J = np.zeros((2, 6))
        for j in range(6):
            d = np.zeros(6)
            d[j] = h
            fp = error_accel_numpy(t, d[0:2], d[2:4], d[4:6], mp)
            fm = error_accel_numpy(t, -d[0:2], -d[2:4], -d[4:6], mp)
            J[:, j] = (fp - fm) / (2 * h)
        np.testing.assert_allclose(A[0, 4:6, 2:6], J[:, 0:4], rtol=1e-6, atol=1e-7)
        np.testing.assert_allclose(B[0, 4:6], J[:, 4:6], rtol=1e-6, atol=1e-7)
        # B rows 5-6 = -M^-1(r(t), m_p), with M from the printed Eq. 1
        M, _ = printed_eq1(np.array([np.sin(t), np.cos(t)]), z0, mp, arm().params)
        np.testing.assert_allclose(B[0, 4:6], -np.linalg.inv(M), rtol=1e-12)
        # the structure of Eq. 4: identity blocks, zero first rows of B, no e1 dependence
        np.testing.assert_array_equal(A[0, 0:4, 2:6], np.eye(4))
        np.testing.assert_array_equal(B[0, 0:4], 0)
        assert np.max(np.abs(A[0, 4:6, 0:3])) < 1e-12


def test_perturbation_is_the_error_acceleration_at_the_origin():
    k_mp = 0.3 * 3.45
    for _ in range(5):
        t = RNG.uniform(0, 7)
        Td = RNG.uniform(-5, 5, 2)
        mp = k_mp * (np.sin(t) + 1)
        r = np.array([np.sin(t), np.cos(t)])
        rd = np.array([np.cos(t), -np.sin(t)])
        M, C = printed_eq1(r, rd, mp, arm().params)
        expect = -r - np.linalg.solve(M, Td - C)
        w = perturbation([t], Td.reshape(1, 2))[0]
        np.testing.assert_array_equal(w[:4], 0)
        np.testing.assert_allclose(w[4:], expect, rtol=1e-11, atol=1e-12)


@pytest.mark.parametrize("mp_max", [None, 1.2 * 3.45])
def test_every_dense_sample_lies_within_the_bounds(mp_max):
    b = compute_bounds(mp_max, n_t=181, n_mp=11)
    mpm = default_mp_max() if mp_max is None else mp_max
    t = RNG.uniform(0, 2 * np.pi, 40000)
    m = RNG.uniform(0, mpm, 40000)
    t[:100], m[:100] = np.linspace(0, 2 * np.pi, 100), mpm  # the edges too
    A, B = linearization(t, m)
    vals = np.column_stack([A[:, i, k] if kind == "A" else B[:, i, k] for kind, i, k in ELEMENTS])
    tol = 1e-12
    assert np.all(vals >= b.minimum - tol)
    assert np.all(vals <= b.maximum + tol)
    # the refinement only ever widens the sampled range, and the extremes are attained
    assert np.all(b.refined_min <= b.sampled_min + 1e-15) and np.all(b.refined_max >= b.sampled_max - 1e-15)
    Amin, Bmin = linearization(b.argmin[:, 0], b.argmin[:, 1])
    att = [Amin[j, i, k] if kind == "A" else Bmin[j, i, k] for j, (kind, i, k) in enumerate(ELEMENTS)]
    np.testing.assert_allclose(att, b.refined_min, rtol=1e-12, atol=1e-14)


def test_twice_the_stated_payload_reproduces_the_printed_matrices():
    """SPEC §5: A*, B*, Tables 1-2 come back with m_p,max = 1.2 m2 (printed to 2 decimals)."""
    b = compute_bounds(1.2 * 3.45)
    # within 0.05 of every printed value (the paper's sampling was coarser than ours)
    np.testing.assert_allclose(b.A_nominal, paper.A_STAR, atol=0.05)
    np.testing.assert_allclose(b.B_nominal, paper.B_STAR, atol=0.05)
    np.testing.assert_allclose(b.A_width, paper.TABLE1, atol=0.05)
    np.testing.assert_allclose(b.B_width, paper.TABLE2, atol=0.05)
    # while the stated 0.6 m2 does not: its Table 2 (2,2) width is 4.19, not 5.08
    b6 = compute_bounds(None, n_t=181, n_mp=11)
    assert abs(b6.B_width[1, 1] - paper.TABLE2[1, 1]) > 0.5
