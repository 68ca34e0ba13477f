"""The piecewise-polynomial reference kinds (quintic, scurve, path, adept_cycle) against independent facts.

- quintic: the textbook polynomial 10u^3 - 15u^4 + 6u^5 typed here, ends exact, C2;
- scurve: the duration equals a numerical minimum-time search (a linear program over piecewise
  constant jerks, scipy's HiGHS, bisected on the duration) in the four cases of Biagiotti &
  Melchiorri §3.4; the peak speed, acceleration and jerk of finite differences of the generated
  reference (CasADi) within the limits; the axes end together; the straight variant on its line;
- path: Craig's via-point formulas (§7.3) typed here give the blend tolerances, which the path
  meets; the linear parts lie on the lines through the waypoints at their nominal times; C1;
  the cycles repeat;
- adept_cycle: the across move's width, speed and acceleration, the rest at each end as long as
  the vertical moves' time, periodic;
- the generated references (the CasADi functions, and the compiled kernels built at run time)
  equal :meth:`scarapid.trajectory.Motion.evaluate` to 1e-12, the tip reference's joint motion the
  shipped inverse kinematics;
- every bad input names its key, before anything is built; a path out of the workspace names its
  time and point.

The scenario runs need the closed loops of the new kinds, which are not shipped: they are built on
demand into the session's cache on first use.
"""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

import numpy as np
import pytest

import scarapid
from scarapid import config
from scarapid import trajectory as T
from scarapid.errors import ParameterError, TrajectoryError
from scarapid.scenario.core import NOT_BUILT

ROOT = Path(__file__).resolve().parent.parent
ARM = scarapid.model("zhang")
#: the generated references and their loops, as the scenarios of these kinds need them
LOOPS = [("ppoly", "pid"), ("ppoly_tip", "pid")]


def zhang_doc(reference, **sections):
    """The Zhang arm and payload with another reference (and controller), adaptive and tight."""
    base = scarapid.load_scenario("zhang").to_mapping()
    doc = {k: base[k] for k in ("arm", "payload")}
    doc["reference"] = reference
    doc["controller"] = {"kind": "ctc", "estimate": "exact"}
    doc["simulation"] = {"method": "dopri5", "rtol": 1e-11, "atol": 1e-13}
    doc.update(sections)
    return doc


def planned(reference):
    """The reference component of a [reference] table (its motion planned and checked without a loop)."""
    from scarapid.scenario.format import section_from_table

    ref = section_from_table("reference", reference)
    ref.path().check(ARM)
    return ref


def scenario(doc):
    """The scenario of ``doc`` (its closed loop, not shipped, is built on demand on first use)."""
    return scarapid.Scenario.from_mapping(doc)


QUINTIC_TIP = {"kind": "quintic", "start_m": [0.45, -0.15], "end_m": [0.3, 0.25], "t_f_s": 0.8}
QUINTIC_JOINT = {"kind": "quintic", "q_start_rad": [0.1, 1.2], "q_end_rad": [1.0, 2.0], "t_f_s": 0.7}
SCURVE_TIP = {"kind": "scurve", "start_m": [0.45, -0.15], "end_m": [0.3, 0.25], "v_max_m_s": [0.5, 0.8],
              "a_max_m_s2": [4.0, 4.0], "j_max_m_s3": [60.0, 80.0]}
SCURVE_JOINT = {"kind": "scurve", "q_start_rad": [0.1, 1.2], "q_end_rad": [1.4, 2.3], "v_max_rad_s": [2.0, 2.0],
                "a_max_rad_s2": [8.0, 3.0], "j_max_rad_s3": [100.0, 20.0]}
PATH_TIP = {"kind": "path", "waypoints_m": [[0.45, -0.15], [0.45, 0.1], [0.3, 0.25], [0.2, 0.2]],
            "durations_s": [0.6, 0.5, 0.4], "accel_m_s2": 4.0, "repeat": 2, "dwell_s": [0.1, 0.0, 0.0, 0.2]}
PATH_JOINT = {"kind": "path", "waypoints_rad": [[0.1, 1.2], [0.6, 1.6], [1.0, 2.0]], "speed_rad_s": [1.5, 2.0],
              "accel_rad_s2": [10.0, 10.0]}
ADEPT = {"kind": "adept_cycle", "start_m": [0.4, -0.15], "heading_rad": float(np.pi / 2), "speed_m_s": 1.0,
         "accel_m_s2": 10.0, "rounding_m": 0.01, "dwell_s": 0.05, "cycles": 3}
KINDS = {"quintic tip": QUINTIC_TIP, "quintic joint": QUINTIC_JOINT, "scurve tip": SCURVE_TIP,
         "scurve joint": SCURVE_JOINT, "path tip": PATH_TIP, "path joint": PATH_JOINT, "adept cycle": ADEPT}


def times(m: T.Motion, n: int = 4001):
    """A grid over the motion and beyond, with every breakpoint and both sides of it."""
    b = np.concatenate([np.arange(m.cycles)[:, None] * m.period + m.breaks[None, :]]).ravel()
    return np.unique(np.concatenate([np.linspace(-0.3, m.duration + 0.3, n), b, b - 1e-9, b + 1e-9]))


# ---- the generated references, from CasADi -------------------------------------------------------
@pytest.fixture(scope="module")
def generated():
    """{generated reference: its CasADi function} (derived as a family built at run time derives it)."""
    from codegen.derive import derive
    from codegen.models import zhang

    fs = derive(zhang.spec("zhang", loops=LOOPS))
    return {r: fs[f"zhang_{r}_reference"] for r, _ in LOOPS}


def casadi_reference(generated, ref, t):
    """The generated reference of ``ref`` at times t: {output name: (n, 2)}."""
    g = generated[ref.generated_reference]
    prm = {**ARM.params, **ref.params(None)}
    p = np.array([prm[n] for n in g.params])
    f = g.function
    out = f.map(t.size)(t.reshape(1, -1), np.tile(p[:, None], (1, t.size)))
    return {f.name_out(i): np.asarray(o).T for i, o in enumerate(out)}


@pytest.mark.codegen
@pytest.mark.parametrize("name", sorted(KINDS))
def test_the_generated_reference_is_the_python_polynomial(generated, name):
    """Before, on and after every breakpoint and past the end: the same numbers (1e-12), at rest outside."""
    ref = planned(KINDS[name])
    m = ref.path()
    t = times(m)
    out = casadi_reference(generated, ref, t)
    P, Vel, A = m.evaluate(t)
    space = ("P", "P_dot", "P_ddot") if m.space == "tip" else ("q_d", "q_d_dot", "q_d_ddot")
    for key, want in zip(space, (P, Vel, A)):
        scale = max(1.0, float(np.max(np.abs(want))))
        assert np.max(np.abs(out[key] - want)) <= 1e-12 * scale, (name, key)
    outside = (t < 0) | (t >= m.duration)
    assert np.all(out[space[1]][outside] == 0) and np.all(out[space[2]][outside] == 0)
    before, after = t < 0, t >= m.duration
    np.testing.assert_array_equal(out[space[0]][before], np.broadcast_to(m.start, (int(before.sum()), 2)))
    np.testing.assert_array_equal(out[space[0]][after], np.broadcast_to(m.end, (int(after.sum()), 2)))
    if m.space == "tip":  # the joint motion is the shipped inverse kinematics of the planned tip
        inside = (t > 0) & (t < m.duration)
        q = ARM.ik(P[inside], branch=ref.branch)
        np.testing.assert_allclose(out["q_d"][inside], q, rtol=0, atol=1e-12)
        np.testing.assert_allclose(out["q_d_dot"][inside], ARM.ik_vel(q, Vel[inside]), rtol=1e-10, atol=1e-10)
    else:
        np.testing.assert_allclose(out["P"], ARM.fk(P), rtol=0, atol=1e-14)


@pytest.mark.slow
@pytest.mark.codegen
def test_the_compiled_references_built_at_run_time_are_the_python_polynomial(tmp_path, monkeypatch):
    """The kernels a scenario builds on demand give the Python-side motion (1e-12) through ``evaluate``."""
    from scarapid import _runtime

    monkeypatch.setenv("SCARAPID_CACHE", str(tmp_path))
    rep = _runtime.build(_runtime.Family("models.zhang:spec", {"loops": [list(p) for p in LOOPS]},
                                         tuple(f"{r}_reference" for r, _ in LOOPS)))
    names = {fn.split("_", 2)[2].removesuffix("_reference"): fn for fn in rep["functions"]}
    for name, table in KINDS.items():
        ref = planned(table)
        m = ref.path()
        fn = names[ref.generated_reference]
        sig = scarapid.kernels.signature(fn)
        prm = {**ARM.params, **ref.params(None)}
        t = times(m)
        out = dict(zip((n for n, _ in sig.outputs),
                       scarapid.evaluate(fn, t.reshape(-1, 1), np.array([[prm[n] for n in sig.params]]))))
        P, Vel, A = m.evaluate(t)
        space = ("P", "P_dot", "P_ddot") if m.space == "tip" else ("q_d", "q_d_dot", "q_d_ddot")
        for key, want in zip(space, (P, Vel, A)):
            assert np.max(np.abs(out[key] - want)) <= 1e-12 * max(1.0, float(np.max(np.abs(want)))), (name, key)


def docs_page(name: str) -> str:
    return (ROOT / "docs" / "guide" / f"{name}.md").read_text()


def docs_reference(name: str) -> dict:
    """The ``[reference]`` table of a docs page's TOML example."""
    page = docs_page(name)
    block = page[page.index("```toml\n") + 8 :]
    return tomllib.loads(block[: block.index("```")])["reference"]


@pytest.mark.codegen
def test_the_docs_state_the_generated_references_cost():
    """The cost table of the docs page is the generated functions' instruction counts."""
    import casadi as ca

    from codegen.derive import derive
    from codegen.models import zhang
    from codegen.models.references import PP_DEGREE, PP_PIECES

    assert (PP_PIECES, PP_DEGREE) == (T.PIECES, T.DEGREE)  # the planners' and the generated references' sizes
    fs = derive(zhang.spec("zhang", loops=[("ppoly", "pid"), ("ppoly_tip", "pid"), ("lspb", "pid")]))
    rows = []
    for name in ("ppoly_reference", "ppoly_tip_reference", "lspb_reference", "ppoly_pid_rhs", "ppoly_tip_pid_rhs",
                 "lspb_pid_rhs"):
        f = fs[f"zhang_{name}"].function
        ops = [f.instruction_id(k) for k in range(f.n_instructions())]
        moves = sum(ops.count(op) for op in (ca.OP_INPUT, ca.OP_CONST, ca.OP_OUTPUT))
        rows.append(f"| `zhang_{name}` | {f.n_instructions()} | {f.n_instructions() - moves} |")
    page = docs_page("motions")
    table = page[page.index("<!-- motion costs -->") : page.index("<!-- /motion costs -->")]
    assert [ln for ln in table.splitlines() if ln.startswith("| `")] == rows


def test_the_docs_pages_print_what_the_planners_compute():
    via = planned(docs_reference("motion-path")).via()
    page = " ".join(docs_page("motion-path").split())
    tol = [1e3 * x for x in via.tolerances[1:3]]
    assert f"passes {tol[0]:.3f} mm and {tol[1]:.3f} mm from the via points" in page
    assert f"takes {via.motion.n_pieces} pieces per cycle of {via.motion.period:g} s" in page
    cyc = planned(docs_reference("motion-adept-cycle")).cycle()
    page = " ".join(docs_page("motion-adept-cycle").split())
    assert f"the vertical moves take {cyc.t_vertical_s:g} s" in page
    assert f"the across move {cyc.t_across_s:g} s and a cycle {cyc.motion.period:.4f} s, in {cyc.motion.n_pieces} " \
           "pieces" in page
    assert docs_reference("motion-quintic") == QUINTIC_TIP and docs_reference("motion-scurve") == SCURVE_TIP
    with pytest.raises(TrajectoryError) as exc:  # the example message of the overview
        planned({**QUINTIC_TIP, "start_m": [0.3, 0.04], "end_m": [-0.3, 0.04]})
    quoted = re.search(r"`(the path leaves the workspace at t = [^`]*)`", " ".join(docs_page("motions").split()))
    assert quoted and quoted.group(1) in str(exc.value)
    # the quintic's peaks: 1.875 |D| / t_f and 10 / sqrt(3) |D| / t_f^2 = 5.774 |D| / t_f^2
    m = T.quintic([0.0], [1.0], 1.0)
    _, V, A = m.evaluate(np.linspace(0, 1, 200001))
    page = " ".join(docs_page("motion-quintic").split())
    assert f"Peak speed {V.max():.3f} |Δ| / t_f" in page and f"peak acceleration {A.max():.3f} |Δ| / t_f²" in page


# ---- quintic -------------------------------------------------------------------------------------
@pytest.mark.parametrize("table", [QUINTIC_TIP, QUINTIC_JOINT], ids=["tip", "joint"])
def test_quintic_is_the_textbook_polynomial_with_exact_ends_and_c2(table):
    ref = planned(table)
    m = ref.path()
    a, b = (np.array(table["start_m"]), np.array(table["end_m"])) if ref.tip else \
        (np.array(table["q_start_rad"]), np.array(table["q_end_rad"]))
    tf = table["t_f_s"]
    t = np.linspace(0, tf, 1001)
    u = t / tf
    s = 10 * u**3 - 15 * u**4 + 6 * u**5
    sd = (30 * u**2 - 60 * u**3 + 30 * u**4) / tf
    sdd = (60 * u - 180 * u**2 + 120 * u**3) / tf**2
    P, Vel, A = m.evaluate(t)
    np.testing.assert_allclose(P, a + s[:, None] * (b - a), rtol=0, atol=1e-14)
    np.testing.assert_allclose(Vel, sd[:, None] * (b - a), rtol=0, atol=1e-13)
    np.testing.assert_allclose(A, sdd[:, None] * (b - a), rtol=0, atol=1e-12)
    P0, V0, A0 = m.evaluate([-1.0, 0.0])
    P1, V1, A1 = m.evaluate([tf, tf + 1.0])
    np.testing.assert_array_equal(P0, [a, a])  # exact ends, at rest
    np.testing.assert_array_equal(P1, [b, b])
    np.testing.assert_array_equal(np.vstack([V0, V1, A1]), 0.0)
    np.testing.assert_allclose(A0, 0.0, atol=0)
    # C2 at the end: the last instant of the move joins the rest within rounding
    Pe, Ve, Ae = m.evaluate([tf * (1 - 1e-12)])
    assert np.max(np.abs(Pe - b)) < 1e-12 and np.max(np.abs(Ve)) < 1e-10 and np.max(np.abs(Ae)) < 1e-8
    assert ref.kinks(None) == [tf] and ref.horizon() == tf and ref.design_window(5.0) == (0.0, tf)
    assert ref.cartesian == ("start_m" in table) and ref.generated_reference == ("ppoly_tip" if ref.tip else "ppoly")


# ---- S-curve -------------------------------------------------------------------------------------
def lp_reach(Tm, v, a, j, n=400):
    """The farthest rest-to-rest travel in time Tm with the jerk constant on n steps, within the limits (an LP)."""
    from scipy import sparse
    from scipy.optimize import linprog

    dt = Tm / n
    J, Ac, Sp, Ps = 0, n, 2 * n + 1, 3 * n + 2  # x = [jerk (n), acceleration, speed, position (n + 1 each)]
    rows, cols, vals, rhs = [], [], [], []

    def eq(terms):
        for c, val in terms:
            rows.append(len(rhs))
            cols.append(c)
            vals.append(val)
        rhs.append(0.0)

    for k in range(n):  # the exact integration of a constant jerk over a step
        eq([(Ac + k + 1, 1), (Ac + k, -1), (J + k, -dt)])
        eq([(Sp + k + 1, 1), (Sp + k, -1), (Ac + k, -dt), (J + k, -dt**2 / 2)])
        eq([(Ps + k + 1, 1), (Ps + k, -1), (Sp + k, -dt), (Ac + k, -dt**2 / 2), (J + k, -dt**3 / 6)])
    for c in (Ac, Sp, Ps, Ac + n, Sp + n):  # from rest at 0, to rest
        eq([(c, 1)])
    A_eq = sparse.csr_matrix((vals, (rows, cols)), shape=(len(rhs), 4 * n + 3))
    bounds = [(-j, j)] * n + [(-a, a)] * (n + 1) + [(-v, v)] * (n + 1) + [(None, None)] * (n + 1)
    c = np.zeros(4 * n + 3)
    c[Ps + n] = -1.0
    res = linprog(c, A_eq=A_eq, b_eq=rhs, bounds=bounds, method="highs")
    assert res.status == 0
    return -res.fun


def lp_minimum_time(h, v, a, j):
    """The shortest duration whose LP reach is h (bisection to 1e-9 s)."""
    lo, hi = 0.0, 1.0
    while lp_reach(hi, v, a, j) < h:
        hi *= 2
    while hi - lo > 1e-9:
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if lp_reach(mid, v, a, j) < h else (lo, mid)
    return hi


@pytest.mark.slow
@pytest.mark.parametrize(
    ("case", "h", "v", "a", "j"),
    [("both limits reached", 1.0, 1.0, 2.0, 10.0), ("a_max reached, v_max not", 0.3, 1.0, 2.0, 10.0),
     ("v_max reached, a_max not", 1.0, 1.0, 4.0, 10.0), ("neither reached", 0.05, 1.0, 2.0, 10.0)],
)
def test_double_s_time_is_the_minimum_a_linear_program_finds(case, h, v, a, j):
    """The closed form against a search over every jerk profile piecewise constant on 400 steps."""
    p = T.DoubleS.plan(h, v, a, j)
    reached_a, reached_v = p.T_a > 2 * p.T_j * (1 + 1e-12), p.T_v > 0
    expect = {"both limits reached": (True, True), "a_max reached, v_max not": (True, False),
              "v_max reached, a_max not": (False, True), "neither reached": (False, False)}
    assert (reached_a, reached_v) == expect[case]
    t_lp = lp_minimum_time(h, v, a, j)
    assert p.T * (1 - 1e-9) <= t_lp <= p.T * (1 + 1e-4), (case, p.T, t_lp)
    assert p.v_lim <= v * (1 + 1e-12) and p.a_lim <= a * (1 + 1e-12)
    assert (abs(p.v_lim - v) < 1e-12) == reached_v and (abs(p.a_lim - a) < 1e-12) == reached_a


def finite_differences(P, dt):
    """Speed, acceleration and jerk of samples P (n, d) at spacing dt (central differences)."""
    v = np.diff(P, axis=0) / dt
    a = np.diff(P, 2, axis=0) / dt**2
    jk = np.diff(P, 3, axis=0) / dt**3
    return v, a, jk


@pytest.mark.codegen
@pytest.mark.parametrize("table", [SCURVE_TIP, SCURVE_JOINT, {**SCURVE_TIP, "straight": True}],
                         ids=["tip", "joint", "straight"])
def test_scurve_stays_within_its_limits_and_ends_exactly_together(generated, table):
    """Finite differences of the generated reference: |v|, |a|, |j| within each axis's limits; exact ends."""
    ref = planned(table)
    m = ref.path()
    tip = ref.tip
    lim = [np.array(table[k]) for k in (("v_max_m_s", "a_max_m_s2", "j_max_m_s3") if tip else
                                        ("v_max_rad_s", "a_max_rad_s2", "j_max_rad_s3"))]
    dt = 2e-4
    t = np.arange(-0.01, m.duration + 0.01, dt)
    out = casadi_reference(generated, ref, t)
    P = out["P"] if tip else out["q_d"]
    v, a, jk = finite_differences(P, dt)
    assert np.all(np.abs(v) <= lim[0] * (1 + 1e-6)), np.max(np.abs(v), axis=0)
    assert np.all(np.abs(a) <= lim[1] * (1 + 1e-5)), np.max(np.abs(a), axis=0)
    assert np.all(np.abs(jk) <= lim[2] * (1 + 1e-3)), np.max(np.abs(jk), axis=0)
    a0, b0 = (table["start_m"], table["end_m"]) if tip else (table["q_start_rad"], table["q_end_rad"])
    end = m.evaluate([m.duration, m.duration + 1.0])[0]
    np.testing.assert_array_equal(m.evaluate([0.0])[0][0], a0)
    np.testing.assert_array_equal(end, [b0, b0])
    # the last instant of the move joins its end within rounding (C2: the acceleration too)
    Pe, Ve, Ae = m.evaluate([m.duration * (1 - 1e-13)])
    assert np.max(np.abs(Pe - b0)) < 1e-12 and np.max(np.abs(Ve)) < 1e-9 and np.max(np.abs(Ae)) < 1e-7
    profiles = ref.profiles()
    D = np.array(b0) - np.array(a0)
    if table.get("straight"):  # one profile of the fraction of the move: on the line
        frac = (P - np.array(a0)) @ D / (D @ D)
        np.testing.assert_allclose(P, np.array(a0) + frac[:, None] * D, rtol=0, atol=1e-14)
        want = T.DoubleS.plan(1.0, *(float(np.min(x / np.abs(D))) for x in lim)).T
        assert m.duration == pytest.approx(want, rel=1e-15)
        own = [T.DoubleS.plan(abs(D[i]), lim[0][i], lim[1][i], lim[2][i]).T for i in range(2)]
        assert m.duration >= max(own) * (1 - 1e-12)
    else:  # the slowest axis sets the time, at its own minimum; the others are stretched to it
        own = [T.DoubleS.plan(abs(D[i]), lim[0][i], lim[1][i], lim[2][i]) for i in range(2)]
        slow = int(np.argmax([p.T for p in own]))
        assert m.duration == own[slow].T
        fast = 1 - slow
        lam = own[fast].T / m.duration
        assert lam < 1
        assert profiles[fast].v_lim == pytest.approx(lam * own[fast].v_lim, rel=1e-12)
        assert profiles[fast].a_lim == pytest.approx(lam**2 * own[fast].a_lim, rel=1e-12)
        assert profiles[fast].jerk == pytest.approx(lam**3 * lim[2][fast], rel=1e-12)
        assert np.max(np.abs(v[:, slow])) == pytest.approx(own[slow].v_lim, rel=1e-3)
    assert ref.kinks(None)[-1] == m.duration and len(ref.kinks(None)) == m.n_pieces


# ---- path through via points ---------------------------------------------------------------------
def test_via_path_meets_craig_blend_tolerances_and_runs_on_the_lines():
    """Craig §7.3 typed here: leg speeds, blend times |dv| / a, the pass |dv| t_b / 8 from each via point."""
    ref = planned(PATH_TIP)
    via = ref.via()
    m = via.motion
    W = np.array(PATH_TIP["waypoints_m"])
    td = np.array(PATH_TIP["durations_s"])
    acc = PATH_TIP["accel_m_s2"]
    # one way out: from a stop at waypoint 0 to the stop at the last, via 1 and 2 (Craig's first-segment
    # blend t_1 = t_d - sqrt(t_d^2 - 2 D / a) and speed D / (t_d - t_1 / 2); the last leg alike)
    D = np.diff(W, axis=0)
    L = np.linalg.norm(D, axis=1)
    t1 = td[0] - np.sqrt(td[0] ** 2 - 2 * L[0] / acc)
    tn = td[2] - np.sqrt(td[2] ** 2 - 2 * L[2] / acc)
    vel = [D[0] / (td[0] - t1 / 2), D[1] / td[1], D[2] / (td[2] - tn / 2)]
    for k in (1, 2):  # the via points of the way out
        dv = np.linalg.norm(vel[k] - vel[k - 1])
        tol = dv * (dv / acc) / 8
        assert via.tolerances[k] == pytest.approx(tol, rel=1e-12)
        t_k = via.times[k]
        assert t_k == pytest.approx([0.0, td[0], td[0] + td[1]][k], rel=1e-12)
        tt = np.linspace(t_k - 0.2, t_k + 0.2, 400001)
        P = m.evaluate(tt)[0]
        dist = np.linalg.norm(P - W[k], axis=1)
        assert dist.min() <= tol * (1 + 1e-9) and dist[200000] == pytest.approx(tol, rel=1e-9)
    # every linear piece lies on the line through its waypoints, at their nominal times
    t = times(m, 20001)
    t = t[(t >= 0) & (t <= m.period)]
    P, Vel, A = m.evaluate(t)
    linear = np.all(A == 0, axis=1) & np.any(Vel != 0, axis=1)
    assert linear.sum() > 1000
    visits = np.array(via.visits)
    seg = np.searchsorted(via.times, t[linear], side="right") - 1
    a, b = W[visits[seg]], W[visits[seg + 1]]
    ta, tb = via.times[seg], via.times[seg + 1]
    d = b - a
    cross = (P[linear] - a)[:, 0] * d[:, 1] - (P[linear] - a)[:, 1] * d[:, 0]
    assert np.max(np.abs(cross) / np.linalg.norm(d, axis=1)) < 1e-15
    interior = (visits[seg] != 0) & (visits[seg + 1] != 0) & (visits[seg] != 3) & (visits[seg + 1] != 3)
    on_time = a + ((t[linear] - ta) / (tb - ta))[:, None] * d  # the line through both waypoints at their times
    np.testing.assert_allclose(P[linear][interior], on_time[interior], rtol=0, atol=1e-14)
    # the magnitude of the acceleration is the blend's, never more; C1 at every breakpoint
    assert np.max(np.linalg.norm(A, axis=1)) <= acc * (1 + 1e-12)
    for bk in m.breaks[1:-1]:
        lo, hi = m.evaluate([bk * (1 - 1e-13)]), m.evaluate([bk])
        assert np.max(np.abs(lo[0] - hi[0])) < 1e-12 and np.max(np.abs(lo[1] - hi[1])) < 1e-10


def test_via_path_stops_dwells_and_repeats():
    ref = planned(PATH_TIP)
    via = ref.via()
    m = via.motion
    W = np.array(PATH_TIP["waypoints_m"])
    assert via.visits == (0, 1, 2, 3, 2, 1, 0) and m.cycles == 2
    # the turn at the last waypoint: reached at rest, held for its dwell, left again
    t3 = via.times[3]
    P, Vel, _ = m.evaluate(np.linspace(t3, t3 + 0.2, 11))
    np.testing.assert_array_equal(P, np.broadcast_to(W[3], P.shape))
    np.testing.assert_array_equal(Vel, 0.0)
    assert via.tolerances[0] == via.tolerances[3] == via.tolerances[6] == 0.0
    # the cycle ends at its start at rest (after the first waypoint's dwell) and repeats
    t = np.linspace(0, m.period, 5001)
    P1, V1, A1 = m.evaluate(t)
    P2, V2, A2 = m.evaluate(t + m.period)
    np.testing.assert_allclose(P2, P1, rtol=0, atol=1e-15)
    np.testing.assert_allclose(V2, V1, rtol=0, atol=1e-13)
    np.testing.assert_array_equal(m.evaluate([m.duration, 99.0])[0], [W[0], W[0]])
    assert m.duration == pytest.approx(2 * m.period, rel=1e-15)
    assert ref.horizon() == m.duration and ref.design_window(9.0) == (0.0, m.period)
    kinks = ref.kinks(None)
    assert len(kinks) == 2 * m.n_pieces and kinks[-1] == m.duration


def test_joint_path_at_its_speed_limits():
    """Per-joint limits: each leg runs at the largest speed along it, the blends within each joint's acceleration."""
    ref = planned(PATH_JOINT)
    m = ref.path()
    W = np.array(PATH_JOINT["waypoints_rad"])
    vmax, amax = np.array(PATH_JOINT["speed_rad_s"]), np.array(PATH_JOINT["accel_rad_s2"])
    t = np.linspace(0, m.duration, 200001)
    P, Vel, A = m.evaluate(t)
    assert np.all(np.abs(Vel) <= vmax * (1 + 1e-12)) and np.all(np.abs(A) <= amax * (1 + 1e-12))
    for k in range(2):  # on each leg, the joint that limits it reaches its speed limit
        u = (W[k + 1] - W[k]) / np.linalg.norm(W[k + 1] - W[k])
        i = int(np.argmax(np.abs(u) / vmax))
        seg = (t > ref.via().times[k]) & (t < ref.via().times[k + 1])
        assert np.max(np.abs(Vel[seg, i])) == pytest.approx(vmax[i], rel=1e-12)
    assert ref.cartesian is False and ref.generated_reference == "ppoly"


# ---- the SCARA cycle -----------------------------------------------------------------------------
def test_adept_cycle_planar_projection():
    """Across 305 mm along the heading and back; at rest at each end for the vertical moves' time; periodic."""
    ref = planned(ADEPT)
    cyc = ref.cycle()
    m, z = cyc.motion, cyc.vertical
    A0 = np.array(ADEPT["start_m"])
    u = np.array([np.cos(ADEPT["heading_rad"]), np.sin(ADEPT["heading_rad"])])
    v, a, r, h, w = ADEPT["speed_m_s"], ADEPT["accel_m_s2"], ADEPT["rounding_m"], 0.025, 0.305
    t = np.linspace(0, m.period, 400001)
    P, Vel, Acc = m.evaluate(t)
    along = (P - A0) @ u
    np.testing.assert_allclose(P, A0 + along[:, None] * u, rtol=0, atol=1e-15)  # on the line of the move
    assert along.max() == pytest.approx(w, rel=1e-12) and along.min() == pytest.approx(0.0, abs=1e-15)
    assert np.max(np.linalg.norm(Vel, axis=1)) == pytest.approx(v, rel=1e-12)
    assert np.max(np.linalg.norm(Acc, axis=1)) == pytest.approx(a, rel=1e-12)
    # the vertical moves (25 mm, below v^2 / a: a triangle of peak sqrt(h a)) take 2 sqrt(h / a)
    t_z = 2 * np.sqrt(h / a)
    assert cyc.t_vertical_s == pytest.approx(t_z, rel=1e-15)
    assert cyc.t_across_s == pytest.approx(w / v + v / a, rel=1e-15)
    Z = z.evaluate(t)[0][:, 0]
    assert Z.max() == pytest.approx(h, rel=1e-12)
    # the across move starts when the up move has r still to rise, the down move when it has r still to go
    t_across = m.breaks[1]
    assert z.evaluate([t_across])[0][0, 0] == pytest.approx(h - r, rel=1e-12)
    down = [k for k in range(z.n_pieces) if z.coeffs[k, 0, 0] == h and z.coeffs[k, 2, 0] < 0][0]
    t_down = z.breaks[down]
    assert (m.evaluate([t_down])[0][0] - A0) @ u == pytest.approx(w - r, rel=1e-12)
    # the arm rests at the far end from the end of the across move until the down move and the dwell end
    assert m.breaks[4] == pytest.approx(t_across + cyc.t_across_s, rel=1e-15)
    assert m.breaks[5] - m.period / 2 == pytest.approx(t_across, rel=1e-12)  # (then the way back)
    assert t_down + t_z + ADEPT["dwell_s"] == pytest.approx(m.period / 2, rel=1e-15)
    # periodic: every cycle the same, from rest at the start back to it
    P2 = m.evaluate(t + m.period)[0]
    np.testing.assert_allclose(P2, P, rtol=0, atol=1e-15)
    np.testing.assert_array_equal(m.evaluate([0.0, m.period, m.duration, m.duration + 5])[0], np.tile(A0, (4, 1)))
    assert m.cycles == 3 and ref.horizon() == pytest.approx(3 * m.period, rel=1e-15)
    assert ref.cartesian and ref.generated_reference == "ppoly_tip"


def test_adept_cycle_without_rounding_waits_the_whole_vertical_moves():
    ref = planned({**ADEPT, "rounding_m": 0.0, "dwell_s": 0.0})
    cyc = ref.cycle()
    m = cyc.motion
    b = m.breaks
    assert b[1] == pytest.approx(cyc.t_vertical_s, rel=1e-15)  # at rest for the whole up move
    assert m.period / 2 == pytest.approx(2 * cyc.t_vertical_s + cyc.t_across_s, rel=1e-15)


# ---- bad input and the workspace -----------------------------------------------------------------
@pytest.mark.parametrize(
    ("table", "error", "match"),
    [
        ({**SCURVE_TIP, "v_max_m_s": [0.5, 0.0]}, ParameterError, r"\[reference\] v_max_m_s must be > 0 m/s"),
        ({**SCURVE_TIP, "j_max_m_s3": [1.0, -2.0]}, ParameterError, r"\[reference\] j_max_m_s3 must be > 0"),
        ({**SCURVE_TIP, "end_m": [0.3, float("nan")]}, ParameterError, r"\[reference\] end_m\[1\] must be finite"),
        ({**SCURVE_TIP, "start_m": [0.3, 0.2, 0.1]}, ParameterError, r"\[reference\] start_m .*needs 2 entries"),
        ({**SCURVE_TIP, "q_end_rad": [0.3, 0.2]}, ParameterError, r"kind = 'scurve'\) needs either q_start_rad"),
        ({**SCURVE_TIP, "end_m": SCURVE_TIP["start_m"]}, ParameterError, r"start and end coincide"),
        ({**QUINTIC_TIP, "t_f_s": 0.0}, ParameterError, r"\[reference\] t_f_s must be > 0 s"),
        ({k: v for k, v in QUINTIC_TIP.items() if k != "end_m"}, ParameterError, r"needs either q_start_rad"),
        ({**PATH_TIP, "waypoints_m": [[0.3, 0.1]]}, ParameterError, r"\[reference\] waypoints_m needs at least 2"),
        ({**PATH_TIP, "waypoints_m": [[0.3, 0.1], [0.3]]}, ParameterError, r"\[reference\] waypoints_m\[1\] must be"),
        ({**PATH_TIP, "durations_s": [0.6, 0.5]}, ParameterError, r"\[reference\] durations_s needs 3 durations"),
        ({**PATH_TIP, "durations_s": [0.6, -0.5, 1.0]}, ParameterError, r"\[reference\] durations_s must be > 0 s"),
        ({**PATH_TIP, "dwell_s": [0.1]}, ParameterError, r"\[reference\] dwell_s needs 4 times"),
        ({**PATH_TIP, "speed_m_s": 0.3}, ParameterError, r"either the leg durations .*durations_s or the speed"),
        ({**PATH_TIP, "speed_rad_s": [1.0, 1.0]}, ParameterError, r"speed_rad_s is for a joint path"),
        ({**PATH_TIP, "repeat": -1}, ParameterError, r"\[reference\] repeat must be >= 0"),
        ({**PATH_TIP, "waypoints_m": [[0.3, 0.1], [0.3, 0.1], [0.2, 0.2], [0.2, 0.3]]}, ParameterError,
         r"waypoints 0 and 1 coincide"),
        ({**PATH_TIP, "durations_s": [0.1, 0.5, 0.4]}, TrajectoryError,
         r"\[reference\] durations_s\[0\] = 0.1 s is too short for leg 0 \(0.25 m long\)"),
        ({**PATH_TIP, "accel_m_s2": 1.0, "durations_s": [2.0, 0.2, 2.0]}, TrajectoryError,
         r"leg 1 \(0.212132 m long\) is too short for its blends with \[reference\] durations_s\[1\]"),
        ({"kind": "path", "waypoints_m": [[0.3 + 0.004 * k, 0.1 * (k % 2)] for k in range(20)], "speed_m_s": 0.05,
          "accel_m_s2": 20.0}, ParameterError, r"\[reference\] waypoints_m: the motion needs 39 polynomial pieces, "
         r"more than the 31"),
        ({**ADEPT, "speed_m_s": 2.0}, TrajectoryError,
         r"\[reference\] speed_m_s = 2 m/s cannot be reached within the width \[reference\] width_m = 305 mm .*"
         r"at most sqrt\(width accel\) = 1.74642 m/s"),
        ({**ADEPT, "rounding_m": 0.03}, ParameterError, r"\[reference\] rounding_m = 30 mm must not exceed the height"),
        ({**ADEPT, "cycles": 0}, ParameterError, r"\[reference\] cycles must be >= 1"),
        ({**ADEPT, "accel_m_s2": 0.0}, ParameterError, r"\[reference\] accel_m_s2 must be > 0 m/s\^2"),
    ],
)
def test_bad_input_names_the_key_before_anything_is_built(table, error, match, tmp_path, monkeypatch):
    monkeypatch.setenv("SCARAPID_CACHE", str(tmp_path))
    with pytest.raises(error, match=match):
        scarapid.Scenario.from_mapping(zhang_doc(table))
    assert not any(tmp_path.iterdir())  # nothing built


@pytest.mark.parametrize(
    ("table", "match"),
    [
        ({**QUINTIC_TIP, "end_m": [0.6, 0.0]}, r"the path leaves the workspace at t = 0\.\d{4} s: path point \(.*\) mm "
         r"lies .* mm beyond reach"),
        # a straight move along y = 40 mm passes inside the inner circle (50 mm)
        ({**QUINTIC_TIP, "start_m": [0.3, 0.04], "end_m": [-0.3, 0.04]}, r"the path leaves the workspace at "
         r"t = 0\.\d{4} s: path point \(.*, 40.00\) mm lies .* mm inside the inner limit"),
        ({**ADEPT, "start_m": [0.45, 0.1]}, r"the path leaves the workspace at t = \d\.\d{4} s: path point"),
    ],
)
def test_a_tip_motion_out_of_the_workspace_is_refused_with_its_time_and_point(table, match):
    with pytest.raises(TrajectoryError, match=r"\[reference\]: " + match):
        scarapid.Scenario.from_mapping(zhang_doc(table))


def test_a_tip_motion_ending_stretched_is_refused_at_its_end():
    """An S-curve to the outer circle: the singular pose is named at the end of the move, with its point."""
    from scarapid.scenario.format import section_from_table

    table = {**SCURVE_TIP, "end_m": [0.55, 0.0]}
    t_end = section_from_table("reference", table).path().duration  # (planned; not yet checked)
    with pytest.raises(TrajectoryError, match=rf"\[reference\]: the path passes a singular pose at t = {t_end:.4f} s, "
                       r"point \(550.00, 0.00\) mm: \|sin\(beta2 - beta1\)\| = 0"):
        scarapid.Scenario.from_mapping(zhang_doc(table))


def test_the_workspace_check_finds_the_closest_approach_between_samples():
    """A move grazing the inner circle between two samples: the exact extreme of |P| refuses it."""
    r_in = ARM.reach[0]
    # a fast straight move whose closest approach to the base, r_in - 1 um, lies mid-way between samples
    y = r_in - 1e-6
    m = T.quintic([0.2, y], [-0.2, y], 0.00201, space="tip")
    t = np.linspace(0, m.period, 8)  # the check's samples of a piece this short: they alone miss it
    assert np.min(np.hypot(*m.evaluate(t)[0].T)) > r_in
    with pytest.raises(TrajectoryError, match=r"inside the inner limit"):
        m.check(ARM)


def test_a_joint_motion_is_not_refused_at_a_stretched_pose():
    """Joint space: every pose is reachable, and a stretched arm is harmless to joint tracking."""
    ref = planned({**QUINTIC_JOINT, "q_start_rad": [0.2, 0.2], "q_end_rad": [1.0, 1.0]})  # (zhang: beta2 = beta1)
    assert ref.path().space == "joint"


def test_planned_kinds_register_and_round_trip():
    from scarapid.scenario.base import Reference
    from scarapid.scenario.reference import Planned

    assert list(Reference.kinds())[3:] == ["quintic", "scurve", "path", "adept_cycle"]
    assert Planned not in Reference.kinds().values()
    for table in KINDS.values():
        ref = planned(table)
        again = planned({"kind": ref.kind, **config.to_table(ref)})
        assert again == ref and again.params(None) == ref.params(None)


# ---- scenarios (once the loops of non-shipped kinds resolve) -------------------------------------
@pytest.mark.slow
@pytest.mark.codegen
@pytest.mark.parametrize("name", sorted(KINDS))
def test_computed_torque_with_the_exact_model_tracks_every_kind(name):
    """Zero initial error and the plant's own model: the error stays at the integrator's tolerance."""
    sc = scenario(zhang_doc(KINDS[name]))
    m = sc.reference.path()
    assert sc.t_end == m.duration
    kinks = [k for k in m.kinks() if 0 < k < sc.t_end]
    np.testing.assert_array_equal(sc.plan.breaks, kinks)
    r = sc.run()
    assert np.max(np.abs(r.e)) < 1e-8, (name, np.max(np.abs(r.e)))
    ref = sc.reference_at(r.t)
    want = m.evaluate(r.t)[0]
    np.testing.assert_allclose(ref["P"] if m.space == "tip" else ref["q_d"], want, rtol=0, atol=1e-12)
    if m.space == "tip":
        assert r.metrics["e_tf_mm"] < 1e-6 and r.tip_error is not None


@pytest.mark.slow
@pytest.mark.codegen
def test_run_batch_of_planned_kinds_equals_separate_runs():
    doc = zhang_doc(SCURVE_TIP, controller={"kind": "pid", "KP": [2000.0, 1500.0], "KI": [100.0, 100.0],
                                            "KD": [200.0, 150.0]})
    sc = scenario(doc)
    values = [[0.4, 0.6], [0.5, 0.8], [0.7, 1.0]]
    batch = scarapid.run_batch(sc, {"reference.v_max_m_s": values})
    assert batch.ok.all()
    for i, v in enumerate(values):
        one = sc.with_({"reference.v_max_m_s": v}).run()
        np.testing.assert_array_equal(batch[i].x, one.x)
        assert batch[i].metrics["e_tf_mm"] == one.metrics["e_tf_mm"]
    # a variation the workspace refuses is a run that was not built, named
    bad = scarapid.run_batch(sc, [{"reference.end_m": [0.6, 0.0]}, {}])
    assert bad.status[0] == NOT_BUILT and "beyond reach" in bad.failures[0] and bad.status[1] == 0
