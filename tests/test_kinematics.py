"""Kinematics of SPEC §3: IK/FK round trips, Jacobians by finite differences, Zhang's Eq. 7-11."""

from __future__ import annotations

import numpy as np
import pytest

import scarapid

MODELS = ["zhang", "ngamsom"]


def _regular_q(rng, model, n=500):
    q = rng.uniform(-np.pi, np.pi, (n, 2))
    rel = rng.choice([-1, 1], n) * rng.uniform(0.1, np.pi - 0.1, n)
    q[:, 1] = q[:, 0] + rel if model == "zhang" else rel
    return q


def _branch(arm, q):
    """Elbow branch of configuration q: +1 when beta1 leads beta2 (SPEC §3 form)."""
    rel = q[:, 1] - q[:, 0] if arm.name == "zhang" else q[:, 1]
    return np.where(np.sin(rel) < 0, 1, -1)


@pytest.mark.parametrize("model", MODELS)
def test_ik_fk_round_trip_both_branches(model, rng):
    arm = scarapid.model(model)
    q = _regular_q(rng, model)
    pos = arm.fk(q)
    s = _branch(arm, q)
    for branch in (1, -1):
        sel = s == branch
        back = arm.ik(pos[sel], branch)
        np.testing.assert_allclose(arm.fk(back), pos[sel], rtol=0, atol=1e-12)  # metres
        wrapped = np.angle(np.exp(1j * (back - q[sel])))
        np.testing.assert_allclose(wrapped, 0, atol=1e-9)


@pytest.mark.parametrize("model", MODELS)
def test_jacobian_and_acceleration_map_by_finite_differences(model, rng):
    arm = scarapid.model(model)
    q = _regular_q(rng, model, 200)
    qd, qdd = rng.uniform(-2, 2, (200, 2)), rng.uniform(-5, 5, (200, 2))
    h = 1e-6
    J = arm.jacobian(q)
    for j in range(2):
        dq = np.zeros(2)
        dq[j] = h
        fd = (arm.fk(q + dq) - arm.fk(q - dq)) / (2 * h)
        np.testing.assert_allclose(J[:, :, j], fd, atol=1e-9)
    # acceleration: d/dt of fk_vel along the motion
    fd_acc = (arm.fk_vel(q + h * qd, qd + h * qdd) - arm.fk_vel(q - h * qd, qd - h * qdd)) / (2 * h)
    np.testing.assert_allclose(arm.fk_acc(q, qd, qdd), fd_acc, atol=1e-8)
    # backward maps invert the forward ones
    v = arm.fk_vel(q, qd)
    np.testing.assert_allclose(arm.ik_vel(q, v), qd, rtol=1e-9, atol=1e-9)
    a = arm.fk_acc(q, qd, qdd)
    np.testing.assert_allclose(arm.ik_acc(q, qd, a), qdd, rtol=1e-8, atol=1e-8)


def test_zhang_printed_jacobians_eq7_eq8_eq10_eq11(rng):
    arm = scarapid.model("zhang")
    L1, L2 = arm.params["L1"], arm.params["L2"]
    b = _regular_q(rng, "zhang", 100)
    bd, Pdd = rng.uniform(-2, 2, (100, 2)), rng.uniform(-3, 3, (100, 2))
    s1, c1, s2, c2 = np.sin(b[:, 0]), np.cos(b[:, 0]), np.sin(b[:, 1]), np.cos(b[:, 1])
    Ja = np.stack([np.stack([-L1 * s1, -L2 * s2], -1), np.stack([L1 * c1, L2 * c2], -1)], 1)
    Jv = np.stack([np.stack([-L1 * c1, -L2 * c2], -1), np.stack([-L1 * s1, -L2 * s2], -1)], 1)
    np.testing.assert_allclose(arm.jacobian(b), Ja, rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(arm.jv(b), Jv, rtol=1e-14, atol=1e-15)
    det = L1 * L2 * np.sin(b[:, 1] - b[:, 0])
    Jinv = np.stack([np.stack([L2 * c2, L2 * s2], -1), np.stack([-L1 * c1, -L1 * s1], -1)], 1) / det[:, None, None]
    v = rng.uniform(-1, 1, (100, 2))
    np.testing.assert_allclose(arm.ik_vel(b, v), np.einsum("nij,nj->ni", Jinv, v), rtol=1e-10, atol=1e-12)
    cd = np.cos(b[:, 1] - b[:, 0])
    K = np.stack([np.stack([L1 * L2 * cd, L2**2 + 0 * cd], -1), np.stack([-(L1**2) + 0 * cd, -L1 * L2 * cd], -1)], 1)
    eq11 = (np.einsum("nij,nj->ni", Jinv * det[:, None, None], Pdd) + np.einsum("nij,nj->ni", K, bd**2)) / det[:, None]
    np.testing.assert_allclose(arm.ik_acc(b, bd, Pdd), eq11, rtol=1e-9, atol=1e-10)


def test_paper_start_point_is_17_96_mm_beyond_reach():
    arm = scarapid.model("zhang")
    with pytest.raises(scarapid.WorkspaceError, match=r"17\.96 mm beyond reach"):
        arm.ik([0.508, 0.254])


def test_inner_radius_and_base_axis():
    arm = scarapid.model("zhang")  # inner radius 50 mm
    with pytest.raises(scarapid.WorkspaceError, match=r"30\.00 mm inside the inner limit"):
        arm.ik([0.02, 0.0])
    with pytest.raises(scarapid.SingularityError):
        scarapid.model("ngamsom").ik([0.0, 0.0])  # L1 = L2: the base is reachable but IK is not unique
    # the boundary itself is reachable and exact
    q = arm.ik([0.55, 0.0])
    np.testing.assert_allclose(arm.fk(q), [0.55, 0.0], atol=1e-12)


@pytest.mark.parametrize("model", MODELS)
def test_singular_pose_refused_by_velocity_maps(model):
    arm = scarapid.model(model)
    q = [0.3, 0.3] if model == "zhang" else [0.3, 0.0]  # stretched
    with pytest.raises(scarapid.SingularityError, match="singular"):
        arm.ik_vel(q, [0.1, 0.0])
    with pytest.raises(scarapid.SingularityError, match="singular"):
        arm.ik_acc(q, [0.0, 0.0], [0.1, 0.0])
    folded = [0.3, 0.3 + np.pi] if model == "zhang" else [0.3, np.pi]
    with pytest.raises(scarapid.SingularityError):
        arm.ik_vel(np.array([[0.1, 1.0], folded]), [0.1, 0.0])
