"""Property tests of the compiled entry points: shapes, finiteness, agreement with CasADi, no crash.

CI runs a fixed seed and a bounded budget (profile "ci"); `make fuzz` runs the
"fuzz" profile with a larger budget. Each case is counted (see conftest).
"""

from __future__ import annotations

import functools

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import scarapid
from codegen.models import arm as arm_mod
from tests._fuzzcount import FUZZ_CASES

MODELS = st.sampled_from(["zhang", "ngamsom"])
POS = st.floats(1e-3, 1e3)
NONNEG = st.floats(0.0, 1e3)


def count(name):
    FUZZ_CASES[name] = FUZZ_CASES.get(name, 0) + 1


@st.composite
def valid_params(draw):
    d = {k: draw(POS) for k in ("L1", "L2", "m1", "m2", "I1", "I2")}
    d.update({k: draw(NONNEG) for k in ("m_p", "I_p", "C1", "C2", "g_plane")})
    d["Lc1"] = d["L1"] * draw(st.floats(0, 1))
    d["Lc2"] = d["L2"] * draw(st.floats(0, 1))
    return d


@given(model=MODELS, params=valid_params(), q=hnp.arrays(float, 2, elements=st.floats(-1e3, 1e3)),
       qd=hnp.arrays(float, 2, elements=st.floats(-1e2, 1e2)),
       tau=hnp.arrays(float, 2, elements=st.floats(-1e4, 1e4)))
def test_compiled_dynamics_agree_with_casadi(derived, model, params, q, qd, tau):
    count("dynamics vs casadi")
    arm = scarapid.model(model, **params)
    p = arm.p[0]
    for quantity, args, got in (
        ("mass_matrix", (q, p), arm.mass_matrix(q)),
        ("bias", (q, qd, p), arm.bias(q, qd)),
        ("forward_dynamics", (q, qd, tau, p), arm.forward_dynamics(q, qd, tau)),
    ):
        want = np.asarray(derived[f"{model}_{quantity}"].function(*args)).reshape(np.shape(got))
        assert np.all(np.isfinite(got))
        scale = np.max(np.abs(want)) + 1e-300
        # forward dynamics divides by det(M), which the extreme ranges here can make ill-conditioned
        tol = 1e-12 if quantity != "forward_dynamics" else 1e-12 * max(1.0, np.linalg.cond(arm.mass_matrix(q)))
        assert np.max(np.abs(got - want)) <= 4 * tol * scale


ALL_FUNCTIONS = sorted(scarapid.signatures())


@pytest.mark.parametrize("name", ALL_FUNCTIONS)
@settings(max_examples=max(3, settings.default.max_examples // 30))
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(1, 19))
def test_every_compiled_function_agrees_with_casadi(derived, name, seed, n):
    """Every generated function (not just the three above), at random points of its sampler's domain,
    odd batch sizes included (SIMD lane remainders), within the tolerance of tests/test_agreement.py."""
    from tests.samplers import sampler_for
    from tests.test_agreement import RTOL, SCALE_TOL

    count("functions vs casadi")
    sig = scarapid.signature(name)
    inputs = sampler_for(sig)(np.random.default_rng(seed), sig, n)
    got = scarapid.evaluate(name, *inputs)
    ref = derived[name].function.map(n)(*[a.T for a in inputs])
    ref = ref if isinstance(ref, tuple) else (ref,)
    for j, (g, w) in enumerate(zip(got, ref)):
        rows, cols = sig.outputs[j][1]
        w = np.asarray(w).reshape(rows, cols, n, order="F").transpose(2, 1, 0).reshape(n, rows * cols)
        scale = np.max(np.abs(w), axis=1, keepdims=True)
        assert np.all(np.abs(g - w) <= np.maximum(RTOL * np.abs(w), SCALE_TOL * scale)), (name, j)


ANY_FLOAT = st.floats(allow_nan=True, allow_infinity=True) | st.integers(-5, 5) | st.booleans() | st.none()


@given(model=MODELS, changes=st.dictionaries(st.sampled_from(arm_mod.NAMES + ("bogus",)), ANY_FLOAT, max_size=4))
def test_model_construction_validates_or_works(model, changes):
    count("model construction")
    try:
        arm = scarapid.model(model, **changes)
    except scarapid.ParameterError:
        return
    M = arm.mass_matrix([0.0, 0.5])
    assert np.all(np.isfinite(M)) and np.all(np.linalg.eigvalsh(M) > 0)


DTYPES = st.sampled_from([np.float64, np.float32, np.int64, np.int32, np.complex128, np.bool_, object])


@given(dtype=DTYPES, shape=hnp.array_shapes(min_dims=0, max_dims=3, min_side=0, max_side=3),
       order=st.sampled_from(["C", "F"]), data=st.data())
def test_array_inputs_raise_or_give_right_shapes(dtype, shape, order, data):
    count("array inputs")
    if dtype is object:
        arr = np.empty(shape, dtype=object)
        arr[...] = 0.5
    else:
        bounded = {} if dtype in (np.complex128, np.bool_) else {"min_value": -10, "max_value": 10}
        elements = hnp.from_dtype(np.dtype(dtype), allow_nan=False, allow_infinity=False, **bounded)
        arr = data.draw(hnp.arrays(dtype, shape, elements=elements))
        arr = np.asarray(arr, order=order)
    arm = scarapid.model("zhang")
    try:
        out = arm.mass_matrix(arr)
    except scarapid.ParameterError:
        return
    assert np.dtype(dtype).kind in "iuf"
    assert out.shape == (2, 2) if arr.shape == (2,) else out.shape == (arr.shape[0], 2, 2)
    assert np.all(np.isfinite(out))


@given(model=MODELS, x=st.floats(-1.0, 1.0), y=st.floats(-1.0, 1.0), branch=st.sampled_from([1, -1]))
def test_ik_raises_or_round_trips(model, x, y, branch):
    count("inverse kinematics")
    arm = scarapid.model(model)
    try:
        q = arm.ik([x, y], branch=branch)
    except (scarapid.WorkspaceError, scarapid.SingularityError):
        r_in, r_out = arm.reach
        rho = np.hypot(x, y)
        assert rho > r_out * (1 - 1e-9) or rho < r_in * (1 + 1e-9) or rho < 1e-9
        return
    # on a reach boundary (the arm stretched or folded) the elbow angle is acos(c) at |c| = 1, where an
    # error eps in c moves it by sqrt(2 eps): the tip by about L sqrt(2 eps) = 1.2e-8 m on these arms
    r_in, r_out = arm.reach
    edge = min(abs(np.hypot(x, y) - r_in), abs(np.hypot(x, y) - r_out)) < 1e-6 * r_out
    np.testing.assert_allclose(arm.fk(q), [x, y], atol=1e-7 if edge else 1e-9)


@given(method=st.sampled_from(["rk4", "ab4", "dopri5"]), n=st.integers(2, 30), horizon=st.floats(1e-3, 2.0),
       steps=st.integers(1, 50), qd=hnp.arrays(float, 2, elements=st.floats(-50, 50)),
       tau=hnp.arrays(float, 2, elements=st.floats(-1e3, 1e3)))
def test_simulations_finish_finite_or_raise(method, n, horizon, steps, qd, tau):
    count("simulations")
    arm = scarapid.model("ngamsom")
    t = np.linspace(0.0, horizon, n)
    kw = {"dt": (t[1] - t[0]) / steps} if method != "dopri5" else {"max_steps": 20000}
    try:
        res = arm.simulate(t, [0.1, 0.7, *qd], tau=tau, method=method, **kw)
    except (scarapid.IntegrationError, scarapid.ParameterError) as exc:
        assume(False)  # a reported failure is a valid outcome; it is not a crash
        raise AssertionError from exc
    assert res.x.shape == (n, 4) and np.all(np.isfinite(res.x))


@pytest.mark.parametrize("scale", [1e-300, 1e-310, 1e150, 1e300])
def test_extreme_magnitudes(scale):
    """Subnormal and huge inputs give finite results or a clear error, never a silent inf/NaN."""
    count("extreme magnitudes")
    arm = scarapid.model("ngamsom")
    for call in (lambda: arm.mass_matrix([scale, scale]), lambda: arm.bias([scale, scale], [scale, scale])):
        try:
            out = call()
        except scarapid.ParameterError as exc:
            assert "not finite" in str(exc) and scale > 1e100  # only overflow may refuse states
            continue
        assert np.all(np.isfinite(out))
    # parameters: a huge link overflows the inertia, a tiny one underflows it to 0; both are refused
    try:
        M = scarapid.model("zhang", L1=scale, Lc1=0.0).mass_matrix([0.1, 0.2])
    except scarapid.ParameterError as exc:
        assert "I1" in str(exc) or "overflow" in str(exc) or "singular" in str(exc)
    else:
        assert np.all(np.isfinite(M))


@pytest.fixture(scope="module")
def zhang_setup():
    from scarapid.zhang import config

    return config.scenario(config.load())


WORKSPACE_BOX = hnp.arrays(float, 2, elements=st.floats(-0.6, 0.6))


@given(start=WORKSPACE_BOX, end=WORKSPACE_BOX, t_f=st.floats(0.05, 2.0), blend=st.floats(0.0, 0.7),
       branch=st.sampled_from([1, -1]))
def test_zhang_paths_raise_or_simulate_finite(zhang_setup, start, end, t_f, blend, branch):
    """Random straight moves: a clear error (timing, reach, singularity, divergence) or finite metrics."""
    count("zhang paths")
    try:
        reference = {"start_m": start, "end_m": end, "t_f_s": t_f, "t_b_s": blend * t_f, "branch": branch}
        run = zhang_setup.with_(reference=reference, simulation={"t_end": t_f}).run()
    except scarapid.ScarapidError:
        return
    assert all(np.isfinite(run.metrics[k]) for k in ("e_tf_mm", "J_mm2", "max_e_mm"))
    assert np.all(np.isfinite(run.x))


@functools.cache
def uncertain_model(data):
    """The box of ``data``, derived once: the derivation (a search over t and m_p) is not what is fuzzed."""
    from scarapid.ngamsom import design as D

    return D.box(data)


@given(r0=st.floats(1e-3, 20.0), r_span=st.floats(1e-3, 30.0), n_r=st.integers(1, 5),
       e0=st.floats(1.0, 300.0), e_span=st.floats(0.0, 300.0), n_e=st.integers(1, 5),
       sign=st.sampled_from(["correct", "paper"]), data=st.sampled_from(["paper", "derived"]))
def test_zgrid_ranges_agree_with_numpy(r0, r_span, n_r, e0, e_span, n_e, sign, data):
    """Random grid ranges: the compiled surface equals the vectorised NumPy one (1e-9 of |Z|) or a clear error."""
    from scarapid.ngamsom import design as D

    count("Z grid ranges")
    rho = r0 + np.linspace(0.0, r_span, n_r)
    eta = e0 + np.linspace(0.0, e_span, n_e)
    bx = uncertain_model(data)
    try:
        g = D.zgrid(rho, eta, bx=bx, sign=sign)
    except scarapid.ScarapidError:
        return
    ref = D.zgrid_numpy(rho, eta, bx=bx, sign=sign)
    assert np.all(np.isfinite(g.max_eig))
    s = D.check_sign(sign)
    for i, r in enumerate(rho):  # eigenvalues are exact to the scale of Z, not of its largest eigenvalue
        P = D.care(bx.A, bx.B, r)
        for j, e in enumerate(eta):
            norm = np.linalg.norm(D.theorem1_z(bx, P, e * r * bx.B.T @ P, s), 2)
            assert abs(g.max_eig[i, j] - ref[i, j]) <= 1e-9 * max(abs(ref[i, j]), norm), (r, e)


# ---- regressions found by `make fuzz`, pinned as plain tests -------------------------------------


def test_ik_near_the_base_keeps_the_target():
    """L1 = L2: a target 2.8e-9 m from the base came back 2.2e-9 m off before (L1 - L2)(L1 + L2)."""
    arm = scarapid.model("ngamsom")
    p = np.array([0.0, 2.7758744112146778e-09])
    np.testing.assert_allclose(arm.fk(arm.ik(p, 1)), p, atol=1e-15)


def test_huge_link_length_is_refused_not_infinite():
    with pytest.raises(scarapid.ParameterError, match="overflow|not finite"):
        scarapid.model("zhang", L1=4.170974746672203e153)


def test_subnormal_blend_time_is_refused():
    from scarapid.trajectory import Path

    with pytest.raises(scarapid.TrajectoryError, match="too short"):
        Path.make([0.0, 0.0], [0.5, 0.5], 0.5, t_b=1.1125369292536007e-308 * 0.5)


def test_vanishing_move_is_checked_without_dividing_by_zero():
    from scarapid.trajectory import Path

    path = Path.make([0.3, 0.2], [0.3 + 7e-193, 0.2 + 7e-193], 1.0, t_b=0.5)
    path.check(scarapid.model("zhang"))  # no warning (warnings are errors here), no exception
