"""The compiled closed-loop kernels agree with the CasADi functions they were generated from."""

import numpy as np
import pytest

from scarapid.kernels import evaluate, signature

ca = pytest.importorskip("casadi")

NAMES = (
    "zhang_reference",
    "zhang_closed_loop_rhs",
    "zhang_closed_loop_x3_rhs",
    "zhang_tracking_error",
    "zhang_closed_loop_jac",
    "zhang_coupling_torque",
)


@pytest.fixture(scope="module")
def derived():
    from codegen.derive import derive
    from codegen.models import zhang

    return derive(zhang.MODEL)


@pytest.mark.parametrize("name", NAMES)
def test_compiled_matches_casadi(derived, name):
    from scarapid.zhang import config

    f = derived[name].function
    sig = signature(name)
    assert tuple(derived[name].params) == sig.params
    base = config.build(config.load())[0].p()
    rng = np.random.default_rng(7)
    n = 200
    args = []
    for argname, shape in sig.inputs:
        size = shape[0] * shape[1]
        if argname == "p":  # physical parameters near the preset, path unchanged
            a = np.repeat(base.reshape(1, -1), n, axis=0)
            a[:, :13] *= rng.uniform(0.8, 1.2, (n, 13))
        elif argname == "t":
            a = rng.uniform(-0.1, 1.1, (n, 1))
        else:
            a = rng.uniform(-2, 2, (n, size))
        args.append(np.ascontiguousarray(a))
    args[-1][:, 8] = np.abs(args[-1][:, 8])  # m_p >= 0
    got = evaluate(name, *args)
    for i in range(n):
        want = f(*[a[i] for a in args])
        want = [want] if f.n_out() == 1 else want
        for j, w in enumerate(want):
            w = np.asarray(w).reshape(-1, order="F")
            np.testing.assert_allclose(got[j][i], w, rtol=1e-12, atol=1e-12 * max(1.0, np.max(np.abs(w))))
