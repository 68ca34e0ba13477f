"""Integrators: order of accuracy, tolerance, breakpoints, divergence, batches and threads."""

from __future__ import annotations

import threading

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import scarapid

X0 = np.array([0.4, 1.2, 2.0, -3.0])
TAU = np.array([0.5, -0.3])


@pytest.fixture(scope="module")
def arm():
    return scarapid.model("ngamsom")


def numpy_rhs(arm, tau):
    def f(t, x):
        return np.concatenate([x[2:], arm.forward_dynamics(x[:2], x[2:], tau)])

    return f


@pytest.mark.parametrize("method", ["rk4", "ab4"])
def test_fixed_step_fourth_order(arm, method):
    """Errors fall ~16x when the step halves (ratio within [14, 18])."""
    t = np.linspace(0, 1, 11)
    ref = arm.simulate(t, X0, tau=TAU, rtol=1e-13, atol=1e-14)
    errs = [
        np.abs(arm.simulate(t, X0, tau=TAU, method=method, dt=dt).x - ref.x).max() for dt in (5e-3, 2.5e-3, 1.25e-3)
    ]
    ratios = [errs[0] / errs[1], errs[1] / errs[2]]
    assert all(14 < r < 18 for r in ratios), ratios


def test_dopri5_meets_tolerance_against_dop853(arm):
    t = np.linspace(0, 2, 201)
    ref = solve_ivp(numpy_rhs(arm, TAU), (0, 2), X0, method="DOP853", rtol=1e-13, atol=1e-15, t_eval=t)
    errors = []
    for rtol in (1e-8, 1e-10, 1e-12):
        atol = 1e-2 * rtol
        res = arm.simulate(t, X0, tau=TAU, rtol=rtol, atol=atol)
        err = np.abs(res.x - ref.y.T)
        # The global error accumulates local errors of size ~tol over ~50-500 steps: measured 10.8x,
        # 13.3x and 17.3x the local tolerance at rtol 1e-8, 1e-10, 1e-12 (dense output grid included).
        assert np.max(err / (atol + rtol * np.abs(ref.y.T))) < 20
        errors.append(err.max())
    # and shrinks with the tolerance (tolerance proportionality)
    assert errors[0] > 30 * errors[1] and errors[1] > 30 * errors[2]


def test_dense_output_equals_stepping_to_each_output_time(arm):
    coarse = arm.simulate(np.array([0.0, 2.0]), X0, tau=TAU, rtol=1e-11, atol=1e-13)
    dense = arm.simulate(np.linspace(0, 2, 1001), X0, tau=TAU, rtol=1e-11, atol=1e-13)
    assert dense.stats["n_steps"] == coarse.stats["n_steps"]  # output times do not cut steps
    np.testing.assert_array_equal(dense.x[-1], coarse.x[-1])


def test_breakpoints_restart_the_adaptive_method(arm):
    """A torque switching at t = 0.7 s: restart there equals two chained reference runs."""
    u = np.array([[0.5, -0.3], [-2.0, 1.0]])
    t = np.linspace(0, 1.5, 151)
    res = arm.simulate(t, X0, tau=u, breakpoints=[0.7], rtol=1e-11, atol=1e-13)
    a = solve_ivp(numpy_rhs(arm, u[0]), (0, 0.7), X0, method="DOP853", rtol=1e-13, atol=1e-15)
    b = solve_ivp(numpy_rhs(arm, u[1]), (0.7, 1.5), a.y[:, -1], method="DOP853", rtol=1e-13, atol=1e-15)
    np.testing.assert_allclose(res.x[-1], b.y[:, -1], atol=1e-9)
    # without the breakpoint the jump is only seen by step rejection; it is still accurate, but costs steps
    mid = np.searchsorted(t, 0.7)
    np.testing.assert_allclose(res.x[mid], a.y[:, -1], atol=1e-9)


@pytest.mark.parametrize("method", ["rk4", "ab4"])
def test_breakpoints_restart_fixed_step_methods_exactly(arm, method):
    """With a switch on the step grid, one run equals two chained runs bit for bit."""
    u = np.array([[0.5, -0.3], [-2.0, 1.0]])
    whole = arm.simulate(np.linspace(0, 1.0, 101), X0, tau=u, breakpoints=[0.5], method=method, dt=1e-3)
    first = arm.simulate(np.linspace(0, 0.5, 51), X0, tau=u[0], method=method, dt=1e-3)
    second = arm.simulate(np.linspace(0.5, 1.0, 51), first.x[-1], tau=u[1], method=method, dt=1e-3)
    np.testing.assert_array_equal(whole.x[:51], first.x)
    np.testing.assert_array_equal(whole.x[50:], second.x)


def test_fixed_step_grid_rules(arm):
    with pytest.raises(scarapid.ParameterError, match="integer multiple of dt"):
        arm.simulate(np.linspace(0, 1, 11), X0, method="rk4", dt=0.03)
    with pytest.raises(scarapid.ParameterError, match="step grid"):
        arm.simulate(np.linspace(0, 1, 11), X0, tau=np.zeros((2, 2)), breakpoints=[0.5005], method="rk4", dt=1e-3)
    with pytest.raises(scarapid.ParameterError, match="needs a step dt"):
        arm.simulate(np.linspace(0, 1, 11), X0, method="ab4")


def test_divergence_is_reported_with_the_failing_step():
    arm = scarapid.model("zhang")
    with pytest.raises(scarapid.IntegrationError, match=r"diverged at step \d+ \(t = "):
        # a stiff damper (C/M ~ 1e4 1/s) is far beyond AB4's stability limit at 10 ms
        arm.with_params(C1=5e3, C2=5e3).simulate(np.linspace(0, 1, 101), X0, method="ab4", dt=1e-2)
    with pytest.raises(scarapid.IntegrationError, match="step limit"):
        arm.simulate(np.linspace(0, 1, 3), X0, max_steps=3)


def test_batch_equals_serial_bitwise(arm):
    rng = np.random.default_rng(3)
    x0 = np.tile(X0, (37, 1)) + rng.normal(0, 0.1, (37, 4))
    p = np.tile(arm.p, (37, 1)) * rng.uniform(0.8, 1.2, (37, 13))
    t = np.linspace(0, 1, 51)
    for method, kw in (("dopri5", {}), ("ab4", {"dt": 1e-3}), ("rk4", {"dt": 2e-2})):
        batch = scarapid.simulate_batch("ngamsom_rhs", t, x0, p, u=TAU, method=method, n_threads=2, **kw)
        one_thread = scarapid.simulate_batch("ngamsom_rhs", t, x0, p, u=TAU, method=method, n_threads=1, **kw)
        np.testing.assert_array_equal(batch.x, one_thread.x)
        for i in (0, 17, 36):
            serial = scarapid.simulate("ngamsom_rhs", t, x0[i], p[i], u=TAU, method=method, **kw)
            np.testing.assert_array_equal(batch.x[i], serial.x)


def test_batch_flags_failures_instead_of_returning_numbers():
    arm = scarapid.model("zhang")
    p = np.tile(arm.p, (3, 1))
    names = list(arm.param_names)
    p[1, names.index("C1")] = p[1, names.index("C2")] = 5e3
    t = np.linspace(0, 1, 101)
    res = scarapid.simulate_batch("zhang_rhs", t, X0, p, u=TAU, method="ab4", dt=1e-2, on_failure="flag")
    assert res.status.tolist() == [0, 1, 0]
    assert "diverged" in res.failures[1]
    assert np.all(np.isnan(res.x[1])) and np.all(np.isfinite(res.x[[0, 2]]))
    with pytest.raises(scarapid.IntegrationError, match="run 1 of 3"):
        scarapid.simulate_batch("zhang_rhs", t, X0, p, u=TAU, method="ab4", dt=1e-2)


def test_long_calls_release_the_gil(arm):
    """A pure-Python thread keeps running while the extension integrates a long batch.

    With the GIL held, the spinner could only run in the interpreter's switch
    window (5 ms) around the call; released, it runs through most of it.
    """
    import time

    t = np.linspace(0, 2, 3)
    counter = {"n": 0}
    stop = threading.Event()

    def spin():
        while not stop.is_set():
            counter["n"] += 1

    spinner = threading.Thread(target=spin)
    spinner.start()
    time.sleep(0.2)
    t0, n0 = time.perf_counter(), counter["n"]
    time.sleep(0.2)
    rate = (counter["n"] - n0) / (time.perf_counter() - t0)  # increments per second, spinning alone
    # the batch grows until one call is long against the switch interval (a fast machine needs more)
    for n in (1500, 6000, 24000):
        x0 = np.tile(X0, (n, 1))
        t0, n0 = time.perf_counter(), counter["n"]
        scarapid.simulate_batch("ngamsom_rhs", t, x0, arm.p[0], u=TAU, rtol=1e-12, atol=1e-14, n_threads=1)
        elapsed, during = time.perf_counter() - t0, counter["n"] - n0
        if elapsed > 0.1:
            break
    stop.set()
    spinner.join()
    assert elapsed > 0.1, "the call must be long against the 5 ms switch interval"
    assert during > 0.25 * rate * elapsed


def test_two_threads_give_the_serial_results(arm):
    t = np.linspace(0, 1, 21)
    want = scarapid.simulate("ngamsom_rhs", t, X0, arm, u=TAU).x
    got = [None, None]

    def run(i):
        got[i] = scarapid.simulate("ngamsom_rhs", t, X0, arm, u=TAU).x

    threads = [threading.Thread(target=run, args=(i,)) for i in range(2)]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    for g in got:
        np.testing.assert_array_equal(g, want)
