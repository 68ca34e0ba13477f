"""Scenario closed loops: every arm x reference x controller, composed symbolically.

For a model prefix ``m``, reference ``r`` and controller ``c`` this emits

- ``m_r_c_rhs(t, x, u, p)``: the closed loop, u = T_d the joint disturbance torque
  (piecewise constant between integrator breakpoints);
- ``m_r_c_rhs_jac_x(t, x, u, p)``: its state Jacobian;
- ``m_r_c_outputs(t, x, u, p)``: q, q_dot, the actuator torque, the reference,
  the tip and its planned position, the payload;
- ``m_r_c_tracking_state(t, u, p)``: the state of exact tracking at t (zero
  error, the integral state balancing the loop), for controllers with
  integral action;
- ``m_r_reference(t, p)``: the planned motion alone;

and, for the drive-level PID, the same for formulation II (``m_r_drive_pid_x3_*``).

The parameter vector is the arm's (without m_p, I_p), then the payload law
m_p(t) = mp_mean + mp_amp sin(mp_w t + mp_phi), I_p = Ip_offset + Ip_factor m_p,
then the reference's, then the controller's parameters. As in Ngamsom's Eq. 1
the payload's time variation enters M and h only (no dm_p/dt momentum term).
"""

from __future__ import annotations

import casadi as ca

from codegen.models import arm
from codegen.models.controllers import CONTROLLERS, Controller, DrivePid
from codegen.models.references import REFERENCES, Reference
from codegen.models.spec import GenFunction, Param

#: arm parameters of the closed loops: the payload comes from the payload law instead
ARM_NAMES = tuple(n for n in arm.NAMES if n not in ("m_p", "I_p"))

PAYLOAD_PARAMS = (
    Param("mp_mean", "kg", "payload mass law m_p(t) = mp_mean + mp_amp sin(mp_w t + mp_phi): constant part",
          "nonnegative"),
    Param("mp_amp", "kg", "payload mass law: amplitude"),
    Param("mp_w", "rad/s", "payload mass law: angular frequency"),
    Param("mp_phi", "rad", "payload mass law: phase"),
    Param("Ip_offset", "kg*m^2", "payload inertia I_p = Ip_offset + Ip_factor m_p(t): constant part", "nonnegative"),
    Param("Ip_factor", "m^2", "payload inertia: factor on the payload mass", "nonnegative"),
)  # fmt: skip
PAYLOAD_NAMES = tuple(p.name for p in PAYLOAD_PARAMS)

#: every parameter the closed loops add to the arm's (for validation and documentation)
PARAMS: tuple[Param, ...] = tuple(
    {p.name: p for p in (*PAYLOAD_PARAMS, *(q for r in REFERENCES.values() for q in r.params),
                         *(q for c in CONTROLLERS.values() for q in c.params))}.values()
)  # fmt: skip


def payload_law(t, prm):
    """m_p(t) and I_p(t) of the payload law."""
    mp = prm["mp_mean"] + prm["mp_amp"] * ca.sin(prm["mp_w"] * t + prm["mp_phi"])
    return mp, prm["Ip_offset"] + prm["Ip_factor"] * mp


def _with_payload(prm: dict, mp, Ip) -> dict:
    out = {n: prm[n] for n in ARM_NAMES}
    out["m_p"], out["I_p"] = mp, Ip
    return out


def _kinematics(prm: dict) -> dict:
    """Parameters for kinematics (which never depend on the payload)."""
    return {**prm, "m_p": 0.0, "I_p": 0.0}


def _solve_affine(F, w):
    """w with F(w) = 0 for F affine in w (checked)."""
    A = ca.jacobian(F, w)
    if ca.depends_on(A, w):
        raise RuntimeError("closed-loop residual is not affine in the unknown")
    F0 = ca.substitute(F, w, ca.SX.zeros(w.sparsity()))
    return ca.solve(A, -F0)


class Context:
    """Everything a control law may use at one instant (error layout)."""

    def __init__(self, t, x, u, prm, armf: arm.ArmFunctions, ref: Reference):
        self.t, self.x, self.u, self.prm, self.armf = t, x, u, prm, armf
        self.xi, self.e, self.ed = x[0:2], x[2:4], x[4:6]
        mp, Ip = payload_law(t, prm)
        self.mp, self.Ip = mp, Ip
        self.plant = _with_payload(prm, mp, Ip)
        self.P, self.Pd, self.Pdd, self.q_d, self.qd_d, self.qdd_d = ref.motion(t, _kinematics(prm), armf)
        self.q, self.qd = self.q_d - self.e, self.qd_d - self.ed

    def estimate(self) -> dict:
        """Arm parameters of the internal model (estimated payload)."""
        p = self.prm
        mp_hat = p["est_exact"] * self.mp + (1 - p["est_exact"]) * p["mp_hat"]
        return _with_payload(p, mp_hat, p["Ip_offset"] + p["Ip_factor"] * mp_hat)

    def inverse_model(self, v):
        """M_hat(q) v + h_hat(q, q_dot) with the estimated payload."""
        est = self.estimate()
        return ca.mtimes(self.armf.mass_matrix(self.q, est), v) + self.armf.bias(self.q, self.qd, est)


def _state_names(coords: tuple[str, str], layout: str) -> list[str]:
    c1, c2 = coords
    if layout == "error":
        return ["int_e1", "int_e2", "e1", "e2", "e1_dot", "e2_dot"]
    third = ["z1", "z2"] if layout == "joint" else [f"{c1}_ddot", f"{c2}_ddot"]
    return [c1, c2, f"{c1}_dot", f"{c2}_dot", *third]


class _Builder:
    """Collects the functions of one model's closed loops."""

    def __init__(self, prefix: str, model: arm.TwoLinkArm, coords):
        self.prefix, self.armf, self.coords = prefix, arm.ArmFunctions(model), coords
        self.t, self.x, self.u = ca.SX.sym("t"), ca.SX.sym("x", 6), ca.SX.sym("u", 2)
        self.out: list[GenFunction] = []

    def symbols(self, names):
        p = ca.SX.sym("p", len(names))
        return p, {n: p[i] for i, n in enumerate(names)}

    def add(self, name, ins, outs, names_in, names_out, params, doc, meta=None):
        f = ca.Function(f"{self.prefix}_{name}", ins, ca.cse(list(outs)), names_in, names_out)
        self.out.append(GenFunction(f, tuple(params), doc, meta or {}))

    def reference(self, ref: Reference):
        names = ARM_NAMES + tuple(q.name for q in ref.params)
        p, prm = self.symbols(names)
        outs = ref.motion(self.t, _kinematics(prm), self.armf)
        self.add(f"{ref.name}_reference", [self.t, p], outs, ["t", "p"],
                 ["P", "P_dot", "P_ddot", "q_d", "q_d_dot", "q_d_ddot"], names,
                 f"planned motion '{ref.name}': tip path (m, m/s, m/s^2) and joint motion "
                 "(rad, rad/s, rad/s^2)")  # fmt: skip

    def loop(self, ref: Reference, ctrl: Controller):
        names = ARM_NAMES + PAYLOAD_NAMES + tuple(q.name for q in ref.params) + tuple(q.name for q in ctrl.params)
        p, prm = self.symbols(names)
        if isinstance(ctrl, DrivePid):
            self._drive(ref, ctrl, p, prm, names)
        else:
            self._error_layout(ref, ctrl, p, prm, names)

    def _emit(self, stem, ref, ctrl, layout, formulation, p, names, xdot, outputs, tracking, doc):
        t, x, u = self.t, self.x, self.u
        io = ["t", "x", "u", "p"]
        meta = {
            "closed_loop": {
                "reference": ref.name,
                "controller": ctrl.name,
                "formulation": formulation,
                "state": layout,
                "state_names": _state_names(self.coords, layout),
                "cartesian": ref.cartesian,
                "jac_x": f"{self.prefix}_{stem}_rhs_jac_x",
                "outputs": f"{self.prefix}_{stem}_outputs",
                "tracking_state": f"{self.prefix}_{stem}_tracking_state" if tracking is not None else None,
                "reference_function": f"{self.prefix}_{ref.name}_reference",
            }
        }
        self.add(
            f"{stem}_rhs",
            [t, x, u, p],
            [xdot],
            io,
            ["xdot"],
            names,
            f"closed loop: {doc}; reference '{ref.name}'; u = T_d (N*m)",
            meta,
        )
        self.add(
            f"{stem}_rhs_jac_x",
            [t, x, u, p],
            [ca.jacobian(xdot, x)],
            io,
            ["A"],
            names,
            f"state Jacobian d xdot / d x of {self.prefix}_{stem}_rhs",
        )
        self.add(f"{stem}_outputs", [t, x, u, p], list(outputs), io,
                 ["q", "qd", "tau", "q_ref", "qd_ref", "tip", "tip_ref", "payload"], names,
                 f"signals of {self.prefix}_{stem}_rhs: q (rad), q_dot (rad/s), actuator torque (N*m), "
                 "reference (rad, rad/s), tip and planned tip (m), payload (kg, kg*m^2)")  # fmt: skip
        if tracking is not None:
            self.add(f"{stem}_tracking_state", [t, u, p], [tracking], ["t", "u", "p"], ["x"], names,
                     f"state of exact tracking of {self.prefix}_{stem}_rhs at t (zero error)")  # fmt: skip

    def _error_layout(self, ref, ctrl, p, prm, names):
        t, x, u, A = self.t, self.x, self.u, self.armf
        c = Context(t, x, u, prm, A, ref)
        tau = ctrl.torque(c)
        qdd = A.forward_dynamics(c.q, c.qd, tau + u, c.plant)
        xdot = ca.vertcat(x[2:4], c.ed, c.qdd_d - qdd)
        outputs = (c.q, c.qd, tau, c.q_d, c.qd_d, A.fk(c.q, c.plant), c.P, ca.vertcat(c.mp, c.Ip))
        tracking = None
        if ctrl.integral:
            xi = ca.SX.sym("xi", 2)
            c0 = Context(t, ca.vertcat(xi, ca.SX.zeros(4)), u, prm, A, ref)
            F = c0.qdd_d - A.forward_dynamics(c0.q, c0.qd, ctrl.torque(c0) + u, c0.plant)
            tracking = ca.vertcat(_solve_affine(F, xi), ca.SX.zeros(4))
        self._emit(f"{ref.name}_{ctrl.name}", ref, ctrl, "error", None, p, names, xdot, outputs, tracking, ctrl.doc)

    def _drive(self, ref, ctrl, p, prm, names):
        t, x, u, A = self.t, self.x, self.u, self.armf
        mp, Ip = payload_law(t, prm)
        plant = _with_payload(prm, mp, Ip)
        P, _, _, q_d, qd_d, qdd_d = ref.motion(t, _kinematics(prm), A)
        r = prm["r"]
        KP, KI, KD = (ca.vertcat(prm[g + "1"], prm[g + "2"]) for g in ("KP", "KI", "KD"))

        def coupling_torque(q, qd, qdd):
            M = A.mass_matrix(q, plant)
            off = M - ca.diag(ca.diag(M))
            inertial = ca.mtimes(off, qdd) + A.coriolis_vector(q, qd, plant)
            return prm["coupling"] * inertial + A.gravity(q, plant)

        def residual(q, qd, qdd, z):
            """J_eff q_ddot + B_eff q_dot + r^2 (d - T_d) - (K_P e + K_D e_dot + K_I z)."""
            J = prm["J_m"] + r**2 * ca.diag(A.mass_matrix(q, plant))
            B = ca.vertcat(prm["B_m1"], prm["B_m2"]) + r**2 * ca.vertcat(prm["C1"], prm["C2"])
            e, ed = q_d - q, qd_d - qd
            d = coupling_torque(q, qd, qdd)
            return J * qdd + B * qd + r**2 * (d - u) - (KP * e + KD * ed + KI * z)

        b, bd, third = x[0:2], x[2:4], x[4:6]
        w = ca.SX.sym("w", 2)
        tip = A.fk(b, plant)
        payload = ca.vertcat(mp, Ip)

        # formulation I: x = (q, q_dot, z), z_dot = e
        bdd = _solve_affine(residual(b, bd, w, third), w)
        f1 = ca.vertcat(bd, bdd, q_d - b)
        V1 = (KP * (q_d - b) + KD * (qd_d - bd) + KI * third) / r
        zs = ca.SX.sym("z", 2)
        z_star = _solve_affine(residual(q_d, qd_d, qdd_d, zs), zs)
        self._emit(f"{ref.name}_drive_pid", ref, ctrl, "joint", "I", p, names, f1,
                   (b, bd, V1, q_d, qd_d, tip, P, payload), ca.vertcat(q_d, qd_d, z_star), ctrl.doc)  # fmt: skip

        # formulation II (Eq. 36): the total time derivative of the residual along the motion,
        # x = (q, q_dot, q_ddot); z enters only as -K_I z, so its rate -K_I e replaces it.
        jerk = ca.SX.sym("jerk", 2)
        F = residual(b, bd, third, zs)
        y = ca.vertcat(t, b, bd, third, zs)
        ydot = ca.vertcat(1, bd, third, jerk, q_d - b)
        Fdot = ca.jtimes(F, y, ydot)
        if ca.depends_on(Fdot, zs):
            raise RuntimeError("formulation II must not depend on the integral state")
        f2 = ca.vertcat(bd, third, _solve_affine(Fdot, jerk))
        # motor torque from the residual: r V = K_P e + K_D e_dot + K_I z = J q_ddot + B q_dot + r^2 (d - T_d)
        V2 = (residual(b, bd, third, ca.SX.zeros(2)) + KP * (q_d - b) + KD * (qd_d - bd)) / r
        self._emit(f"{ref.name}_drive_pid_x3", ref, ctrl, "joint_accel", "II", p, names, f2,
                   (b, bd, V2, q_d, qd_d, tip, P, payload), ca.vertcat(q_d, qd_d, qdd_d),
                   ctrl.doc + " (formulation II, Eq. 36)")  # fmt: skip


def closed_loop_functions(prefix: str, model: arm.TwoLinkArm, coords) -> list[GenFunction]:
    """Every reference and closed loop of one model."""
    b = _Builder(prefix, model, coords)
    for ref in REFERENCES.values():
        b.reference(ref)
        for ctrl in CONTROLLERS.values():
            b.loop(ref, ctrl)
    return b.out
