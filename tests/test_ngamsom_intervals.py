"""Interval and Taylor-model enclosures from instruction tapes (scarapid.ngamsom.intervals).

Independent references: mpmath.iv (outward-rounded interval arithmetic at 200
bits) for every interval rule, exact mpmath evaluation for every Taylor-model
rule, CasADi's own evaluation of random expressions at 10^5 points, and the
generated C of ngamsom_error_lin at the box centres.
"""

from __future__ import annotations

import hashlib
import json

import mpmath
import numpy as np
import pytest

from scarapid.errors import ParameterError, StaleBuildError
from scarapid.ngamsom import intervals as I
from scarapid.ngamsom.error_dynamics import linearization

iv = mpmath.iv
UNARY = ("neg", "twice", "sq", "inv", "sin", "cos")
BINARY = ("add", "sub", "mul", "div")


def _iv_op(op, a, b=None):
    return {
        "add": lambda: a + b,
        "sub": lambda: a - b,
        "mul": lambda: a * b,
        "div": lambda: a / b,
        "neg": lambda: -a,
        "twice": lambda: 2 * a,
        "sq": lambda: a**2,
        "inv": lambda: 1 / a,
        "sin": lambda: iv.sin(a),
        "cos": lambda: iv.cos(a),
    }[op]()


def _random_intervals(rng, n, wide=False):
    """Intervals of every sign pattern and size, some degenerate."""
    c = rng.choice([-1, 1], n) * 10.0 ** rng.uniform(-3, 1, n)
    w = 10.0 ** rng.uniform(-12, 1 if wide else 0, n)
    w[rng.random(n) < 0.1] = 0.0
    lo = c - w * rng.random(n)
    return lo, lo + w


@pytest.mark.parametrize("op", UNARY + BINARY)
def test_interval_rule_contains_mpmath_iv_and_is_as_tight(op, rng):
    n = 400
    al, ah = _random_intervals(rng, n, wide=op in ("sin", "cos"))
    bl, bh = _random_intervals(rng, n)
    if op in ("sin", "cos"):  # also wide arguments crossing several extrema
        al[:50], ah[:50] = -7.0 + rng.random(50), 7.0 * rng.random(50)
    rule = I.INTERVAL_RULES[op]
    with np.errstate(all="ignore"):
        lo, hi = rule(al, ah) if op in UNARY else rule(al, ah, bl, bh)
    iv.prec = 200
    try:
        for k in range(n):
            a = iv.mpf([al[k], ah[k]])
            if op in BINARY:
                b = iv.mpf([bl[k], bh[k]])
                if op == "div" and bl[k] <= 0 <= bh[k]:
                    assert lo[k] == -np.inf and hi[k] == np.inf
                    continue
                ref = _iv_op(op, a, b)
            else:
                if op == "inv" and al[k] <= 0 <= ah[k]:
                    assert lo[k] == -np.inf and hi[k] == np.inf
                    continue
                ref = _iv_op(op, a)
            assert mpmath.mpf(lo[k]) <= ref.a and ref.b <= mpmath.mpf(hi[k]), (op, k)
            slack = 1e-12 * (1 + max(abs(lo[k]), abs(hi[k])))
            assert hi[k] - lo[k] <= float(ref.delta) + slack, (op, k)
    finally:
        iv.prec = 53


def _random_models(rng, n, k=2, positive=False):
    c = rng.choice([-1, 1], n) * 10.0 ** rng.uniform(-2, 1, n)
    if positive:
        c = np.abs(c) + 0.5
    g = tuple(rng.normal(size=n) * 10.0 ** rng.uniform(-4, -1, n) * (np.abs(c) if positive else 1) for _ in range(k))
    r = 10.0 ** rng.uniform(-8, -3, n) * (np.abs(c) if positive else 1)
    return c, g, r


def _mp(op, x, y=None):
    return {
        "add": lambda: x + y,
        "sub": lambda: x - y,
        "mul": lambda: x * y,
        "div": lambda: x / y,
        "neg": lambda: -x,
        "twice": lambda: 2 * x,
        "sq": lambda: x * x,
        "inv": lambda: 1 / x,
        "sin": lambda: mpmath.sin(x),
        "cos": lambda: mpmath.cos(x),
    }[op]()


@pytest.mark.parametrize("op", UNARY + BINARY + ("scale",))
def test_taylor_rule_holds_pointwise(op, rng):
    """At random noise values d and remainders e, op(x) lies within r of the output's affine part."""
    n, m = 200, 20
    a = _random_models(rng, n, positive=op in ("inv",))
    b = _random_models(rng, n, positive=op in ("div",))
    with np.errstate(all="ignore"):
        if op == "scale":
            kr = np.abs(b[0]) * 1e-15
            out = I.tscale(b[0], kr, a)
        elif op in UNARY:
            out = I.TAYLOR_RULES[op](a)
        else:
            out = I.TAYLOR_RULES[op](a, b)
    c, g, r = out
    assert np.all(np.isfinite(c)) and np.all(r >= 0)
    mpmath.mp.prec = 120
    try:
        for i in range(n):
            for _ in range(m):
                d = rng.uniform(-1, 1, 2)
                d[rng.random(2) < 0.3] = rng.choice([-1.0, 1.0])  # corners too
                ea, eb = rng.uniform(-1, 1, 2)

                def value(tm, e, i=i, d=d):
                    cc, gg, rr = tm
                    return mpmath.mpf(cc[i]) + sum(mpmath.mpf(gg[j][i]) * d[j] for j in range(2)) + rr[i] * e

                x, y = value(a, ea), value(b, eb)
                if op == "scale":
                    exact = (mpmath.mpf(b[0][i]) + kr[i] * eb) * x
                elif op in UNARY:
                    exact = _mp(op, x)
                else:
                    exact = _mp(op, x, y)
                affine = mpmath.mpf(c[i]) + sum(mpmath.mpf(g[j][i]) * d[j] for j in range(2))
                assert abs(exact - affine) <= mpmath.mpf(r[i]), (op, i)
    finally:
        mpmath.mp.prec = 53


def test_library_sin_cos_within_one_ulp():
    """The trig widening (TRIG_ULPS = 4 ulp) relies on the library being within 1 ulp."""
    rng = np.random.default_rng(3)
    x = np.concatenate([rng.uniform(-10, 10, 20000), rng.uniform(-1e-3, 1e-3, 2000), np.pi * np.arange(-3, 4) / 2])
    mpmath.mp.prec = 120
    try:
        for f, mf in ((np.sin, mpmath.sin), (np.cos, mpmath.cos)):
            y = f(x)
            exact = [mf(mpmath.mpf(v)) for v in x]
            err = np.array([float(abs(mpmath.mpf(a) - e)) for a, e in zip(y, exact)])
            ulp = np.spacing(np.abs(np.array([float(e) for e in exact])))
            assert np.all(err <= ulp), f.__name__
    finally:
        mpmath.mp.prec = 53
    assert I.TRIG_ULPS >= 4


# ---- random expressions over every supported operation (CasADi as reference) -------------


def _expressions():
    import casadi as ca

    x = ca.SX.sym("x", 2)
    u, v = x[0], x[1]
    e1 = ca.sin(u * v) - ca.cos(u) * v + u / (2 + ca.cos(v))
    e2 = (u - v) ** 2 + 2 * ca.sin(v) - 1 / (1.5 + ca.sin(u * u))
    e3 = (u * ca.cos(v) - v * ca.sin(u)) / (3 + u * u) + ca.cos(u + v) ** 2 * v
    e4 = -(u * u * v) + ca.sin(ca.sin(u) + ca.cos(v)) * (u - 2 * v)
    e5 = -ca.sin(u * v + 0.3)
    return ca.Function("rand", [x], [ca.vertcat(e1, e2, e3, e4, e5)], ["x"], ["y"], {"cse": True})


@pytest.fixture(scope="module")
def expression_program():
    from codegen import tapes

    f = _expressions()
    tape = I.Tape.from_dict("rand", tapes.walk(f), tapes.OPCODES)
    assert set(I.INTERVAL_RULES) <= set(tape.ops), "every supported operation appears in the test expressions"
    return f, tape.bind()


@pytest.mark.codegen
def test_random_expressions_contain_1e5_point_evaluations(expression_program, rng):
    f, prog = expression_program
    n_box, per_box = 10, 10_000
    c = rng.uniform(-1.5, 1.5, (n_box, 2))
    r = 10.0 ** rng.uniform(-3, -0.3, (n_box, 2))
    lo, hi = c - r, c + r
    nat = prog.intervals((lo, hi))[0]
    tm = prog.taylor((lo, hi))[0].range()
    fm = f.map(per_box)
    for k in range(n_box):
        pts = lo[k] + (hi[k] - lo[k]) * rng.random((per_box, 2))
        pts[:4] = [[lo[k, 0], lo[k, 1]], [lo[k, 0], hi[k, 1]], [hi[k, 0], lo[k, 1]], [hi[k, 0], hi[k, 1]]]
        y = np.array(fm(pts.T)).T  # (per_box, 4)
        for enc in (nat, tm):
            assert np.all(enc[0][k, :, 0] <= y) and np.all(y <= enc[1][k, :, 0]), k


def _excess(nat, tm, values):
    """Width of each enclosure minus the sampled range (n_points, n_out) of the function."""
    true = values.max(0) - values.min(0)
    return (nat[1] - nat[0]).reshape(-1) - true, (tm[1] - tm[0]).reshape(-1) - true


def _grid(centre, radius, n):
    s = np.linspace(-1, 1, n)
    U, W = np.meshgrid(s, s, indexing="ij")
    return np.column_stack([centre[0] + radius * U.ravel(), centre[1] + radius * W.ravel()])


def _assert_orders(nat, tm):
    nat, tm = np.array(nat), np.array(tm)
    assert np.all(nat > 0) and np.all(tm > 0)
    ratio_nat, ratio_tm = np.median(nat[:-1] / nat[1:], axis=1), np.median(tm[:-1] / tm[1:], axis=1)
    assert np.all((ratio_nat > 7) & (ratio_nat < 14)), ratio_nat  # ~10 per decade: linear
    assert np.all((ratio_tm > 70) & (ratio_tm < 140)), ratio_tm  # ~100 per decade: quadratic


@pytest.mark.codegen
def test_overestimation_linear_for_natural_quadratic_for_centred(expression_program):
    f, prog = expression_program
    fm = f.map(161 * 161)
    centre = np.array([0.7, -0.4])
    nat, tm = [], []
    for r in (1e-2, 1e-3, 1e-4):
        lo, hi = (centre - r)[None], (centre + r)[None]
        y = np.array(fm(_grid(centre, r, 161).T)).T
        e = _excess(prog.intervals((lo, hi))[0], prog.taylor((lo, hi))[0].range(), y)
        nat.append(e[0])
        tm.append(e[1])
    _assert_orders(nat, tm)


def test_error_lin_overestimation_orders():
    """The same orders on the taped A(t, m_p), B(t, m_p) (reference: the generated C on a grid)."""
    prog = I.error_lin_program(0.005)
    centre = np.array([1.1, 1.3])
    nat, tm = [], []
    for r in (1e-2, 1e-3, 1e-4):
        p = _grid(centre, r, 101)
        A, B = linearization(p[:, 0], p[:, 1])
        lo, hi = centre - r, centre + r
        box = ((lo[:1], hi[:1]), (lo[1:], hi[1:]))
        (Al, Ah), (Bl, Bh) = prog.intervals(*box)
        TA, TB = prog.taylor(*box)
        eA = _excess((Al, Ah), TA.range(), A.reshape(len(p), -1))
        eB = _excess((Bl, Bh), TB.range(), B.reshape(len(p), -1))
        nat.append(np.concatenate([eA[0], eB[0]]))
        tm.append(np.concatenate([eA[1], eB[1]]))
    varying = np.array(tm[0]) > 1e-9  # the ten time-varying entries (the others are exact constants)
    assert np.count_nonzero(varying) == 10
    _assert_orders([x[varying] for x in nat], [x[varying] for x in tm])


def test_point_enclosures_contain_the_generated_c(rng):
    """Degenerate boxes at 2000 random (t, m_p): both forms contain the compiled values, tightly."""
    t, m = rng.uniform(0, 2 * np.pi, 2000), rng.uniform(0, 4.14, 2000)
    A, B = linearization(t, m)
    prog = I.error_lin_program(0.005)
    (Al, Ah), (Bl, Bh) = prog.intervals((t, t), (m, m))
    TA, TB = prog.taylor((t, t), (m, m))
    for (lo, hi), X in (((Al, Ah), A), ((Bl, Bh), B), (TA.range(), A), (TB.range(), B)):
        assert np.all(lo <= X) and np.all(X <= hi)
        assert np.all(hi - lo <= 1e-10 * (1 + np.abs(X)))


def test_enclosure_of_cells_contains_samples_and_is_intersected(rng):
    cells = np.column_stack([t := rng.uniform(0, 6, 50), t + 0.02, m := rng.uniform(0, 2, 50), m + 0.02])
    (Al, Ah), (Bl, Bh) = I.error_lin_enclosure(cells)
    tA, tB = I.error_lin_taylor(cells)
    assert np.all(Al >= tA.range()[0]) and np.all(Ah <= tA.range()[1])
    s = rng.random((50, 200, 2))
    pt = cells[:, None, 0] + 0.02 * s[..., 0]
    pm = cells[:, None, 2] + 0.02 * s[..., 1]
    A, B = linearization(pt.ravel(), pm.ravel())
    A, B = A.reshape(50, 200, 6, 6), B.reshape(50, 200, 6, 2)
    assert np.all(Al[:, None] <= A) and np.all(A <= Ah[:, None])
    assert np.all(Bl[:, None] <= B) and np.all(B <= Bh[:, None])


# ---- integrity and bad input -----------------------------------------------------------


def test_shipped_tape_is_checked_against_the_manifest(monkeypatch):
    raw = I._read_tapes()
    doc = json.loads(raw)
    doc["functions"]["ngamsom_error_lin"]["constants"][1] = 2.0
    tampered = json.dumps(doc).encode()
    with pytest.raises(StaleBuildError, match="does not match the shipped manifest"):
        I.parse_tapes(tampered, hashlib.sha256(raw).hexdigest())
    assert set(I.parse_tapes(raw, hashlib.sha256(raw).hexdigest())) == {"ngamsom_error_lin"}


def test_unknown_operation_is_refused():
    opcodes = json.loads(I._read_tapes())["opcodes"]
    doc = {"inputs": [{"name": "x", "nnz": 1}], "outputs": [], "n_work": 1, "constants": [], "tape": [[99, 0, 0, 0]]}
    with pytest.raises(StaleBuildError, match="without interval rules"):
        I.Tape.from_dict("bad", doc, opcodes)


@pytest.mark.codegen
def test_tape_walker_refuses_operations_without_rules():
    import casadi as ca

    from codegen import tapes

    x = ca.SX.sym("x")
    with pytest.raises(tapes.TapeError, match="no interval rule"):
        tapes.walk(ca.Function("f", [x], [ca.exp(x)]))


@pytest.mark.parametrize(
    "cells, match",
    [
        (np.zeros((3, 3)), "cells must be"),
        (np.array([[1.0, 0.5, 0.0, 1.0]]), "t_lo <= t_hi"),
        (np.array([[0.0, 1.0, -0.1, 1.0]]), ">= 0 kg"),
        (np.array([[0.0, np.nan, 0.0, 1.0]]), "finite"),
        (np.zeros((0, 4)), "cells must be"),
    ],
)
def test_bad_cells(cells, match):
    with pytest.raises(ParameterError, match=match):
        I.error_lin_enclosure(cells)


def test_bind_and_box_errors():
    tape = I.tapes()["ngamsom_error_lin"]
    with pytest.raises(ParameterError, match="has no input"):
        tape.bind(q=np.zeros(3))
    with pytest.raises(ParameterError, match="must be 14 finite values"):
        tape.bind(p=np.zeros(3))
    prog = I.error_lin_program(0.005)
    with pytest.raises(ParameterError, match="lower <= upper"):
        prog.intervals((np.ones(2), np.zeros(2)), (np.zeros(2), np.ones(2)))
    with pytest.raises(ParameterError, match="expected boxes"):
        prog.taylor((np.zeros(2), np.ones(2)))
