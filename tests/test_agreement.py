"""Compiled kernels equal the CasADi functions they were generated from.

At >= 1000 seeded random points per function: every entry within 1e-12
relative, or within 2e-13 of its output's scale (the largest entry of that
output at that point). The floor is there because the lane kernels compute
sin and cos with their own polynomials, within one ulp of the C library's
(tests/test_lanes.py), and entries that cancel amplify a one-ulp difference;
measured: at most 1.1e-13 of the scale over every function.
"""

from __future__ import annotations

import numpy as np
import pytest

import scarapid
from tests.samplers import sampler_for

N_POINTS = 1000
RTOL = 1e-12
SCALE_TOL = 2e-13


def all_functions():
    return sorted(scarapid.signatures())


def test_every_compiled_function_is_in_the_manifest_and_vice_versa():
    compiled = {name for name, *_ in scarapid._build.core.functions()}
    assert compiled == set(scarapid.signatures())


@pytest.mark.parametrize("name", all_functions())
def test_compiled_equals_casadi(name, derived, rng):
    sig = scarapid.signature(name)
    sampler = sampler_for(sig)
    assert sampler is not None, f"{name} has no sampler in tests/samplers.py"
    inputs = sampler(rng, sig, N_POINTS)
    outs = scarapid.evaluate(name, *inputs)
    f = derived[name].function.map(N_POINTS)
    ref = f(*[a.T for a in inputs])
    ref = ref if isinstance(ref, tuple) else (ref,)
    for j, (got, want) in enumerate(zip(outs, ref)):
        rows, cols = sig.outputs[j][1]
        want = np.asarray(want).reshape(rows, cols, N_POINTS, order="F")  # map stacks columns
        want = want.transpose(2, 1, 0).reshape(N_POINTS, rows * cols)  # -> column-major per point
        assert np.all(np.isfinite(want)), f"{name}: the sampler produced points outside the domain"
        scale = np.max(np.abs(want), axis=1, keepdims=True)
        err = np.abs(got - want) / np.maximum(RTOL * np.abs(want), SCALE_TOL * np.maximum(scale, 1e-300))
        assert np.max(err) <= 1.0, f"{name} output {sig.outputs[j][0]}: error {np.max(err):.3g} x the tolerance"
