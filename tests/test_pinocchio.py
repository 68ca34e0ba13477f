"""Independent cross-check: the compiled mechanics against Pinocchio's rigid-body algorithms.

A two-link planar arm is built in Pinocchio (revolute joints about z, link
inertias about their centres of mass, the payload as a point body with
inertia I_p at the tip, gravity g_plane along -y) for random parameter sets
(damping, in-plane gravity and payload included) and random states. Pinocchio
works in relative joint angles q; model ``zhang`` uses absolute link angles
beta = S q, so its quantities are compared after the coordinate change
(M_beta = S^-T M_q S^-1, forces S^-T, velocities S). Damping C_i acts on the
model's own coordinates; Pinocchio has no joint damping in its algorithms,
so it is added as the generalized force C * (model coordinates' rates).
"""

from __future__ import annotations

import numpy as np
import pytest

import scarapid
from codegen.models import arm as arm_mod
from tests.samplers import arm_params

pin = pytest.importorskip("pinocchio")

S = np.array([[1.0, 0.0], [1.0, 1.0]])  # beta = S q
SINV = np.linalg.inv(S)
RTOL = 1e-10


def _pin_model(d):
    model = pin.Model()
    model.gravity.linear = np.array([0.0, -d["g_plane"], 0.0])
    j1 = model.addJoint(0, pin.JointModelRZ(), pin.SE3.Identity(), "j1")
    model.appendBodyToJoint(j1, pin.Inertia(d["m1"], np.array([d["Lc1"], 0, 0]), np.diag([0, 0, d["I1"]])),
                            pin.SE3.Identity())
    j2 = model.addJoint(j1, pin.JointModelRZ(), pin.SE3(np.eye(3), np.array([d["L1"], 0, 0])), "j2")
    model.appendBodyToJoint(j2, pin.Inertia(d["m2"], np.array([d["Lc2"], 0, 0]), np.diag([0, 0, d["I2"]])),
                            pin.SE3.Identity())
    tip = pin.SE3(np.eye(3), np.array([d["L2"], 0, 0]))
    model.appendBodyToJoint(j2, pin.Inertia(d["m_p"], np.zeros(3), np.diag([0, 0, d["I_p"]])), tip)
    fid = model.addFrame(pin.Frame("tip", j2, tip, pin.FrameType.OP_FRAME))
    return model, fid


@pytest.mark.parametrize("model", ["ngamsom", "zhang"])
def test_against_pinocchio(model, rng):
    names = list(arm_mod.NAMES)
    for _ in range(6):
        p = arm_params(rng, model, 1)  # damping, gravity and payload drawn too
        d = dict(zip(names, p[0]))
        arm = scarapid.model(model, **d)
        pm, fid = _pin_model(d)
        data = pm.createData()
        C = np.array([d["C1"], d["C2"]])
        for _ in range(20):
            q = rng.uniform(-np.pi, np.pi, 2)
            qd = rng.uniform(-3, 3, 2)
            qdd = rng.uniform(-10, 10, 2)
            tau = rng.uniform(-20, 20, 2)
            T = S if model == "zhang" else np.eye(2)  # model coordinates = T q
            Ti = np.linalg.inv(T)
            x, xd, xdd = T @ q, T @ qd, T @ qdd
            M_q = pin.crba(pm, data, q).copy()
            M_q = np.triu(M_q) + np.triu(M_q, 1).T
            h_q = pin.rnea(pm, data, q, qd, np.zeros(2))  # Coriolis + gravity
            damping = C * xd
            want = {
                "mass_matrix": Ti.T @ M_q @ Ti,
                "bias": Ti.T @ h_q + damping,
                "forward_dynamics": T @ pin.aba(pm, data, q, qd, T.T @ (tau - damping)),
                "inverse_dynamics": Ti.T @ pin.rnea(pm, data, q, qd, qdd) + damping,
            }
            got = {
                "mass_matrix": arm.mass_matrix(x),
                "bias": arm.bias(x, xd),
                "forward_dynamics": arm.forward_dynamics(x, xd, tau),
                "inverse_dynamics": arm.inverse_dynamics(x, xd, xdd),
            }
            pin.forwardKinematics(pm, data, q)
            pin.updateFramePlacements(pm, data)
            want["fk"] = data.oMf[fid].translation[:2]
            got["fk"] = arm.fk(x)
            J_q = pin.computeFrameJacobian(pm, data, q, fid, pin.LOCAL_WORLD_ALIGNED)[:2]
            want["jacobian"] = J_q @ Ti
            got["jacobian"] = arm.jacobian(x)
            scale = np.abs(want["mass_matrix"]).max()
            for key, w in want.items():
                atol = RTOL * (np.abs(w).max() + (scale if key in ("bias", "inverse_dynamics") else 0.0))
                np.testing.assert_allclose(got[key], w, rtol=RTOL, atol=atol, err_msg=f"{model} {key}")
