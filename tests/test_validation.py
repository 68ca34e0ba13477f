"""Bad input gets a clear exception and changes nothing; odd-but-valid input gets a correct result."""

from __future__ import annotations

import numpy as np
import pytest

import scarapid
from scarapid import ParameterError


@pytest.fixture(scope="module")
def arm():
    return scarapid.model("zhang")


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"L1": 0.0}, r"L1 .* must be > 0 m"),
        ({"L2": -0.1}, r"L2 .* must be > 0 m"),
        ({"m1": 0.0}, r"m1 .* must be > 0 kg"),
        ({"m2": -1.0}, r"m2 .* must be > 0 kg"),
        ({"I1": 0.0}, r"I1 .* must be > 0"),
        ({"I2": -0.01}, r"I2 .* must be > 0"),
        ({"m_p": -0.5}, r"m_p .* must be >= 0 kg"),
        ({"I_p": -1e-3}, r"I_p .* must be >= 0"),
        ({"C1": -0.1}, r"C1 .* must be >= 0"),
        ({"g_plane": -9.81}, r"g_plane .* must be >= 0"),
        ({"Lc1": 0.31}, r"centre of mass outside link 1"),
        ({"L1": float("nan")}, r"L1 must be finite"),
        ({"m2": float("inf")}, r"m2 must be finite"),
        ({"mass1": 1.0}, r"unknown parameter\(s\) \['mass1'\]"),
        ({"m1": "10"}, r"m1 must be a real number"),
        ({"m1": True}, r"m1 must be a real number"),
    ],
)
def test_bad_parameters(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        scarapid.model("zhang", **kwargs)


def test_zero_payload_damping_and_gravity_are_valid():
    arm = scarapid.model("ngamsom", m_p=0.0, C1=0.0, C2=0.0, g_plane=0.0)
    assert arm.params["I_p"] == 0.0
    loaded = scarapid.model("ngamsom", m_p=2.0)
    assert loaded.params["I_p"] == pytest.approx(0.01)  # c_p = 0.005 m^2


def test_unknown_model_and_convention():
    with pytest.raises(ParameterError, match="unknown model"):
        scarapid.model("puma")
    with pytest.raises(ParameterError, match="conventions"):
        scarapid.model("zhang", convention="exact")


def test_uniform_rod_rules_follow_overrides():
    arm = scarapid.model("zhang", L1=0.4, m1=12.0)
    assert arm.params["Lc1"] == pytest.approx(0.2)
    assert arm.params["I1"] == pytest.approx(12.0 * 0.16 / 12)
    assert scarapid.model("zhang", convention="paper", m2=6.0).params["I2"] == pytest.approx(6.0 * 0.0625 / 3)


@pytest.mark.parametrize(
    ("q", "match"),
    [
        ([0.1, float("nan")], "must be finite"),
        ([0.1, float("inf")], "must be finite"),
        ([0.1, 0.2, 0.3], r"shape \(2,\) or \(n, 2\)"),
        (np.zeros((3, 3)), r"shape \(2,\) or \(n, 2\)"),
        (np.zeros((0, 2)), r"n >= 1"),
        (np.zeros((2, 2, 2)), r"shape"),
        (np.float64(1.0), r"shape"),
        (np.array([1 + 1j, 0]), "real numbers"),
        (np.array([0.1, 0.2], dtype=object), "real numbers"),
        (np.array([True, False]), "real numbers"),
        ("ab", "real numbers"),
    ],
)
def test_bad_arrays(arm, q, match):
    with pytest.raises(ParameterError, match=match):
        arm.mass_matrix(q)


def test_mismatched_batches(arm):
    with pytest.raises(ParameterError, match="batch lengths differ"):
        arm.bias(np.zeros((3, 2)), np.zeros((2, 2)))


def test_strided_fortran_and_integer_inputs_give_correct_results(arm, rng):
    q = rng.uniform(-1, 1, (10, 4))
    view = q[:, ::2]  # non-contiguous
    want = arm.mass_matrix(np.ascontiguousarray(view))
    np.testing.assert_array_equal(arm.mass_matrix(view), want)
    np.testing.assert_array_equal(arm.mass_matrix(np.asfortranarray(view)), want)
    np.testing.assert_array_equal(
        arm.mass_matrix(view.astype(np.float32)), arm.mass_matrix(view.astype(np.float32).astype(float))
    )
    np.testing.assert_array_equal(arm.mass_matrix(np.array([0, 1])), arm.mass_matrix([0.0, 1.0]))
    ro = np.ascontiguousarray(view)
    ro.setflags(write=False)
    np.testing.assert_array_equal(arm.mass_matrix(ro), want)
    np.testing.assert_array_equal(view, q[:, ::2])  # inputs untouched


def test_bad_simulation_options(arm):
    t = np.linspace(0, 1, 11)
    x0 = [0.5, 1.0, 0.0, 0.0]
    for kw, match in (
        ({"method": "euler"}, "method must be one of"),
        ({"method": "rk4", "dt": 0.0}, "dt must be > 0"),
        ({"method": "rk4", "dt": -1e-3}, "dt must be > 0"),
        ({"rtol": 0.0}, "rtol must be > 0"),
        ({"atol": -1.0}, "atol must be > 0"),
        ({"dt": 1e-3}, "dt applies to fixed-step"),
        ({"breakpoints": [2.0]}, "breakpoints must"),
        ({"max_steps": 0}, "max_steps must be > 0"),
    ):
        with pytest.raises(ParameterError, match=match):
            arm.simulate(t, x0, **kw)
    with pytest.raises(ParameterError, match="strictly increasing"):
        arm.simulate([0.0, 0.5, 0.5, 1.0], x0)
    with pytest.raises(ParameterError, match="x0"):
        arm.simulate(t, [0.5, 1.0, 0.0])
    with pytest.raises(ParameterError, match="missing parameter"):
        scarapid.simulate("zhang_rhs", t, x0, {"L1": 0.3}, u=[0, 0])
    with pytest.raises(ParameterError, match="unknown parameter"):
        scarapid.simulate("zhang_rhs", t, x0, {**arm.params, "L3": 1.0}, u=[0, 0])
    with pytest.raises(ParameterError, match="no generated function"):
        scarapid.simulate("zhang_nope", t, x0, arm)
    with pytest.raises(ParameterError, match="u must have shape"):
        arm.simulate(t, x0, tau=[1.0, 2.0, 3.0])


def test_ik_branch_validation(arm):
    for bad in (0, 2, True, 0.5):
        with pytest.raises(ParameterError, match="branch"):
            arm.ik([0.4, 0.1], branch=bad)


def test_results_are_never_silent_nan(arm, rng):
    q = rng.uniform(-np.pi, np.pi, (1000, 2))
    for out in (arm.mass_matrix(q), arm.fk(q), arm.bias(q, q)):
        assert np.all(np.isfinite(out))
