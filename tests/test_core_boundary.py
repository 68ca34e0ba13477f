"""The compiled core's boundary: names, limits, out= aliasing, size checks, the shipped stub."""

from __future__ import annotations

import os
from importlib import resources

import numpy as np
import pytest

import scarapid
from scarapid import _core

Q = np.array([[0.3, 1.1], [0.2, -0.4], [1.0, 2.0]])


@pytest.fixture(scope="module")
def arm():
    return scarapid.model("zhang")


def test_methods_statistics_and_step_control_are_named():
    assert [m.name for m in _core.Method] == ["RK4", "AB4", "DOPRI5", "RODAS4"]
    assert {m.code for m in scarapid.METHODS.values()} == set(_core.Method)
    assert _core.STATS_FIELDS == ("status", "n_steps", "n_rejected", "n_feval", "n_jac", "fail_step", "fail_time")
    safety, lo, hi = _core.STEP_CONTROL["dopri5"]
    assert (safety, lo, hi) == (0.9, 0.2, 10.0)
    assert _core.STEP_CONTROL["rodas4"] == (0.9, 0.2, 6.0)


@pytest.mark.skipif("san.so" in os.environ.get("LD_PRELOAD", ""), reason="sanitizer builds cannot run stubgen")
def test_typed_stub_and_py_typed_ship_with_the_package():
    pkg = resources.files("scarapid")
    assert pkg.joinpath("py.typed").is_file()
    stub = pkg.joinpath("_core.pyi").read_text()
    for name in ("class Method(enum.Enum)", "def evaluate(", "def simulate(", "def zgrid_surface(", "class Bound"):
        assert name in stub
    assert "n_threads: int" in stub  # every binding has named arguments


def test_out_buffers_that_alias_are_refused(arm):
    big = np.empty((3, 8))
    with pytest.raises(scarapid.ParameterError, match="C-contiguous"):
        scarapid.evaluate("zhang_mass_matrix", Q, arm.p, out=[big[:, :4]])
    flat = np.empty(40)
    q = flat[:6].reshape(3, 2)
    q[:] = Q
    with pytest.raises(scarapid.ParameterError, match=r"out\[0\] shares memory with input q"):
        scarapid.evaluate("zhang_mass_matrix", q, arm.p, out=[flat[4:16].reshape(3, 4)])
    with pytest.raises(scarapid.ParameterError, match=r"out\[1\] shares memory with out\[0\]"):
        scarapid.evaluate("zhang_energy", Q, Q, arm.p, out=[flat[10:13].reshape(3, 1), flat[12:15].reshape(3, 1)])
    # adjacent, non-overlapping buffers are fine and give the allocated result
    o1, o2 = flat[20:23].reshape(3, 1), flat[23:26].reshape(3, 1)
    res = scarapid.evaluate("zhang_energy", Q, Q, arm.p, out=[o1, o2])
    assert res[0] is o1 and res[1] is o2
    want = scarapid.evaluate("zhang_energy", Q, Q, arm.p)
    np.testing.assert_array_equal(o1, want[0])
    np.testing.assert_array_equal(o2, want[1])


def test_the_same_buffer_twice_is_refused(arm):
    buf = np.empty((3, 1))
    with pytest.raises(scarapid.ParameterError, match=r"out\[1\] shares memory with out\[0\]"):
        scarapid.evaluate("zhang_energy", Q, Q, arm.p, out=[buf, buf])


@pytest.mark.parametrize("bad", [0, -5, 2**40, 1.5, "2", True])
def test_n_threads_is_validated_everywhere(arm, bad):
    from scarapid.ngamsom import design as D

    with pytest.raises(scarapid.ParameterError, match="n_threads"):
        scarapid.evaluate("zhang_mass_matrix", Q, arm.p, n_threads=bad)
    with pytest.raises(scarapid.ParameterError, match="n_threads"):
        D.zgrid([1.0, 2.0], [1.0, 2.0], n_threads=bad)


@pytest.mark.parametrize("chunk", [-1, 0, 0.5, None])
def test_zgrid_chunk_is_range_checked(chunk):
    from scarapid.ngamsom import design as D

    with pytest.raises(scarapid.ParameterError, match="chunk"):
        D.zgrid([1.0, 2.0], [1.0, 2.0], chunk=chunk)


@pytest.mark.parametrize("method", ["rk4", "ab4"])
def test_fixed_step_runs_beyond_max_steps_are_refused_before_they_start(arm, method):
    import time

    t0 = time.perf_counter()
    with pytest.raises(scarapid.ParameterError, match=r"1000000000 steps .* exceed max_steps = 10000000"):
        arm.simulate([0, 1], [0.3, 1.1, 0, 0], method=method, dt=1e-9)
    with pytest.raises(scarapid.ParameterError, match=r"steps .* exceed max_steps = 99"):
        arm.simulate([0, 1], [0.3, 1.1, 0, 0], method=method, dt=1e-2, max_steps=99)
    assert time.perf_counter() - t0 < 1.0
    ok = arm.simulate([0, 1], [0.3, 1.1, 0, 0], method=method, dt=1e-2, max_steps=100)
    assert ok.stats["n_steps"] == 100


def test_outputs_that_would_not_fit_are_refused_up_front(arm):
    with pytest.raises(scarapid.ParameterError, match=r"GiB.*physical memory"):
        scarapid.simulate_batch("zhang_rhs", np.linspace(0, 1, 100_001), [0.3, 1.1, 0, 0], np.tile(arm.p, (50_000, 1)),
                                u=[0, 0], method="rk4", dt=1e-5)
