"""The two-link planar arm of SPEC §2, derived from its Lagrangian.

Link i has length L_i, mass m_i, centre of mass at L_ci from its joint and
centroidal inertia I_i; a payload (m_p, I_p) sits at the tip of link 2; joint
damping is viscous (C_i, on the model's own coordinates); gravity g_plane acts
along -y of the arm plane (0 for a SCARA). Nothing below types a matrix in:
M, the Coriolis terms and gravity all come from T and V by differentiation.

Two coordinate sets share the physics:
  "relative": q = (theta1, theta2), link angles beta = (q1, q1 + q2)  (Ngamsom)
  "absolute": q = beta = (beta1, beta2)                               (Zhang)
"""

from __future__ import annotations

import casadi as ca

from .spec import GenFunction, Param

PARAMS = (
    Param("L1", "m", "length of link 1", "positive"),
    Param("L2", "m", "length of link 2", "positive"),
    Param("Lc1", "m", "joint 1 to centre of mass of link 1", "nonnegative"),
    Param("Lc2", "m", "joint 2 to centre of mass of link 2", "nonnegative"),
    Param("m1", "kg", "mass of link 1", "positive"),
    Param("m2", "kg", "mass of link 2", "positive"),
    Param("I1", "kg*m^2", "centroidal inertia of link 1", "positive"),
    Param("I2", "kg*m^2", "centroidal inertia of link 2", "positive"),
    Param("m_p", "kg", "payload mass at the tip of link 2", "nonnegative"),
    Param("I_p", "kg*m^2", "payload inertia about the tip", "nonnegative"),
    Param("C1", "N*m*s/rad", "viscous damping on coordinate 1", "nonnegative"),
    Param("C2", "N*m*s/rad", "viscous damping on coordinate 2", "nonnegative"),
    Param("g_plane", "m/s^2", "gravity along -y of the arm plane", "nonnegative"),
)
NAMES = tuple(p.name for p in PARAMS)


def param_symbols(name: str = "p") -> tuple[ca.SX, dict[str, ca.SX]]:
    """Flat parameter vector and a name -> entry mapping."""
    p = ca.SX.sym(name, len(PARAMS))
    return p, {n: p[i] for i, n in enumerate(NAMES)}


class TwoLinkArm:
    """Symbolic mechanics of the arm in one coordinate set.

    Every method takes its symbolic arguments explicitly (q, qd, ... and the
    parameter mapping ``prm``), so later derivations can substitute
    trajectories, payload laws or error coordinates for them.
    """

    def __init__(self, coords: str):
        if coords not in ("relative", "absolute"):
            raise ValueError(f"coords must be 'relative' or 'absolute', not {coords!r}")
        self.coords = coords

    # ---- geometry -------------------------------------------------------
    def link_angles(self, q):
        """Absolute link angles beta(q)."""
        if self.coords == "absolute":
            return q[0], q[1]
        return q[0], q[0] + q[1]

    def points(self, q, prm):
        """Centres of mass of links 1 and 2 and the tip, in the arm plane."""
        b1, b2 = self.link_angles(q)
        u1 = ca.vertcat(ca.cos(b1), ca.sin(b1))
        u2 = ca.vertcat(ca.cos(b2), ca.sin(b2))
        elbow = prm["L1"] * u1
        return prm["Lc1"] * u1, elbow + prm["Lc2"] * u2, elbow + prm["L2"] * u2

    # ---- energy -----------------------------------------------------------
    def base_frame(self, q):
        """q with the whole arm rotated back by beta1 (so beta1 = 0 there).

        T is invariant under a rotation of the whole arm about the base axis,
        so T(q, qd) = T(base_frame(q), qd) identically; deriving M and the
        Coriolis terms from the right-hand side gives the same functions with
        half the trigonometry (only beta2 - beta1 remains).
        """
        if self.coords == "absolute":
            return ca.vertcat(0, q[1] - q[0])
        return ca.vertcat(0, q[1])

    def kinetic_energy(self, q, qd, prm):
        """T = sum of translational and rotational link energies (payload a point mass plus I_p)."""
        qs = ca.SX.sym("q_base", 2)
        return ca.substitute(self._kinetic_energy(qs, qd, prm), qs, self.base_frame(q))

    def _kinetic_energy(self, q, qd, prm):
        c1, c2, tip = self.points(q, prm)
        v1, v2, vt = (ca.jtimes(c, q, qd) for c in (c1, c2, tip))
        b1, b2 = self.link_angles(q)
        w1 = ca.jtimes(b1, q, qd)
        w2 = ca.jtimes(b2, q, qd)
        return 0.5 * (
            prm["m1"] * ca.dot(v1, v1)
            + prm["m2"] * ca.dot(v2, v2)
            + prm["m_p"] * ca.dot(vt, vt)
            + prm["I1"] * w1**2
            + (prm["I2"] + prm["I_p"]) * w2**2
        )

    def potential_energy(self, q, prm):
        c1, c2, tip = self.points(q, prm)
        return prm["g_plane"] * (prm["m1"] * c1[1] + prm["m2"] * c2[1] + prm["m_p"] * tip[1])

    # ---- dynamics: M(q) qdd + h(q, qd) = tau ------------------------------
    def mass_matrix(self, q, prm):
        qd = ca.SX.sym("qd_M", 2)
        M = ca.hessian(self.kinetic_energy(q, qd, prm), qd)[0]
        # T is quadratic in qd, so M cannot depend on qd; prove it.
        if ca.depends_on(M, qd):
            raise RuntimeError("mass matrix depends on velocities: T is not quadratic")
        return M

    def coriolis_vector(self, q, qd, prm):
        """d/dt(dT/dqd) - M qdd - dT/dq: the velocity-product terms."""
        T = self.kinetic_energy(q, qd, prm)
        return ca.jtimes(ca.gradient(T, qd), q, qd) - ca.gradient(T, q)

    def coriolis_matrix(self, q, qd, prm):
        """Christoffel form C(q, qd), with C qd = coriolis_vector and Mdot - 2C skew."""
        M = self.mass_matrix(q, prm)
        dM = [ca.jacobian(M[:, j], q) for j in range(2)]  # dM[j][k, i] = dM_kj/dq_i
        C = ca.SX.zeros(2, 2)
        for k in range(2):
            for j in range(2):
                for i in range(2):
                    gamma = 0.5 * (dM[j][k, i] + dM[i][k, j] - dM[j][i, k])
                    C[k, j] += gamma * qd[i]
        return C

    def gravity(self, q, prm):
        return ca.gradient(self.potential_energy(q, prm), q)

    def damping(self, qd, prm):
        return ca.vertcat(prm["C1"] * qd[0], prm["C2"] * qd[1])

    def bias(self, q, qd, prm):
        """Coriolis/centrifugal + gravity + viscous damping.

        The velocity terms use the Christoffel form C(q, qd) qd, which equals the
        Lagrange form ``coriolis_vector`` identically (tested) and compiles to
        fewer operations.
        """
        return ca.mtimes(self.coriolis_matrix(q, qd, prm), qd) + self.gravity(q, prm) + self.damping(qd, prm)

    def forward_dynamics(self, q, qd, tau, prm):
        return ca.solve(self.mass_matrix(q, prm), tau - self.bias(q, qd, prm))

    def inverse_dynamics(self, q, qd, qdd, prm):
        return ca.mtimes(self.mass_matrix(q, prm), qdd) + self.bias(q, qd, prm)

    # ---- kinematics (SPEC §3) -------------------------------------------
    def fk(self, q, prm):
        return self.points(q, prm)[2]

    def jacobian(self, q, prm):
        return ca.jacobian(self.fk(q, prm), q)

    def fk_vel(self, q, qd, prm):
        return ca.mtimes(self.jacobian(q, prm), qd)

    def jdot_qd(self, q, qd, prm):
        """Jdot(q, qd) qd, the velocity-product part of the tip acceleration."""
        return ca.jtimes(self.fk_vel(q, qd, prm), q, qd)

    def fk_acc(self, q, qd, qdd, prm):
        return ca.mtimes(self.jacobian(q, prm), qdd) + self.jdot_qd(q, qd, prm)

    def ik_vel(self, q, v, prm):
        return ca.solve(self.jacobian(q, prm), v)

    def ik_acc(self, q, qd, a, prm):
        return ca.solve(self.jacobian(q, prm), a - self.jdot_qd(q, qd, prm))

    def elbow_cos(self, pos, prm):
        """cos of the elbow angle that puts the tip at ``pos``: in (-1, 1) where ``pos`` is reachable,
        +-1 on the workspace boundary (the arm stretched or folded, where its Jacobian is singular)."""
        L1, L2 = prm["L1"], prm["L2"]
        return (pos[0] ** 2 + pos[1] ** 2 - L1**2 - L2**2) / (2 * L1 * L2)

    def ik(self, pos, branch, prm):
        """Robust closed form (SPEC §3): beta1 = phi + s acos(R1/rho), beta2 = phi - s acos(R2/rho).

        The caller must check reach (L1 - L2 <= rho <= L1 + L2) first.
        """
        L1, L2 = prm["L1"], prm["L2"]
        rho2 = pos[0] ** 2 + pos[1] ** 2
        rho = ca.sqrt(rho2)
        phi = ca.atan2(pos[1], pos[0])
        # (L1 - L2)(L1 + L2) instead of L1^2 - L2^2: no cancellation against rho^2 near the base
        d = (L1 - L2) * (L1 + L2)
        R1 = (rho2 + d) / (2 * L1)
        R2 = (rho2 - d) / (2 * L2)
        # clamp: on the workspace boundary rounding can push R/rho just past 1
        b1 = phi + branch * ca.acos(ca.fmin(1, ca.fmax(-1, R1 / rho)))
        b2 = phi - branch * ca.acos(ca.fmin(1, ca.fmax(-1, R2 / rho)))
        if self.coords == "absolute":
            return ca.vertcat(b1, b2)
        return ca.vertcat(b1, b2 - b1)

    def jv(self, q, prm):
        """Zhang's J_v (Eq. 10): tip acceleration = J qdd + J_v (qd1^2, qd2^2).

        Exists only where the tip position has no mixed second derivative
        (absolute angles); refused otherwise.
        """
        J = self.jacobian(q, prm)
        mixed = ca.jacobian(J[:, 0], q)[:, 1]  # structurally zero iff no coupling
        if mixed.nnz() != 0:
            raise RuntimeError("J_v form needs a position without mixed second derivatives")
        return ca.horzcat(ca.jacobian(J[:, 0], q)[:, 0], ca.jacobian(J[:, 1], q)[:, 1])


class ArmFunctions:
    """The arm's symbolic methods as ``casadi.Function`` calls, so they accept expressions.

    ``TwoLinkArm`` differentiates with respect to its q argument, which must
    therefore be a pure symbol; wrapping each method in a ``casadi.Function``
    and calling it on expressions inlines the same graph. Every method takes a
    parameter mapping ``prm`` whose arm entries may be expressions (a payload
    law m_p(t), for example).
    """

    #: joints, and the arm's parameter names without the payload's (the closed loops' arm entries)
    n = 2
    names = NAMES
    damping_names = ("C1", "C2")
    arm_names = tuple(n for n in NAMES if n not in ("m_p", "I_p"))

    def __init__(self, model: TwoLinkArm):
        p, prm = param_symbols()
        q, qd, qdd, v, a, tau = (ca.SX.sym(n, 2) for n in ("q", "qd", "qdd", "v", "a", "tau"))
        pos, branch = ca.SX.sym("pos", 2), ca.SX.sym("branch")
        self.model = model
        self._f = {
            "ik": ca.Function("ik", [pos, branch, p], [model.ik(pos, branch, prm)]),
            "ik_vel": ca.Function("ik_vel", [q, v, p], [model.ik_vel(q, v, prm)]),
            "ik_acc": ca.Function("ik_acc", [q, qd, a, p], [model.ik_acc(q, qd, a, prm)]),
            "fk": ca.Function("fk", [q, p], [model.fk(q, prm)]),
            "fk_vel": ca.Function("fk_vel", [q, qd, p], [model.fk_vel(q, qd, prm)]),
            "fk_acc": ca.Function("fk_acc", [q, qd, qdd, p], [model.fk_acc(q, qd, qdd, prm)]),
            "mass_matrix": ca.Function("M", [q, p], [model.mass_matrix(q, prm)]),
            "coriolis_vector": ca.Function("c", [q, qd, p], [model.coriolis_vector(q, qd, prm)]),
            "gravity": ca.Function("g", [q, p], [model.gravity(q, prm)]),
            "bias": ca.Function("h", [q, qd, p], [model.bias(q, qd, prm)]),
            "forward_dynamics": ca.Function("fd", [q, qd, tau, p], [model.forward_dynamics(q, qd, tau, prm)]),
        }

    def __getattr__(self, name):
        if name not in self.__dict__.get("_f", {}):
            raise AttributeError(name)
        return lambda *args: self._call(name, *args)

    def _call(self, name, *args):
        """The function ``name`` at ``args``, the last one the parameter mapping."""
        *xs, prm = args
        return self._f[name](*xs, ca.vertcat(*[prm[n] for n in self.names]))

    def elbow_cos(self, pos, prm):
        """cos of the elbow angle that puts the tip at ``pos`` (:meth:`TwoLinkArm.elbow_cos`)."""
        return self.model.elbow_cos(pos, prm)

    def tip(self, q, prm, ref):
        """The tip position the closed loops output beside the planned one of ``ref``: ``fk``, m."""
        return self.fk(q, prm)


def arm_functions(prefix: str, arm: TwoLinkArm, *, with_jv: bool = False) -> list[GenFunction]:
    """The arm's dynamics and kinematics as generated functions ``<prefix>_<quantity>``."""
    p, prm = param_symbols()
    q, qd, qdd = ca.SX.sym("q", 2), ca.SX.sym("qd", 2), ca.SX.sym("qdd", 2)
    tau, pos, v, a = ca.SX.sym("tau", 2), ca.SX.sym("pos", 2), ca.SX.sym("v", 2), ca.SX.sym("a", 2)
    branch, t, x = ca.SX.sym("branch"), ca.SX.sym("t"), ca.SX.sym("x", 4)
    T, V = arm.kinetic_energy(q, qd, prm), arm.potential_energy(q, prm)
    xdot = ca.vertcat(x[2:], arm.forward_dynamics(x[:2], x[2:], tau, prm))
    fd = arm.forward_dynamics(q, qd, tau, prm)

    table = [
        ("mass_matrix", [q, p], [arm.mass_matrix(q, prm)], ["M"], "M(q), kg*m^2"),
        (
            "coriolis_matrix",
            [q, qd, p],
            [arm.coriolis_matrix(q, qd, prm)],
            ["C"],
            "Christoffel Coriolis matrix C(q, qd), N*m*s/rad",
        ),
        ("gravity", [q, p], [arm.gravity(q, prm)], ["g"], "gravity torque dV/dq, N*m"),
        ("bias", [q, qd, p], [arm.bias(q, qd, prm)], ["h"], "Coriolis + gravity + damping h(q, qd), N*m"),
        (
            "forward_dynamics",
            [q, qd, tau, p],
            [arm.forward_dynamics(q, qd, tau, prm)],
            ["qdd"],
            "qdd = M^-1 (tau - h), rad/s^2",
        ),
        ("inverse_dynamics", [q, qd, qdd, p], [arm.inverse_dynamics(q, qd, qdd, prm)], ["tau"], "tau = M qdd + h, N*m"),
        (
            "forward_dynamics_jac",
            [q, qd, tau, p],
            [ca.jacobian(fd, q), ca.jacobian(fd, qd), ca.jacobian(fd, tau)],
            ["dqdd_dq", "dqdd_dqd", "dqdd_dtau"],
            "Jacobians of the forward dynamics: d qdd / d q (1/s^2), d qdd / d qd (1/s), d qdd / d tau = M^-1",
        ),
        ("energy", [q, qd, p], [T, V], ["T", "V"], "kinetic and potential energy, J"),
        ("rhs", [t, x, tau, p], [xdot], ["xdot"], "arm state derivative, x = (q, qd), u = joint torque"),
        ("rhs_jac_x", [t, x, tau, p], [ca.jacobian(xdot, x)], ["A"], "state Jacobian d xdot / d x of the arm rhs"),
        ("fk", [q, p], [arm.fk(q, prm)], ["pos"], "tip position, m"),
        ("jacobian", [q, p], [arm.jacobian(q, prm)], ["J"], "J_a = d fk / dq, m/rad"),
        ("fk_vel", [q, qd, p], [arm.fk_vel(q, qd, prm)], ["v"], "tip velocity, m/s"),
        ("fk_acc", [q, qd, qdd, p], [arm.fk_acc(q, qd, qdd, prm)], ["a"], "tip acceleration, m/s^2"),
        (
            "ik",
            [pos, branch, p],
            [arm.ik(pos, branch, prm)],
            ["q"],
            "inverse kinematics, elbow branch s = +1 or -1, rad",
        ),
        ("ik_vel", [q, v, p], [arm.ik_vel(q, v, prm)], ["qd"], "joint rates for a tip velocity, rad/s"),
        (
            "ik_acc",
            [q, qd, a, p],
            [arm.ik_acc(q, qd, a, prm)],
            ["qdd"],
            "joint accelerations for a tip acceleration, rad/s^2",
        ),
    ]
    if with_jv:
        table.append(("jv", [q, p], [arm.jv(q, prm)], ["Jv"], "Zhang's J_v (Eq. 10), m"))

    names_in = {
        id(q): "q",
        id(qd): "qd",
        id(qdd): "qdd",
        id(tau): "tau",
        id(pos): "pos",
        id(v): "v",
        id(a): "a",
        id(branch): "branch",
        id(t): "t",
        id(x): "x",
        id(p): "p",
    }
    out = []
    for quantity, ins, outs, onames, doc in table:
        inames = [names_in[id(s)] for s in ins]
        if quantity in ("rhs", "rhs_jac_x"):
            inames = ["t", "x", "u", "p"]
        f = ca.Function(f"{prefix}_{quantity}", ins, outs, inames, onames)
        out.append(GenFunction(f, NAMES, doc))
    return out
