"""The continuum certificate: every t, every payload, verified a posteriori (scarapid.ngamsom.continuum)."""

from __future__ import annotations

import json

import mpmath
import numpy as np
import pytest

from scarapid import cli
from scarapid.errors import ParameterError
from scarapid.ngamsom import continuum as CT
from scarapid.ngamsom import paper
from scarapid.ngamsom.certify import decay_rate, sampled_closed_loops
from scarapid.ngamsom.error_dynamics import linearization

#: (the continuum certificate: interval arithmetic in Python: the sanitizer runs leave it out)
pytestmark = pytest.mark.outside_core

MP = 2.07


@pytest.fixture(scope="module")
def cert():
    return CT.certify_continuum(paper.K, MP, rate_tol=0.02)


def _true_loops(K, t, m):
    A, B = linearization(t, m)
    return A - B @ K


def test_printed_gain_is_certified_and_the_rate_holds_at_1e5_points(cert):
    assert cert.certified and cert.failing_cell is None
    assert 0.5 < cert.decay_rate <= cert.lowest_centre_rate
    assert cert.decay_rate >= cert.lowest_centre_rate - cert.rate_tol
    assert np.linalg.eigvalsh(cert.P)[0] > 0
    rng = np.random.default_rng(5)
    t, m = rng.uniform(0, 2 * np.pi, 100_000), rng.uniform(0, MP, 100_000)
    m[:2000] = rng.choice([0.0, MP], 2000)
    rates = decay_rate(cert.P, _true_loops(paper.K, t, m))
    assert rates.min() >= cert.decay_rate  # the claim, checked where the certificate never looked
    # the continuum rate cannot exceed the rate of the same P on the SDP's own sample
    assert cert.decay_rate <= decay_rate(cert.P, sampled_closed_loops(paper.K, MP, 16, 3)).min()


def test_scaled_p_certifies_the_same_rate(cert):
    res = CT.verify(3.7 * cert.P, paper.K, MP, rate_tol=0.02)
    assert res["rate"] == pytest.approx(cert.decay_rate, abs=0.02)


def _perturbed_just_invalid(P, rng):
    """P plus the smallest multiple of a random symmetric matrix that makes V increase somewhere."""
    N = rng.normal(size=(6, 6))
    N = (N + N.T) / 2 * np.abs(P).max()
    t, m = np.meshgrid(np.linspace(0, 2 * np.pi, 73), np.linspace(0, MP, 9), indexing="ij")
    Acl = _true_loops(paper.K, t.ravel(), m.ravel())
    lo, hi = 0.0, 1e-3  # P + 1e-3 N is still positive definite
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        (lo, hi) = (lo, mid) if decay_rate(P + mid * N, Acl).min() < 0 else (mid, hi)
    Pb = P + hi * N
    return Pb, Acl


def test_check_fails_on_a_deliberately_perturbed_p(cert):
    rng = np.random.default_rng(2)
    Pb, Acl = _perturbed_just_invalid(cert.P, rng)
    rates = decay_rate(Pb, Acl)
    assert np.linalg.eigvalsh(Pb)[0] > 0 and rates.min() < 0 < rates.max()  # positive definite, V rises somewhere
    res = CT.verify(Pb, paper.K, MP, rate_tol=0.02, max_cells=20_000)
    assert res["rate"] is None and res["failing"] is not None
    f = CT._failing_cell(res["failing"], paper.K, Pb)
    assert "t_s" in f and f["reason"]


def test_claimed_rate_above_the_true_one_is_refused(cert):
    """At the sampled worst point, a rate just above P's own is never proven; just below it is."""
    t, m = np.meshgrid(np.linspace(0, 2 * np.pi, 361), np.linspace(0, MP, 21), indexing="ij")
    t, m = t.ravel(), m.ravel()
    rates = decay_rate(cert.P, _true_loops(paper.K, t, m))
    i = int(np.argmin(rates))
    h = 1e-4
    cell = np.array([[t[i], t[i] + h, m[i], m[i] + h]]) if m[i] < MP else np.array([[t[i], t[i] + h, MP - h, MP]])
    above = CT.check_cells(cert.P, paper.K, cell, alpha=rates[i] + 1e-4)
    below = CT.check_cells(cert.P, paper.K, cell, alpha=rates[i] - 5e-3)
    assert above.rate[0] == -np.inf and below.rate[0] == pytest.approx(rates[i] - 5e-3)


def test_no_certificate_for_a_gain_that_destabilises_frozen_loops(cert):
    """Derivative gains cut to 1 %: the frozen loops at heavy payloads (m_p >= 1.66 kg) turn unstable."""
    Kd = paper.K * np.array([1, 1, 1, 1, 0.01, 0.01])
    t, m = np.meshgrid(np.linspace(0, 2 * np.pi, 73), np.linspace(0, MP, 11), indexing="ij")
    re = np.linalg.eigvals(_true_loops(Kd, t.ravel(), m.ravel())).real.max(axis=1)
    assert np.any(re > 0) and np.any(re < 0)
    c = CT.certify_continuum(Kd, MP)
    assert not c.certified and c.decay_rate is None
    f = c.failing_cell
    assert "unstable" in f["reason"] and f["centre_max_real_eig_per_s"] >= 0
    centre = np.array([np.mean(f["t_s"]), np.mean(f["mp_kg"])])
    assert np.linalg.eigvals(_true_loops(Kd, centre[:1], centre[1:])[0]).real.max() >= 0
    # the verification alone refuses too: the printed K's certificate P, checked with this gain
    res = CT.verify(cert.P, Kd, MP, rate_tol=0.02, max_cells=20_000)
    assert res["rate"] is None and res["failing"] is not None


def test_polytopes_contain_the_true_closed_loops(rng):
    cells = np.column_stack([t := rng.uniform(0, 6, 40), t + 0.01, m := rng.uniform(0, 2, 40), m + 0.01])
    poly = CT.closed_loop_polytopes(cells, paper.K)
    d = rng.uniform(-1, 1, (40, 300, 2))
    d[:, :4] = [[1, 1], [1, -1], [-1, 1], [-1, -1]]
    pt = cells[:, None, 0] + 0.005 * (1 + d[..., 0])
    pm = cells[:, None, 2] + 0.005 * (1 + d[..., 1])
    Acl = _true_loops(paper.K, pt.ravel(), pm.ravel()).reshape(40, 300, 6, 6)
    delta = d  # offsets from the centre in half-widths (the models' noise values, up to 1e-15)
    affine = poly.C[:, None] + np.einsum("npd,ndij->npij", delta, poly.G)
    bound = poly.RA[:, None] + (poly.RB @ np.abs(paper.K))[:, None]
    assert np.all(np.abs(Acl - affine) <= bound * (1 + 1e-12) + 1e-14)


def test_interval_cholesky_against_eigenvalues(rng):
    n = 300
    X = rng.normal(size=(n, 6, 6))
    M = X @ np.swapaxes(X, 1, 2) / 6 + rng.uniform(-0.5, 0.5, n)[:, None, None] * np.eye(6)
    R = np.abs(rng.normal(size=(n, 6, 6))) * 10.0 ** rng.uniform(-6, -1, n)[:, None, None]
    R = (R + np.swapaxes(R, 1, 2)) / 2
    ok = CT.interval_cholesky_pd(M, R)
    lam = np.linalg.eigvalsh(M)[:, 0]
    spread = np.abs(R).sum(axis=2).max(axis=1)  # |lambda(M + E) - lambda(M)| <= max row sum of R
    assert not np.any(ok & (lam - spread <= 0) & (lam <= 0))  # never claims an indefinite midpoint
    assert np.all(ok[lam > 2 * spread + 1e-8 * np.abs(M).max(axis=(1, 2))])  # proves the clear cases
    for k in np.flatnonzero(ok)[:50]:  # random symmetric realisations of the claimed ones are PD
        for _ in range(10):
            E = rng.uniform(-1, 1, (6, 6)) * R[k]
            E = np.triu(E) + np.triu(E, 1).T
            assert np.linalg.eigvalsh(M[k] + E)[0] > 0


def test_midpoint_radius_products_enclose_exact_products(rng):
    mpmath.mp.prec = 150
    try:
        for _ in range(5):
            Am, Bm = rng.normal(size=(6, 6)) * 1e3, rng.normal(size=(6, 6))
            Ar, Br = np.abs(rng.normal(size=(6, 6))) * 1e-8, np.abs(rng.normal(size=(6, 6))) * 1e-6
            C, Cr = CT.mr_matmul(Am, Ar, Bm, Br)
            for _ in range(5):
                X = Am + rng.uniform(-1, 1, (6, 6)) * Ar
                Y = Bm + rng.uniform(-1, 1, (6, 6)) * Br
                exact = mpmath.matrix(X.tolist()) * mpmath.matrix(Y.tolist())
                for i in range(6):
                    for j in range(6):
                        assert abs(exact[i, j] - mpmath.mpf(C[i, j])) <= mpmath.mpf(Cr[i, j])
    finally:
        mpmath.mp.prec = 53


@pytest.mark.parametrize(
    "kw, match",
    [
        ({"mp_max": 0.0}, "m_p,max > 0"),
        ({"mp_max": -1.0}, ">= 0 kg"),
        ({"rate_tol": 0.0}, "rate_tol"),
        ({"K": np.zeros((2, 5))}, "2 x 6"),
    ],
)
def test_bad_input(kw, match):
    args = {"K": paper.K, "mp_max": MP, **kw}
    K = args.pop("K")
    with pytest.raises(ParameterError, match=match):
        CT.certify_continuum(K, **args)


def test_check_cells_bad_p():
    with pytest.raises(ParameterError, match="symmetric 6 x 6"):
        CT.check_cells(np.ones((6, 5)), paper.K, np.array([[0, 1, 0, 1.0]]))


def test_certify_continuum_json(capsys):
    argv = ["ngamsom", "certify", "--continuum", "--gain", "printed", "--rate-tol", "0.05", "--no-lmi", "--json"]
    assert cli.main(argv) == 0
    d = json.loads(capsys.readouterr().out)
    c = d["continuum"]
    assert set(c) >= {"certified", "decay_rate", "cells", "verification", "failing_cell"}
    assert c["certified"] is True and 0 < c["decay_rate"] <= c["verification"]["sdp_sampled_rate_per_s"]
    assert c["failing_cell"] is None and c["cells"] > 0 and c["gain"] == "printed"
    assert "vertex" in d and "frozen_corners" in d and "floquet" in d  # the other keys stay


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--continuum", "--rate-tol", "-1"], "--rate-tol must be > 0"),
        (["--continuum", "--gain", "other"], "argument --gain: invalid choice: 'other'"),
        (["--continuum", "--mp-max", "0"], "--continuum needs --mp-max > 0 kg"),
    ],
)
def test_certify_continuum_bad_cli(capsys, argv, message):
    assert cli.main(["ngamsom", "certify", "--no-lmi", *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1
