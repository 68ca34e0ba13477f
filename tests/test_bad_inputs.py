"""The bad-input table: every public entry point against every kind of odd input.

Each case transforms a valid argument; the outcome is either the right
exception or a result equal to the one for the clean float64 argument. The
table in tests/README.md is rendered from CASES and checked here, so the
documentation cannot drift from what is tested.
"""

from __future__ import annotations

from functools import partial
from pathlib import Path

import numpy as np
import pytest

import scarapid

OK, PE = "correct result", "ParameterError"
FINITE_OR_PE = "finite result, or ScarapidError naming the overflow, singularity or reach"


def _ro(a):
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


#: (label, transform of a valid (2,) argument, expected outcome)
CASES = [
    ("float64 (2,)", lambda a: np.asarray(a, float), OK),
    ("batch (5, 2), C order", lambda a: np.tile(a, (5, 1)), OK),
    ("batch (5, 2), Fortran order", lambda a: np.asfortranarray(np.tile(a, (5, 1))), OK),
    ("strided view [:, ::2] of (5, 4)", lambda a: np.repeat(np.tile(a, (5, 1)), 2, axis=1)[:, ::2], OK),
    ("read-only array", _ro, OK),
    ("float32", lambda a: np.asarray(a, np.float32), OK),
    ("int64 (integer values)", lambda a: np.round(np.asarray(a)).astype(np.int64), OK),
    ("Python list", lambda a: list(map(float, a)), OK),
    ("subnormal 1e-310 added", lambda a: np.asarray(a) + 1e-310, OK),
    ("huge (1e300, -1e300)", lambda a: np.array([1e300, -1e300]), FINITE_OR_PE),
    ("empty (0, 2)", lambda a: np.zeros((0, 2)), PE),
    ("empty (0,)", lambda a: np.zeros(0), PE),
    ("0-d array", lambda a: np.float64(a[0]), PE),
    ("3-d array (1, 1, 2)", lambda a: np.asarray(a).reshape(1, 1, 2), PE),
    ("wrong width (3,)", lambda a: np.append(a, 0.0), PE),
    ("complex128", lambda a: np.asarray(a, complex), PE),
    ("object dtype", lambda a: np.asarray(a, object), PE),
    ("bool dtype", lambda a: np.array([True, False]), PE),
    ("string", lambda a: "0.1 0.2", PE),
    ("NaN entry", lambda a: np.array([a[0], np.nan]), PE),
    ("inf entry", lambda a: np.array([np.inf, a[1]]), PE),
    ("mismatched batch lengths (3, 2) vs (2, 2)", None, PE),
]

Q = np.array([0.3, 1.4])  # regular for both models
POS = np.array([0.35, 0.25])  # reachable for both models


QD = np.array([0.5, -0.4])
T_SIM = np.linspace(0, 0.1, 3)


def _method_call(f, extra, a, n):
    return f(a, *([np.tile(QD, (n, 1))] * extra))


def _evaluate_call(p, a, n):
    return scarapid.evaluate("zhang_bias", a, np.tile(QD, (n, 1)), p)


def _simulate_call(arm, a, n):
    return scarapid.simulate("ngamsom_rhs", T_SIM, [0.1, 0.2, 0, 0], arm, u=a).x


def _simulate_batch_call(arm, a, n):
    return scarapid.simulate_batch("ngamsom_rhs", T_SIM, [0.1, 0.2, 0, 0], arm.p[0], u=a, n_threads=1).x


def _scenario_key_call(how, key, a, n):
    """A pair-valued scenario key set to ``a`` through the loader, with_ or run_batch; returns what it feeds."""
    if how == "load_scenario":
        return scarapid.load_scenario("ngamsom-case1", {key: a}).plan.x0
    if how == "with_":
        return scarapid.load_scenario("zhang").with_({key: a}).plan.p
    short = scarapid.load_scenario("ngamsom-case2", {"simulation.t_end": 0.01, "simulation.output_dt": 0.001})
    res = scarapid.run_batch(short, [{key: a}])
    if res.failures:  # a flagged run is the batch's way of refusing
        raise scarapid.IntegrationError(res.failures[0])
    return res.results[0].x


def _arm_calls():
    """(entry point, call(first_arg, batch length of the others), valid first argument)."""
    calls = []
    for model in ("zhang", "ngamsom"):
        arm = scarapid.model(model)
        for meth, extra in (
            ("mass_matrix", 0), ("gravity", 0), ("fk", 0), ("jacobian", 0),
            ("coriolis_matrix", 1), ("bias", 1), ("energy", 1), ("fk_vel", 1), ("ik_vel", 1),
            ("forward_dynamics", 2), ("inverse_dynamics", 2), ("fk_acc", 2), ("ik_acc", 2),
        ):
            calls.append((f"{model}.{meth}", partial(_method_call, getattr(arm, meth), extra), Q))
        calls.append((f"{model}.ik", partial(_method_call, arm.ik, 0), POS))
    zhang, ngamsom = scarapid.model("zhang"), scarapid.model("ngamsom")
    calls.append(("zhang.jv", partial(_method_call, zhang.jv, 0), Q))
    calls.append(("scarapid.evaluate", partial(_evaluate_call, zhang.p), Q))
    calls.append(("scarapid.simulate (u)", partial(_simulate_call, ngamsom), Q))
    calls.append(("scarapid.simulate_batch (u)", partial(_simulate_batch_call, ngamsom), Q))
    calls.append(("scarapid.load_scenario [initial] q_rad", partial(_scenario_key_call, "load_scenario",
                                                                    "initial.q_rad"), Q))
    calls.append(("Scenario.with_ [reference] start_m", partial(_scenario_key_call, "with_", "reference.start_m"),
                  np.array([0.48, 0.254])))
    batch_key = partial(_scenario_key_call, "run_batch", "initial.integral_rad_s")
    calls.append(("scarapid.run_batch [initial] integral_rad_s", batch_key, QD * 1e-3))
    return calls


CALLS = _arm_calls()


def _batch_len(value):
    arr = np.asarray(value) if not isinstance(value, str) else np.zeros(0)
    return arr.shape[0] if arr.ndim == 2 else 1


@pytest.mark.parametrize("label,transform,expected", CASES, ids=[c[0] for c in CASES])
@pytest.mark.parametrize("entry,call,valid", CALLS, ids=[c[0] for c in CALLS])
def test_bad_input(entry, call, valid, label, transform, expected):
    key = "]" in entry  # a scenario key: one value per joint, never a batch
    if transform is None:  # mismatched batches need a second batched argument
        if key or entry.endswith(("mass_matrix", "gravity", ".fk", "jacobian", ".ik", "jv", "(u)")):
            pytest.skip("single-argument entry point")
        with pytest.raises(scarapid.ParameterError, match="batch lengths differ"):
            call(np.tile(valid, (3, 1)), 2)
        return
    value = transform(valid)
    if key and np.ndim(value) == 2 and np.shape(value)[0] == 5:
        pytest.skip("a scenario key holds one value per joint, not a batch")
    if key and label.startswith("int64"):
        pytest.skip("integer-valued angles or positions of the same pair are a different scenario")
    if entry.endswith("(u)") and np.ndim(value) == 2 and np.shape(value)[0] == 5:
        pytest.skip("u takes one row per segment, not a batch of points")
    if entry == "scarapid.simulate_batch (u)" and np.ndim(value) == 3:
        pytest.skip("(n, n_segments, nu) is simulate_batch's batched u")
    if entry.endswith(".ik") and label.startswith("int64"):
        pytest.skip("no integer position lies inside the workspace (reach < 1 m)")
    before = None if isinstance(value, str) else np.array(value, dtype=object, copy=True)
    if expected == PE:
        with pytest.raises(scarapid.ParameterError):
            call(value, _batch_len(value))
        return
    try:
        got = call(value, _batch_len(value))
    except scarapid.ScarapidError as exc:
        msg = str(exc)
        assert expected == FINITE_OR_PE, f"{entry} refused {label}: {exc}"
        assert any(w in msg for w in ("not finite", "singular", "beyond reach", "diverged", "underflow")), msg
        return
    for g in got if isinstance(got, tuple) else (got,):
        assert np.all(np.isfinite(g))
    if expected == OK:
        clean = np.array(value, dtype=float)
        want = call(np.ascontiguousarray(clean), _batch_len(clean))
        for g, w in zip(got if isinstance(got, tuple) else (got,), want if isinstance(want, tuple) else (want,)):
            np.testing.assert_array_equal(g, w)
    if before is not None:  # the caller's array is never modified
        np.testing.assert_array_equal(np.array(value, dtype=object), before)


def render_table() -> str:
    rows = ["| input | outcome |", "|---|---|"] + [f"| {label} | {expected} |" for label, _, expected in CASES]
    entries = ", ".join(f"`{c[0]}`" for c in CALLS)
    return "\n".join(rows) + f"\n\nEntry points walked ({len(CALLS)}): {entries}.\n"


def test_table_in_tests_readme_is_current():
    text = (Path(__file__).parent / "README.md").read_text()
    start = text.index("<!-- bad-input-table -->") + len("<!-- bad-input-table -->\n")
    end = text.index("<!-- /bad-input-table -->")
    hint = "regenerate with: python -c 'from tests.test_bad_inputs import render_table; print(render_table())'"
    assert text[start:end] == render_table(), hint
