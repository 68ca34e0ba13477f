"""SIMD lanes and lockstep batches equal the scalar path bit for bit.

Every kernel is one C++ template instantiated for double and for 2, 4 and 8
SIMD lanes (tests/test_agreement.py compares it with CasADi). Here every
instruction set this CPU runs must give the scalar result exactly, for every
generated function, over batch sizes that leave lane remainders; and
lockstep simulations (runs in lanes, refilled as they finish) must equal the
serial runs for every method.
"""

from __future__ import annotations

import numpy as np
import pytest

import scarapid
from scarapid import _core
from tests.samplers import sampler_for

ISAS = _core.isas()
SIZES = (1, 2, 3, 7, 8, 9, 17, 61)


@pytest.fixture
def isa():
    before = _core.isa()
    yield
    _core.set_isa(before)


def test_cpu_dispatch_lists_the_scalar_table_first_and_picks_the_widest():
    assert ISAS[0] == "scalar" and len(ISAS) >= 2  # a build may hold a subset of the SIMD tables
    assert _core.isa() == ISAS[-1]
    with pytest.raises(scarapid.ParameterError, match="isa must be one this CPU supports"):
        _core.set_isa("avx1024")


def test_sin_and_cos_within_one_ulp_of_the_c_library(isa):
    """The lane kernels' own sin/cos (exact reduction, musl's polynomials) against libm."""
    rng = np.random.default_rng(5)
    q = np.concatenate([rng.uniform(-1e5, 1e5, 20000), rng.uniform(-4, 4, 20000), [0.0, np.pi, -np.pi / 2, 1e300]])
    p = scarapid.model("ngamsom").p
    for name in ISAS:
        _core.set_isa(name)
        pos = scarapid.evaluate("ngamsom_fk", np.stack([np.zeros_like(q), q], axis=1), p)[0]
        # fk of (0, q2) with L1, L2: x = L1 + L2 cos q2, y = L2 sin q2
        L1, L2 = p[0, 0], p[0, 1]
        # one ulp of sin/cos, plus the rounding of L1 + L2 cos q2 and of the division by L2
        np.testing.assert_allclose((pos[:, 0] - L1) / L2, np.cos(q), rtol=0, atol=4 * 2.3e-16)
        np.testing.assert_allclose(pos[:, 1] / L2, np.sin(q), rtol=0, atol=2 * 2.3e-16)


@pytest.mark.parametrize("name", sorted(scarapid.signatures()))
def test_every_instruction_set_equals_the_scalar_path(name, isa):
    sig = scarapid.signature(name)
    rng = np.random.default_rng(abs(hash(name)) % 2**32)
    inputs = sampler_for(sig)(rng, sig, max(SIZES))
    _core.set_isa("scalar")
    want = scarapid.evaluate(name, *inputs)
    for isa_name in ISAS[1:]:
        _core.set_isa(isa_name)
        for n in SIZES:
            got = scarapid.evaluate(name, *[a[:n] for a in inputs])
            for g, w in zip(got, want):
                np.testing.assert_array_equal(g, w[:n], err_msg=f"{name} on {isa_name}, n = {n}")


def _batch(arm, B, rng):
    x0 = np.array([0.4, 1.2, 2.0, -3.0]) + rng.normal(0, 0.3, (B, 4))
    p = np.tile(arm.p, (B, 1)) * rng.uniform(0.8, 1.2, (B, 13))
    u = rng.uniform(-3, 3, (B, 3, 2))  # per-run torques on three segments
    return x0, p, u


@pytest.mark.parametrize(
    "method,kw",
    [("rk4", {"dt": 1e-3}), ("ab4", {"dt": 1e-3}), ("dopri5", {"rtol": 1e-9, "atol": 1e-11}),
     ("rodas4", {"rtol": 1e-7, "atol": 1e-9})],
)
def test_lockstep_batches_equal_serial_runs_bitwise(method, kw, isa):
    """Random runs, a batch size that leaves a lane remainder, per-run inputs and breakpoints."""
    arm = scarapid.model("ngamsom")
    rng = np.random.default_rng(17)
    B = 13
    x0, p, u = _batch(arm, B, rng)
    t = np.linspace(0, 0.6, 31)
    serial = [
        scarapid.simulate("ngamsom_rhs", t, x0[i], p[i], u=u[i], breakpoints=[0.2, 0.4], method=method, **kw)
        for i in range(B)
    ]
    for isa_name in ISAS:
        _core.set_isa(isa_name)
        for n_threads in (1, 2):
            batch = scarapid.simulate_batch(
                "ngamsom_rhs", t, x0, p, u=u, breakpoints=[0.2, 0.4], method=method, n_threads=n_threads, **kw
            )
            for i in range(B):
                np.testing.assert_array_equal(batch.x[i], serial[i].x, err_msg=f"run {i}, {isa_name}")
                assert int(batch.stats[i, 1]) == serial[i].stats["n_steps"]


def test_a_failing_lane_leaves_its_neighbours_alone(isa):
    """One run diverges (AB4 beyond its stability limit); the lanes beside it are unaffected."""
    arm = scarapid.model("zhang")
    p = np.tile(arm.p, (9, 1))
    names = list(arm.param_names)
    p[4, names.index("C1")] = p[4, names.index("C2")] = 5e3
    t = np.linspace(0, 1, 101)
    x0 = [0.4, 1.2, 2.0, -3.0]
    res = scarapid.simulate_batch("zhang_rhs", t, x0, p, u=[0.5, -0.3], method="ab4", dt=1e-2, on_failure="flag")
    assert res.status.tolist() == [0, 0, 0, 0, 1, 0, 0, 0, 0]
    alone = scarapid.simulate("zhang_rhs", t, x0, p[0], u=[0.5, -0.3], method="ab4", dt=1e-2)
    for i in (0, 3, 5, 8):
        np.testing.assert_array_equal(res.x[i], alone.x)


def test_the_stiff_companion_gives_the_generated_jacobian():
    """f and df/dx of <rhs>_stiff against <rhs> and the generated <rhs>_jac_x; df/dt against differences."""
    from tests.samplers import scenario_sampler

    name = "ngamsom_sinusoid_pid_rhs"
    sig = scarapid.signature(name)
    rng = np.random.default_rng(3)
    t, x, u, p = scenario_sampler(rng, sig, 50)
    f = scarapid.evaluate(name, t, x, u, p)[0]
    jx = scarapid.evaluate(name + "_jac_x", t, x, u, p)[0]
    out = [np.empty((50, 6)), np.empty((50, 36)), np.empty((50, 6))]
    scarapid.kernels.core.evaluate(name + "_stiff", (t, x, u, p), ("t", "x", "u", "p"), ("f", "f_x", "f_t"), out, 1)
    np.testing.assert_array_equal(out[0], f)  # the same expression graph: the same bits
    np.testing.assert_allclose(out[1], jx, rtol=1e-12, atol=1e-12 * np.max(np.abs(jx)))
    h = 1e-6
    fd = (scarapid.evaluate(name, t + h, x, u, p)[0] - scarapid.evaluate(name, t - h, x, u, p)[0]) / (2 * h)
    np.testing.assert_allclose(out[2], fd, rtol=1e-6, atol=1e-6 * np.max(np.abs(fd)))
