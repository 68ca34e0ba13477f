"""A serial chain of n joints, derived from its Lagrangian (the arms of ``scarapid.arms``).

Input: the plain dict of ``scarapid.arms.Chain.to_dict()`` (codegen does not import scarapid).
Output: the same arm-level family as :mod:`codegen.models.arm` (``<prefix>_mass_matrix``,
``_coriolis_matrix``, ``_gravity``, ``_bias``, ``_forward_dynamics``, ``_inverse_dynamics``,
``_forward_dynamics_jac``, ``_energy``, ``_rhs``, ``_rhs_jac_x``, ``_fk``, ``_jacobian``, ``_fk_vel``,
``_fk_acc``), with the same inputs and outputs in the same order but sized n, plus ``_fk_pose``
(tool position and rotation) and ``_geometric_jacobian`` (6 x n, linear over angular velocity,
base axes), and ``_ik`` for the chains with a closed form (planar 2R; RRPR SCARA).

The structure (n, kinds, axes, which optional parts exist, the angle convention) is baked into
the functions; every number of the description is an entry of ``p`` (origins, inertials,
damping, friction, drives, limits, tool point, gravity) and the payload ``m_p``, ``I_p`` closes
it, so one compiled module serves every numeric value of a structure.

Mechanics: link i's frame is T_i = T_{i-1} Origin_i(xyz, rpy) Motion_i(q_i) (Motion a rotation
about, or a translation along, the unit axis). T = sum 1/2 m_i |v_ci|^2 + 1/2 w_i . R_i I_i R_i^T w_i
+ 1/2 J_r,i (r_i qd_i)^2 (rotors) + the payload (a point mass m_p at the tool point with I_p about
the last moving joint's axis through it), V = -sum m_i g . c_i; M is the Hessian of T in qd,
the Coriolis matrix the Christoffel form of M, gravity dV/dq, damping C_i qd_i on the model's own
coordinates. With ``angles = "absolute"`` the q are q_abs = S q_rel (S lower-triangular ones) and
everything is differentiated in them.
"""

from __future__ import annotations

from collections.abc import Callable

import casadi as ca
import numpy as np

from .arm import ArmFunctions
from .chain_params import (  # noqa: F401  (the numbers of a description; re-exported for codegen's users)
    MOVING,
    RPY,
    TENSOR,
    XYZ,
    Entry,
    _unit,
    _units,
    ik_kind,
    parameters,
    structure,
    structure_digest,
    template,
    values,
)
from .closed_loop import closed_loop_functions, loop_params
from .spec import GenFunction, ModelSpec, Param


def rpy(r, p, y):
    """URDF roll-pitch-yaw: Rz(y) Ry(p) Rx(r)."""
    cr, sr, cp, sp, cy, sy = ca.cos(r), ca.sin(r), ca.cos(p), ca.sin(p), ca.cos(y), ca.sin(y)
    return ca.vertcat(
        ca.horzcat(cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr),
        ca.horzcat(sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr),
        ca.horzcat(-sp, cp * sr, cp * cr),
    )


def axis_angle(a: np.ndarray, th):
    """Rotation by th about the unit axis a (Rodrigues)."""
    K = ca.DM([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return ca.DM.eye(3) + ca.sin(th) * K + (1 - ca.cos(th)) * ca.mtimes(K, K)


class ChainModel:
    """Symbolic mechanics of one chain description (the dict of ``Chain.to_dict()``)."""

    def __init__(self, d: dict):
        self.d = d
        self.entries = parameters(d)
        self.names = tuple(e.name for e in self.entries)
        self.moving = [j for j in d["joints"] if j["kind"] in MOVING]
        self.n = len(self.moving)
        self.absolute = d["angles"] == "absolute"

    def prm(self, p) -> dict:
        return {n: p[i] for i, n in enumerate(self.names)}

    def relative(self, q):
        """Joint positions q_rel of the model's coordinates (q_rel = S^-1 q_abs for absolute angles)."""
        if not self.absolute:
            return q
        return ca.vertcat(q[0], *[q[i] - q[i - 1] for i in range(1, self.n)])

    def kinematics(self, q, qd, P):
        """Per link: (rotation, origin, angular velocity, unit axis in base axes, entry); then the tool."""
        qr, qdr = self.relative(q), self.relative(qd)
        R, o, w = ca.SX.eye(3), ca.SX.zeros(3), ca.SX.zeros(3)
        frames, k, last_axis = [], 0, None
        for i, j in enumerate(self.d["joints"], start=1):
            pre = f"j{i}_"
            o = o + ca.mtimes(R, ca.vertcat(*[P[f"{pre}origin_{c}_m"] for c in XYZ]))
            if any(j["origin_rpy_rad"]):
                R = ca.mtimes(R, rpy(*[P[f"{pre}origin_{c}_rad"] for c in RPY]))
            axis = None
            if j["kind"] in MOVING:
                a = _unit(j["axis"])
                axis = ca.mtimes(R, ca.DM(a))
                if j["kind"] == "prismatic":
                    o = o + axis * qr[k]
                else:
                    R = ca.mtimes(R, axis_angle(a, qr[k]))
                    w = w + axis * qdr[k]
                last_axis, k = axis, k + 1
            frames.append((R, o, w, axis, j, pre))
        tool_o = o + ca.mtimes(R, ca.vertcat(*[P[f"tool_{c}_m"] for c in XYZ]))
        tool_R = ca.mtimes(R, rpy(*[P[f"tool_{c}_rad"] for c in RPY])) if any(self.d["tool_rpy_rad"]) else R
        return frames, (tool_R, tool_o, w, last_axis)

    def energy(self, q, qd, P):
        frames, (_, tool_o, tool_w, last_axis) = self.kinematics(q, qd, P)
        g = ca.vertcat(*[P[f"g_{c}_m_s2"] for c in XYZ])
        qdr = self.relative(qd)
        T, V, k = 0, 0, 0
        for R, o, w, axis, j, pre in frames:
            inert = j["inertial"]
            if inert is not None:
                m = P[f"{pre}mass_kg"]
                c = o + ca.mtimes(R, ca.vertcat(*[P[f"{pre}com_{x}_m"] for x in XYZ]))
                v = ca.jtimes(c, q, qd)
                T += 0.5 * m * ca.dot(v, v)
                if isinstance(inert["inertia_kg_m2"], list):
                    Ib = ca.SX.zeros(3, 3)
                    for name, r, cc in TENSOR:
                        Ib[r, cc] = Ib[cc, r] = P[f"{pre}i{name}_kg_m2"]
                    wb = ca.mtimes(R.T, w)  # angular velocity in link axes
                    T += 0.5 * ca.dot(wb, ca.mtimes(Ib, wb))
                else:
                    T += 0.5 * P[f"{pre}inertia_kg_m2"] * ca.dot(axis, w) ** 2
                V -= m * ca.dot(g, c)
            if j["kind"] in MOVING:
                if j["drive"] is not None:
                    T += 0.5 * P[f"{pre}rotor_inertia_kg_m2"] * (P[f"{pre}gear_ratio"] * qdr[k]) ** 2
                k += 1
        vt = ca.jtimes(tool_o, q, qd)
        T += 0.5 * P["m_p"] * ca.dot(vt, vt) + 0.5 * P["I_p"] * ca.dot(last_axis, tool_w) ** 2
        V -= P["m_p"] * ca.dot(g, tool_o)
        return T, V

    def damping(self, qd, P):
        return ca.vertcat(*[P[f"j{i}_damping"] * qd[k] for k, i in enumerate(self._moving_index())])

    def _moving_index(self):
        return [i for i, j in enumerate(self.d["joints"], start=1) if j["kind"] in MOVING]


def _dynamics(cm: ChainModel, q, qd, tau, P):
    """(T, V, M, c, g, h, qdd) of the chain at (q, qd, tau): energies, mass matrix, Coriolis and
    centrifugal forces, gravity, all bias forces (with damping) and the forward dynamics."""
    # T does not depend on the first coordinate (the whole chain rotating about, or moving along, a fixed
    # axis keeps every speed): T(q, qd) = T(q with q_rel,1 = 0, qd), with a fraction of the trigonometry
    # (as codegen.models.arm's base frame); the potential V does depend on it
    qs = ca.SX.sym("q_base", cm.n)
    base = q - q[0] if cm.absolute else ca.vertcat(0, *[q[i] for i in range(1, cm.n)])  # (q[1:] of one joint: q)
    T_s, V_s = cm.energy(qs, qd, P)  # (the kinematics once, for both)
    T, V = ca.substitute(T_s, qs, base), ca.substitute(V_s, qs, q)
    M = ca.hessian(T, qd)[0]
    if ca.depends_on(M, qd):
        raise RuntimeError("mass matrix depends on velocities: T is not quadratic")
    # Coriolis and centrifugal forces c = d/dt(dT/dqd) - dT/dq at qdd = 0, by one reverse and one
    # forward sweep of T (linear in T's size, where the Christoffel sum over dM/dq is cubic in n)
    c = ca.jtimes(ca.gradient(T, qd), q, qd) - ca.gradient(T, q)
    g = ca.gradient(V, q)
    h = c + g + cm.damping(qd, P)
    return T, V, M, c, g, h, ca.solve(M, tau - h)


class ChainFunctions(ArmFunctions):
    """The chain's mechanics as ``casadi.Function`` calls for the closed loops
    (:func:`codegen.models.closed_loop.closed_loop_functions`), as :class:`ArmFunctions` is for the
    two-link arms: ``fk`` and its rates are the tool point's in three dimensions."""

    def __init__(self, d: dict):
        cm = ChainModel(d)
        self.n, self.names = cm.n, cm.names
        self.arm_names = tuple(n for n in cm.names if n not in ("m_p", "I_p"))
        self.damping_names = tuple(f"j{i}_damping" for i in cm._moving_index())
        p = ca.SX.sym("p", len(cm.names))
        P = cm.prm(p)
        q, qd, qdd, tau = (ca.SX.sym(s, cm.n) for s in ("q", "qd", "qdd", "tau"))
        _, _, M, c, g, h, fd = _dynamics(cm, q, qd, tau, P)
        tool_o = cm.kinematics(q, qd, P)[1][1]
        J = ca.jacobian(tool_o, q)
        v = ca.mtimes(J, qd)
        self._f = {
            "fk": ca.Function("fk", [q, p], [tool_o]),
            "fk_vel": ca.Function("fk_vel", [q, qd, p], [v]),
            "fk_acc": ca.Function("fk_acc", [q, qd, qdd, p], [ca.mtimes(J, qdd) + ca.jtimes(v, q, qd)]),
            "mass_matrix": ca.Function("M", [q, p], [M]),
            "coriolis_vector": ca.Function("c", [q, qd, p], [c]),
            "gravity": ca.Function("g", [q, p], [g]),
            "bias": ca.Function("h", [q, qd, p], [h]),
            "forward_dynamics": ca.Function("fd", [q, qd, tau, p], [fd]),
        }
        #: True for a planar 2R chain: the Cartesian references plan its tool point's (x, y)
        self.planar = ik_kind(d) == "planar_2r"
        if self.planar:
            # the x-y rows of the tool Jacobian are square: the maps of a tip motion in the plane
            v2, a2 = ca.SX.sym("v", 2), ca.SX.sym("a", 2)
            J2 = J[:2, :]
            jdot_qd = ca.jtimes(ca.mtimes(J2, qd), q, qd)
            _, ins, _, outs, _, _ = closed_form_ik(cm, p, P)
            pos = ca.SX.sym("pos", 2)
            self._f.update({
                "ik": ca.Function("ik", ins, outs),
                "ik_vel": ca.Function("ik_vel", [q, v2, p], [ca.solve(J2, v2)]),
                "ik_acc": ca.Function("ik_acc", [q, qd, a2, p], [ca.solve(J2, a2 - jdot_qd)]),
                "elbow_cos": ca.Function("elbow_cos", [pos, p], [_planar_elbow_cos(_planar_geometry(cm, P), pos)]),
            })

    def elbow_cos(self, pos, prm):
        """cos of the elbow angle that puts the tool at ``pos`` (x, y), a planar 2R chain's: in (-1, 1)
        where ``pos`` is reachable, +-1 on the workspace boundary (as :meth:`TwoLinkArm.elbow_cos`)."""
        return self._call("elbow_cos", pos, prm)

    def tip(self, q, prm, ref):
        """The tool point in three dimensions, m; its (x, y) for a Cartesian reference, whose planned
        tip is (x, y) (a planar 2R chain: the loop's tip error is then that of the plane)."""
        pos = self.fk(q, prm)
        return pos[:2] if ref.cartesian and self.planar else pos


def chain_functions(prefix: str, d: dict) -> list[GenFunction]:
    """The chain's dynamics and kinematics as generated functions ``<prefix>_<quantity>``."""
    cm = ChainModel(d)
    n = cm.n
    p = ca.SX.sym("p", len(cm.names))
    P = cm.prm(p)
    q, qd, qdd, tau = (ca.SX.sym(s, n) for s in ("q", "qd", "qdd", "tau"))
    t, x, u = ca.SX.sym("t"), ca.SX.sym("x", 2 * n), ca.SX.sym("u", n)
    T, V, M, c, g, h, fd = _dynamics(cm, q, qd, tau, P)
    # C = 1/2 dc/dqd is the Christoffel matrix, since c_k = sum_ij Gamma_kij qd_i qd_j, Gamma symmetric
    C = 0.5 * ca.jacobian(c, qd)
    frames, (tool_R, tool_o, tool_w, _) = cm.kinematics(q, qd, P)
    J = ca.jacobian(tool_o, q)
    v = ca.mtimes(J, qd)
    jdot_qd = ca.jtimes(v, q, qd)
    Jw = ca.jacobian(tool_w, qd)
    f_x = ca.Function("fd", [q, qd, tau, p], [fd])
    xdot = ca.vertcat(x[n:], f_x(x[:n], x[n:], u, p))

    table = [
        ("mass_matrix", [q, p], ["q", "p"], [M], ["M"], "M(q), kg*m^2 (kg for prismatic rows and columns)"),
        ("coriolis_matrix", [q, qd, p], ["q", "qd", "p"], [C], ["C"], "Christoffel Coriolis matrix C(q, qd)"),
        ("gravity", [q, p], ["q", "p"], [g], ["g"], "gravity force dV/dq, N*m or N"),
        ("bias", [q, qd, p], ["q", "qd", "p"], [h], ["h"], "Coriolis + gravity + damping h(q, qd)"),
        ("forward_dynamics", [q, qd, tau, p], ["q", "qd", "tau", "p"], [fd], ["qdd"], "qdd = M^-1 (tau - h)"),
        ("inverse_dynamics", [q, qd, qdd, p], ["q", "qd", "qdd", "p"], [ca.mtimes(M, qdd) + h], ["tau"],
         "tau = M qdd + h"),
        ("forward_dynamics_jac", [q, qd, tau, p], ["q", "qd", "tau", "p"],
         [ca.jacobian(fd, q), ca.jacobian(fd, qd), ca.jacobian(fd, tau)], ["dqdd_dq", "dqdd_dqd", "dqdd_dtau"],
         "Jacobians of the forward dynamics: d qdd / d q, d qdd / d qd, d qdd / d tau = M^-1"),
        ("energy", [q, qd, p], ["q", "qd", "p"], [T, V], ["T", "V"], "kinetic and potential energy, J"),
        ("rhs", [t, x, u, p], ["t", "x", "u", "p"], [xdot], ["xdot"], "arm state derivative, x = (q, qd), u = tau"),
        ("rhs_jac_x", [t, x, u, p], ["t", "x", "u", "p"], [ca.jacobian(xdot, x)], ["A"],
         "state Jacobian d xdot / d x of the arm rhs"),
        ("fk", [q, p], ["q", "p"], [tool_o], ["pos"], "tool point in the base frame, m"),
        ("jacobian", [q, p], ["q", "p"], [J], ["J"], "J = d fk / dq (3 x n)"),
        ("fk_vel", [q, qd, p], ["q", "qd", "p"], [v], ["v"], "tool point velocity, m/s"),
        ("fk_acc", [q, qd, qdd, p], ["q", "qd", "qdd", "p"], [ca.mtimes(J, qdd) + jdot_qd], ["a"],
         "tool point acceleration, m/s^2"),
        ("fk_pose", [q, p], ["q", "p"], [tool_o, tool_R], ["pos", "R"], "tool position (m) and rotation"),
        ("geometric_jacobian", [q, p], ["q", "p"], [ca.vertcat(J, Jw)], ["J"],
         "tool geometric Jacobian (6 x n): linear velocity over angular velocity, base axes"),
    ]
    ik = closed_form_ik(cm, p, P)
    if ik is not None:
        table.append(ik)
    meta = {"n_joints": n, "joint_names": [j["name"] for j in cm.moving],
            "state": [j["name"] for j in cm.moving] + [j["name"] + "_dot" for j in cm.moving],
            "structure": structure_digest(d)}
    return [
        GenFunction(ca.Function(f"{prefix}_{quantity}", ins, outs, inames, onames), cm.names, doc, dict(meta))
        for quantity, ins, inames, outs, onames, doc in table
    ]


def _planar_geometry(cm: ChainModel, P):
    """(x1, y1, L1, phi1, L2, phi2) of a chain with a closed-form IK (:func:`closed_form_ik`)."""
    js = cm.d["joints"]
    ox = lambda i, c: P[f"j{i}_origin_{c}_m"]  # noqa: E731
    # joint 1 at (ox(1)); joint 2 at ox(2) in link-1 axes; the tool at the later offsets in link-2 axes
    lx, ly = ox(2, "x"), ox(2, "y")
    ax = sum((ox(i, "x") for i in range(3, len(js) + 1)), P["tool_x_m"])
    ay = sum((ox(i, "y") for i in range(3, len(js) + 1)), P["tool_y_m"])
    return (ox(1, "x"), ox(1, "y"), ca.sqrt(lx**2 + ly**2), ca.atan2(ly, lx), ca.sqrt(ax**2 + ay**2),
            ca.atan2(ay, ax))


def _planar_elbow_cos(geometry, pos):
    """cos of the tool arm's angle to link 1 that puts the tool at ``pos`` (x, y), of :func:`_planar_geometry`."""
    x1, y1, L1, _, L2, _ = geometry
    px, py = pos[0] - x1, pos[1] - y1
    return (px**2 + py**2 - L1**2 - L2**2) / (2 * L1 * L2)


def closed_form_ik(cm: ChainModel, p, P):
    """``_ik(pos, branch, p)`` for planar 2R (pos = x, y) and RRPR (pos = x, y, z, yaw), or None.

    Elbow branch s = +1 or -1 picks the sign of the elbow angle; the caller checks reach. For the
    shapes of :func:`ik_kind` the planar geometry is: joint 1 at (ox1, oy1), link 1 of length
    L1 = |(ox2, oy2)| at the angle phi1 = atan2(oy2, ox2) from joint 1's x axis, the tool at
    (a, b) = the sum of the later x-y offsets in link 2's frame.
    """
    kind = ik_kind(cm.d)
    if kind is None:
        return None
    js = cm.d["joints"]
    ox = lambda i, c: P[f"j{i}_origin_{c}_m"]  # noqa: E731
    geometry = _planar_geometry(cm, P)
    x1, y1, L1, phi1, L2, phi2 = geometry
    width = 2 if kind == "planar_2r" else 4
    pos, branch = ca.SX.sym("pos", width), ca.SX.sym("branch")
    px, py = pos[0] - x1, pos[1] - y1
    c2 = _planar_elbow_cos(geometry, pos)
    # the elbow angle of the tool arm relative to link 1; s = +1 turns it clockwise (as codegen.models.arm)
    e = -branch * ca.acos(ca.fmin(1, ca.fmax(-1, c2)))
    b1 = ca.atan2(py, px) - ca.atan2(L2 * ca.sin(e), L1 + L2 * ca.cos(e))
    q1 = b1 - phi1
    q2 = e + phi1 - phi2
    qs = [q1, q2]
    if kind == "rrpr":
        a3 = _unit(js[2]["axis"])[2]  # +1 or -1
        z0 = sum((ox(i, "z") for i in range(1, len(js) + 1)), P["tool_z_m"])
        qs.append((pos[2] - z0) / a3)
        qs.append(pos[3] - (q1 + q2))  # tool yaw = q1 + q2 + q4
    q = ca.vertcat(*qs)
    if cm.absolute:
        q = ca.vertcat(*[sum(qs[: i + 1]) for i in range(len(qs))])
    doc = "inverse kinematics, elbow branch s = +1 or -1: pos = (x, y) m" + (
        "" if kind == "planar_2r" else ", z m, tool yaw rad"
    )
    return ("ik", [pos, branch, p], ["pos", "branch", "p"], [q], ["q"], doc)


def chain_model(prefix: str, d: dict, doc: str | None = None, loops=None, custom=None) -> ModelSpec:
    """A :class:`ModelSpec` of the chain, for ``codegen.derive`` and ``codegen.emit``: its arm-level
    functions, or with ``loops`` ((reference, controller) name pairs) the closed loops of those pairs
    and their references instead (:mod:`codegen.models.closed_loop`, sized n; ``custom``: the trace of a
    user's law in ``loops``)."""
    entries = parameters(d)
    cm = ChainModel(d)
    coords = tuple(j["name"] for j in cm.moving)
    if loops is None:
        build: Callable[[], list[GenFunction]] = lambda: chain_functions(prefix, d)  # noqa: E731
    else:
        build = lambda: closed_loop_functions(prefix, ChainFunctions(d), coords, loops, custom)  # noqa: E731
    return ModelSpec(
        name=prefix,
        doc=doc or f"serial chain {d['name']!r}, {cm.n} joints ({d['angles']} coordinates)",
        source=__file__,
        angles=d["angles"],
        coordinates=tuple((j["name"], _units(j["kind"])[0]) for j in cm.moving),
        params=tuple(Param(e.name, e.unit, e.doc, e.domain) for e in entries),
        presets={"default": {e.name: e.value for e in entries}},
        derived={"default": ()},
        build=build,
        extra_params=() if loops is None else loop_params(loops, cm.n, custom),
    )


def spec(prefix: str, chain: dict, loops=None, custom=None) -> ModelSpec:
    """The run-time builder (``scarapid.load_arm``, and a scenario's closed loop on a chain):
    :func:`chain_model` of the description ``chain`` (a :func:`template`, so one build serves every
    description of its structure), with the closed loops of ``loops`` if given (``custom``: the trace of
    a user's law among them)."""
    return chain_model(prefix, chain, loops=loops, custom=custom)
