"""The compiled arm of a chain against Pinocchio built from the same URDF (``scarapid arm check``).

Pinocchio (``pip install pin``) reads :meth:`Chain.to_urdf`; the rotors of the drives enter as its
armature J_r r^2, the payload (a point mass at the tool point with I_p about the last moving joint's
axis) as a body appended to the last joint, viscous damping C_i qd_i is added to its bias forces
(and taken from the torque of its forward dynamics). A chain in absolute angles (q = S q_rel, S
lower-triangular ones) is compared in its own coordinates: M = S^-T M_rel S^-1, forces S^-T f_rel,
qdd = S qdd_rel, J = J_rel S^-1. Compared at random states: M, the bias forces h(q, qd), forward
and inverse dynamics, the tool's position and rotation and its geometric Jacobian (Pinocchio's
LOCAL_WORLD_ALIGNED frame Jacobian), each by its largest error relative to the largest magnitude
of the reference (for h and the inverse dynamics, of the reference plus that of M: their terms
cancel where the arm is near rest).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from scarapid._optional import require
from scarapid._typing import FloatArray, JSONDict
from scarapid.arms.compiled import ChainArm, chain_values
from scarapid.errors import ParameterError

if TYPE_CHECKING:
    from scarapid.arms.chain import Chain

#: random states of the check, and its tolerance (relative)
N_STATES = 1000
RTOL = 1e-10
#: the quantities compared, in order
QUANTITIES = ("mass_matrix", "bias", "forward_dynamics", "inverse_dynamics", "tool_position", "tool_rotation",
              "geometric_jacobian")


def pinocchio_model(chain: Chain, m_p: float = 0.0, I_p: float = 0.0) -> tuple[Any, Any, int]:
    """(pinocchio, its model of the chain with the payload, the tool frame's id); needs ``pin``.

    Parameters
    ----------
    chain : Chain
        The arm (Pinocchio reads its URDF).
    m_p : float
        Payload mass at the tool point, kg.
    I_p : float
        Payload inertia about the last moving joint's axis, kg*m^2.
    """
    pin = require("pinocchio")
    model = pin.buildModelFromXML(chain.to_urdf())
    model.gravity.linear = np.array(chain.gravity_m_s2)
    armature = np.zeros(model.nv)
    for k, j in enumerate(chain.moving_joints):
        if j.drive is not None:
            armature[k] = j.drive.rotor_inertia_kg_m2 * j.drive.gear_ratio**2
    model.armature = armature
    fid = model.getFrameId(chain.tool_link)
    frame = model.frames[fid]
    last = chain.moving_joints[-1]
    a = np.asarray(last.axis) / np.linalg.norm(last.axis)
    model.appendBodyToJoint(frame.parentJoint, pin.Inertia(m_p, frame.placement.translation, I_p * np.outer(a, a)),
                            pin.SE3.Identity())
    return pin, model, fid


def _pin_q(model: Any, q: FloatArray) -> FloatArray:
    """Pinocchio's configuration of joint positions q (a continuous joint is (cos, sin))."""
    out: list[float] = []
    for jm in model.joints[1:]:
        v = float(q[jm.idx_v])
        out += [np.cos(v), np.sin(v)] if jm.nq == 2 else [v]
    return np.array(out)


def _max_rel(got: FloatArray, want: FloatArray, extra_scale: float = 0.0) -> float:
    scale = float(np.abs(want).max()) + extra_scale
    return float(np.abs(got - want).max() / max(scale, 1e-300))


def reference(chain: Chain, m_p: float, I_p: float, q: FloatArray, qd: FloatArray, qdd: FloatArray,
              tau: FloatArray) -> dict[str, FloatArray]:
    """Pinocchio's value of each quantity (:data:`QUANTITIES`) at the states (n, n_joints), damping the chain's.

    Parameters
    ----------
    chain : Chain
        The arm's description (its URDF is what Pinocchio reads).
    m_p, I_p : float
        The payload, kg and kg m^2.
    q, qd, qdd, tau : ndarray, shape (n, n_joints)
        Positions (rad; m for a prismatic joint), rates, accelerations and joint forces, in the chain's coordinates.
    """
    pin, model, fid = pinocchio_model(chain, m_p, I_p)
    data = model.createData()
    n_states, n = q.shape
    S = np.tril(np.ones((n, n))) if chain.angles == "absolute" else np.eye(n)
    Si = np.linalg.inv(S)  # exact: integer entries
    C = np.array([j.damping for j in chain.moving_joints])
    want = {"mass_matrix": np.empty((n_states, n, n)), "bias": np.empty((n_states, n)),
            "forward_dynamics": np.empty((n_states, n)), "inverse_dynamics": np.empty((n_states, n)),
            "tool_position": np.empty((n_states, 3)), "tool_rotation": np.empty((n_states, 3, 3)),
            "geometric_jacobian": np.empty((n_states, 6, n))}
    zero = np.zeros(n)
    for i in range(n_states):
        qp = _pin_q(model, Si @ q[i])
        v = Si @ qd[i]
        damp = C * qd[i]
        M = np.reshape(pin.crba(model, data, qp), (n, n))
        want["mass_matrix"][i] = Si.T @ (np.triu(M) + np.triu(M, 1).T) @ Si
        want["bias"][i] = Si.T @ pin.rnea(model, data, qp, v, zero) + damp
        want["forward_dynamics"][i] = S @ pin.aba(model, data, qp, v, S.T @ (tau[i] - damp))
        want["inverse_dynamics"][i] = Si.T @ pin.rnea(model, data, qp, v, Si @ qdd[i]) + damp
        pin.forwardKinematics(model, data, qp)
        pin.updateFramePlacements(model, data)
        want["tool_position"][i] = data.oMf[fid].translation
        want["tool_rotation"][i] = data.oMf[fid].rotation
        J = pin.computeFrameJacobian(model, data, qp, fid, pin.LOCAL_WORLD_ALIGNED)
        want["geometric_jacobian"][i] = np.reshape(J, (6, n)) @ Si  # (one joint: a vector)
    return want


def errors(got: dict[str, FloatArray], want: dict[str, FloatArray]) -> dict[str, float]:
    """The largest error of each quantity, relative to the largest magnitude of its reference.

    For the bias and the inverse dynamics the scale includes that of M.

    Parameters
    ----------
    got : dict
        Quantity name -> the arm's values.
    want : dict
        Quantity name -> the reference's values.
    """
    scale_M = float(np.abs(want["mass_matrix"]).max())
    return {k: _max_rel(np.reshape(got[k], want[k].shape), want[k],
                        scale_M if k in ("bias", "inverse_dynamics") else 0.0) for k in QUANTITIES}


def states(rng: np.random.Generator, n_states: int, n: int) -> tuple[float, float, FloatArray, FloatArray,
                                                                     FloatArray, FloatArray]:
    """(m_p, I_p, q, qd, qdd, tau) of a check, drawn at random.

    The payload in [0, 3] kg and [0, 0.05] kg m^2, q in [-pi, pi], qd in [-3, 3], qdd in [-10, 10],
    tau in [-20, 20] (SI units of each joint).

    Parameters
    ----------
    rng : numpy.random.Generator
        The source of the draws.
    n_states : int
        How many states.
    n : int
        The number of joints.
    """
    m_p, I_p = float(rng.uniform(0, 3)), float(rng.uniform(0, 0.05))
    q, qd = rng.uniform(-np.pi, np.pi, (n_states, n)), rng.uniform(-3, 3, (n_states, n))
    qdd, tau = rng.uniform(-10, 10, (n_states, n)), rng.uniform(-20, 20, (n_states, n))
    return m_p, I_p, q, qd, qdd, tau


def compare(arm: ChainArm, n_states: int = N_STATES, seed: int = 0) -> dict[str, float]:
    """The largest relative error of each quantity (:data:`QUANTITIES`) of ``arm`` against Pinocchio.

    At the :func:`states` of ``seed``, one payload per check. Pinocchio is built from the arm's chain,
    so ``arm`` must carry the chain's own numbers (ParameterError otherwise).

    Parameters
    ----------
    arm : ChainArm
        An arm of :func:`scarapid.load_arm`.
    n_states : int
        Random states compared.
    seed : int
        Seed of the states.
    """
    own = chain_values(arm.chain)
    differ = sorted(k for k, v in own.items() if k not in ("m_p", "I_p") and arm.params[k] != v)
    if differ:
        raise ParameterError(f"the check compares an arm with its chain's own numbers; {differ} differ "
                             "(Pinocchio reads the chain's URDF)")
    m_p, I_p, q, qd, qdd, tau = states(np.random.default_rng(seed), n_states, arm.n_joints)
    loaded = arm.with_params(m_p=m_p, I_p=I_p)
    pos, R = loaded.fk_pose(q)
    got = {
        "mass_matrix": loaded.mass_matrix(q),
        "bias": loaded.bias(q, qd),
        "forward_dynamics": loaded.forward_dynamics(q, qd, tau),
        "inverse_dynamics": loaded.inverse_dynamics(q, qd, qdd),
        "tool_position": pos,
        "tool_rotation": R,
        "geometric_jacobian": loaded.geometric_jacobian(q),
    }
    return errors(got, reference(arm.chain, m_p, I_p, q, qd, qdd, tau))


def check(arm: ChainArm, n_states: int = N_STATES, rtol: float = RTOL, seed: int = 0) -> JSONDict:
    """``{"passed", "max_rel_error": {quantity: value}, "n_states", "n_joints"}`` of :func:`compare`.

    Parameters
    ----------
    arm : ChainArm
        An arm of :func:`scarapid.load_arm`.
    n_states : int
        Random states compared.
    rtol : float
        The largest relative error that passes.
    seed : int
        Seed of the states.
    """
    errors = compare(arm, n_states, seed)
    return {"passed": all(e <= rtol for e in errors.values()), "max_rel_error": errors, "n_states": n_states,
            "n_joints": arm.n_joints}
