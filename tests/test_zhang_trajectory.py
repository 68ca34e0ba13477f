"""Trajectory (SPEC §4, corrected Eq. 33-35): generated reference vs SPEC's per-axis formulas."""

import numpy as np
import pytest

import scarapid
from scarapid.errors import TrajectoryError
from scarapid.trajectory import Path
from scarapid.zhang import config


@pytest.fixture(scope="module")
def setup():
    return config.scenario(config.load())


def reference(sc, t):
    """The generated reference, with the old key names (beta_d for q_d in absolute angles)."""
    r = sc.reference_at(t)
    return {**r, "beta_d": r["q_d"], "beta_d_dot": r["q_d_dot"], "beta_d_ddot": r["q_d_ddot"]}


def spec_axis(t, xo, xf, tf, tb):
    """SPEC §4 typed independently, per axis (three pieces, s = sign(x_f - x_o))."""
    D = abs(xf - xo)
    s = np.sign(xf - xo)
    v = D / (tf - tb)
    a = v / tb
    if t < tb:
        return xo + s * 0.5 * a * t**2
    if t < tf - tb:
        return (xo + xf - s * v * tf) / 2 + s * v * t
    return xf - s * 0.5 * a * (tf - t) ** 2


def test_generated_path_matches_spec_formulas(setup):
    p = setup
    path = setup.reference.path()
    t = np.concatenate([np.linspace(0, path.t_f, 997), path.breakpoints])
    ref = reference(p, t)
    for ax in range(2):
        want = [spec_axis(ti, path.start[ax], path.end[ax], path.t_f, path.t_b) for ti in t]
        np.testing.assert_allclose(ref["P"][:, ax], want, rtol=0, atol=1e-14)
    np.testing.assert_allclose(path.evaluate(t)[0], ref["P"], rtol=0, atol=1e-14)


def test_continuity_at_both_joins_and_exact_endpoints(setup):
    p, path = setup, setup.reference.path()
    eps = 1e-9
    for tj in path.breakpoints:
        a, b = reference(p, [tj - eps]), reference(p, [tj + eps])
        mid = reference(p, [tj])
        # position: the change over 2 eps is the velocity times 2 eps (no jump); velocity: change O(a eps)
        assert np.max(np.abs(b["P"] - a["P"] - 2 * eps * mid["P_dot"])) < 1e-14
        assert np.max(np.abs(a["P_dot"] - b["P_dot"])) < 1e-8
        assert np.max(np.abs(a["P_ddot"] - b["P_ddot"])) > 0.1  # the acceleration does jump (blend corner)
    r0, rf = reference(p, [0.0]), reference(p, [path.t_f])
    np.testing.assert_array_equal(r0["P"][0], path.start)
    np.testing.assert_allclose(rf["P"][0], path.end, rtol=0, atol=1e-16)
    assert np.all(r0["P_dot"] == 0) and np.all(rf["P_dot"] == 0)
    # a stationary axis (y here) stays put
    t = np.linspace(0, path.t_f, 101)
    assert np.all(reference(p, t)["P"][:, 1] == path.start[1])


def test_desired_joint_motion_is_ik_and_its_derivatives(setup):
    p, arm = setup, setup.arm
    t = np.linspace(0.01, 0.99, 40)
    t = t[np.min(np.abs(t[:, None] - np.array(setup.reference.path().breakpoints)[None, :]), axis=1) > 1e-3]
    ref = reference(p, t)
    np.testing.assert_allclose(ref["beta_d"], arm.ik(ref["P"]), rtol=0, atol=1e-13)
    np.testing.assert_allclose(arm.fk(ref["beta_d"]), ref["P"], rtol=0, atol=1e-13)
    h = 1e-6
    up, dn = reference(p, t + h), reference(p, t - h)
    np.testing.assert_allclose((up["beta_d"] - dn["beta_d"]) / (2 * h), ref["beta_d_dot"], rtol=0, atol=1e-7)
    np.testing.assert_allclose(
        (up["beta_d_dot"] - dn["beta_d_dot"]) / (2 * h), ref["beta_d_ddot"], rtol=0, atol=1e-6
    )


def test_admissible_speed_and_blend_time():
    s, e = [0.48, 0.254], [0.127, 0.254]
    D = 0.353
    assert Path.make(s, e, 1.0, v=2 * D).t_b == pytest.approx(0.5, abs=1e-12)
    assert Path.make(s, e, 1.0, v=1.5 * D).t_b == pytest.approx(1 / 3, abs=1e-12)
    for v in (D, 0.99 * D, 2.01 * D, -1.0):
        with pytest.raises(TrajectoryError, match="not admissible"):
            Path.make(s, e, 1.0, v=v)
    for tb in (0.0, -0.1, 0.51):
        with pytest.raises(TrajectoryError, match="blend time"):
            Path.make(s, e, 1.0, t_b=tb)
    for tf in (0.0, -1.0):
        with pytest.raises(TrajectoryError, match="t_f must be > 0"):
            Path.make(s, e, tf, t_b=0.1)
    with pytest.raises(TrajectoryError, match="not both"):
        Path.make(s, e, 1.0, t_b=0.3, v=0.5)


@pytest.mark.parametrize(
    ("start", "end", "match"),
    [
        ((0.508, 0.254), (0.127, 0.254), "17.96 mm beyond reach"),
        ((0.3, 0.02), (-0.3, 0.02), "leaves the workspace at t = 0.4.* inside the inner limit"),
        ((-0.3, 0.05), (0.3, 0.05), "singular pose at t = 0.5000 s"),
        ((0.2, 0.2), (0.6, 0.0), "leaves the workspace at t = 0.76.*0.03 mm beyond reach"),
    ],
)
def test_path_checks_name_time_and_point(start, end, match):
    arm = scarapid.model("zhang")
    with pytest.raises(TrajectoryError, match=match):
        Path.make(start, end, 1.0, t_b=1 / 3).check(arm)


def test_singularity_check_uses_the_arms_angle_convention():
    # Ngamsom's arm takes relative joint angles: q = (0.8, 0.8) rad is a bent elbow, not a stretched
    # arm, so a path starting there is regular; a stretched pose is still refused in either convention
    arm = scarapid.model("ngamsom")
    assert arm.angles == "relative"
    start, end = arm.fk([0.8, 0.8]), arm.fk([0.9, 0.7])
    path = Path.make(start, end, 1.0, t_b=1 / 3, branch=-1)
    path.check(arm)
    np.testing.assert_allclose(arm.ik(start, branch=-1), [0.8, 0.8], atol=1e-12)
    reach = arm.reach[1]
    with pytest.raises(TrajectoryError, match="singular pose|beyond reach"):
        Path.make((reach, 0.0), (0.3, 0.2), 1.0, t_b=1 / 3).check(arm)
