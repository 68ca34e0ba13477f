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
    # README: "model = "ngamsom" has no such rule and keeps the paper's value of every parameter you do not
    # give, except I_p = 0.005 m^2 * m_p"
    paper, moved = scarapid.model("ngamsom"), scarapid.model("ngamsom", L1=0.5, m1=12.0, m_p=2.0)
    assert {k: moved.params[k] for k in ("Lc1", "I1", "Lc2", "I2")} == {k: paper.params[k] for k in
                                                                         ("Lc1", "I1", "Lc2", "I2")}
    assert moved.params["I_p"] == pytest.approx(0.005 * 2.0, rel=1e-15)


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


def test_arm_parameters_are_read_only(arm):
    with pytest.raises(ValueError, match="read-only"):
        arm.p *= -1
    with pytest.raises(TypeError):
        arm.params["m1"] = -1.0
    assert arm.params["m1"] == 10.0 and arm.p[0, 4] == 10.0


def test_with_params_follows_the_derived_defaults_of_model(arm):
    changed = arm.with_params(m1=20)
    fresh = scarapid.model("zhang", m1=20)
    assert dict(changed.params) == dict(fresh.params)
    assert changed.params["I1"] == pytest.approx(20 * 0.3**2 / 12, rel=1e-15)  # the rod rule, not the old 0.075
    explicit = scarapid.model("zhang", I1=0.2).with_params(m1=20)
    assert explicit.params["I1"] == 0.2  # a value given explicitly stays


def test_raw_parameter_mappings_are_checked_like_model(arm):
    t = np.linspace(0, 0.1, 3)
    bad = {**arm.params, "m1": -10.0, "I1": -0.5}
    with pytest.raises(ParameterError, match=r"m1 .* must be > 0 kg"):
        scarapid.simulate("zhang_rhs", t, [0.5, 1.0, 0, 0], bad, u=[0, 0])
    rows = np.tile(arm.p, (3, 1))
    rows[2, 6] = -0.5  # I1
    with pytest.raises(ParameterError, match=r"^I1 \(.*\) must be > 0 kg\*m\^2, got -0.5 \(row 2 of params\)$"):
        scarapid.simulate_batch("zhang_rhs", t, [0.5, 1.0, 0, 0], rows, u=[0, 0])


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"n_threads": 0}, "n_threads must be > 0"),
        ({"n_threads": -5}, "n_threads must be > 0"),
        ({"n_threads": 2**40}, "n_threads must be <= 1024"),
        ({"n_threads": 1.5}, "n_threads must be a positive integer"),
        ({"max_steps": 0.5}, "max_steps must be a positive integer"),
        ({"method": "rk4", "dt": 1e-9}, r"1000000000 steps .* exceed max_steps = 10000000"),
    ],
)
def test_scalar_simulation_options_name_the_argument(arm, kwargs, match):
    t = np.linspace(0, 1, 11)
    with pytest.raises(ParameterError, match=match):
        scarapid.simulate_batch("zhang_rhs", t, [0.5, 1.0, 0, 0], arm, u=[0, 0], **kwargs)


def test_sim_options_object_and_keywords_are_exclusive(arm):
    t = np.linspace(0, 0.1, 11)
    opts = scarapid.SimOptions(method="rk4", dt=0.01)
    a = arm.simulate(t, [0.5, 1.0, 0, 0], options=opts)
    b = arm.simulate(t, [0.5, 1.0, 0, 0], method="rk4", dt=0.01)
    np.testing.assert_array_equal(a.x, b.x)
    with pytest.raises(ParameterError, match="not both"):
        arm.simulate(t, [0.5, 1.0, 0, 0], options=opts, method="rk4")
    assert set(scarapid.METHODS) == {"rk4", "ab4", "dopri5", "rodas4"}
