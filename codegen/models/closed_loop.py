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

from . import arm
from .controllers import Controller, DrivePid, controllers, joint_vector, per_joint
from .references import InputReference, Reference, references
from .spec import GenFunction, Param

#: arm parameters of the closed loops (of the two-joint arms): the payload comes from the payload law instead
ARM_NAMES = tuple(n for n in arm.NAMES if n not in ("m_p", "I_p"))

PAYLOAD_PARAMS = (
    Param("mp_mean", "kg", "payload mass law m_p(t) = mp_mean + mp_amp sin(mp_w t + mp_phi): constant part",
          "nonnegative"),
    Param("mp_amp", "kg", "payload mass law: amplitude"),
    Param("mp_w", "rad/s", "payload mass law: angular frequency"),
    Param("mp_phi", "rad", "payload mass law: phase"),
    Param("Ip_offset", "kg*m^2", "payload inertia I_p = Ip_offset + Ip_factor m_p(t): constant part", "nonnegative"),
    Param("Ip_factor", "m^2", "payload inertia: factor on the payload mass", "nonnegative"),
)
PAYLOAD_NAMES = tuple(p.name for p in PAYLOAD_PARAMS)



def actuator_params(n: int) -> tuple[Param, ...]:
    """The actuator: a symmetric torque limit per joint (0 = none) and anti-windup of the integral state."""
    return (
        Param("tau_lim1", "N*m", "torque limit joint 1 (0: none); the motor torque for the drive-level PID",
              "nonnegative"),
        *(Param(f"tau_lim{k}", "N*m", f"torque limit joint {k} (0: none)", "nonnegative") for k in range(2, n + 1)),
        Param("aw_mode", "1", "anti-windup: 0 none, 1 clamp (conditional integration), 2 back-calculation"),
        Param("aw_gain", "1/s", "back-calculation gain", "nonnegative"),
    )


def friction_params(n: int) -> tuple[Param, ...]:
    """Joint friction in the plant: T_f = -(F_c + F_s exp(-(qd/v_s)^2)) tanh(qd/eps_f)."""
    return (
        *(Param(f"Fc{k}", "N*m", f"Coulomb friction joint {k}", "nonnegative") for k in range(1, n + 1)),
        *per_joint((("Fs", "N*m", "Stribeck friction above Coulomb at rest", "nonnegative"),), n),
        Param("v_s", "rad/s", "Stribeck velocity", "positive"),
        Param("eps_f", "rad/s", "width of the smooth sign tanh(qd/eps_f)", "positive"),
    )


def digital_params(n: int) -> tuple[Param, ...]:
    """The digital controller: sampling, delay, discretisation, sensor and rate limit."""
    return (
        Param("Ts", "s", "sample time", "positive"),
        Param("delay", "1", "0: torque applied at its sample; 1: at the next sample"),
        Param("disc", "1",
              "discretisation of the integral and derivative: 0 forward Euler, 1 backward Euler, 2 Tustin"),
        Param("Tf", "s", "derivative filter time constant (0: none)", "nonnegative"),
        *(Param(f"enc{k}", "1", f"encoder counts per revolution joint {k} (0: no quantisation)", "nonnegative")
          for k in range(1, n + 1)),
        Param("sigma_n", "rad", "standard deviation of the angle measurement noise", "nonnegative"),
        *(Param(f"rate_lim{k}", "N*m/s", f"torque rate limit joint {k} (0: none)", "nonnegative")
          for k in range(1, n + 1)),
    )


def _names(params) -> tuple[str, ...]:
    return tuple(p.name for p in params)


#: the actuator, friction and digital parameters of the two-joint arms
ACTUATOR_PARAMS, FRICTION_PARAMS, DIGITAL_PARAMS = actuator_params(2), friction_params(2), digital_params(2)
ACTUATOR_NAMES, FRICTION_NAMES, DIGITAL_NAMES = _names(ACTUATOR_PARAMS), _names(FRICTION_PARAMS), _names(DIGITAL_PARAMS)


def shipped_loops() -> tuple[tuple[str, str], ...]:
    """The (reference, controller) pairs generated ahead of time: every shipped reference with every
    shipped controller. The other kinds are derived when a scenario first needs them."""
    return tuple((r.name, c.name) for r in references().values() if r.shipped
                 for c in controllers().values() if c.shipped)


def loop_kinds(loops=None, n: int = 2, custom=None) -> tuple[list[Reference], list[tuple[Reference, Controller]]]:
    """The references and the (reference, controller) pairs of ``loops`` (names; default: shipped),
    for an arm of n joints (``custom``: the trace of a user's law, whose name is its ``id``)."""
    refs, ctrls = references(n), controllers(n, custom)
    pairs = []
    for r, c in (shipped_loops() if loops is None else loops):
        if r not in refs or c not in ctrls:
            raise ValueError(f"no reference {r!r} or controller {c!r}; references: {', '.join(refs)}, "
                             f"controllers: {', '.join(ctrls)}")
        pairs.append((refs[r], ctrls[c]))
    used = list({id(r): r for r, _ in pairs}.values())
    return used, pairs


def loop_params(loops=None, n: int = 2, custom=None) -> tuple[Param, ...]:
    """Every parameter the closed loops of ``loops`` add to the arm's (for validation and documentation)."""
    refs, pairs = loop_kinds(loops, n, custom)
    ctrls = list({id(c): c for _, c in pairs}.values())
    return tuple(
        {p.name: p for p in (*PAYLOAD_PARAMS, *(q for r in refs for q in r.params),
                             *(q for c in ctrls for q in c.params), *actuator_params(n),
                             *friction_params(n), *digital_params(n))}.values()
    )


#: every parameter the shipped closed loops add to the arm's (for validation and documentation)
PARAMS: tuple[Param, ...] = loop_params()
#: the memory of a digital controller: held torque, integral, last measurement, last velocity estimate,
#: last error, the command waiting for the next sample (delay = 1)
MEMORY = ("tau", "xi", "y_prev", "v_prev", "e_prev", "tau_next")


def friction(qd, prm):
    """Joint friction torque (N*m): smooth Coulomb plus Stribeck, opposing the joint rates."""
    n = qd.numel()
    Fc, Fs = joint_vector(prm, "Fc", n), joint_vector(prm, "Fs", n)
    return -(Fc + Fs * ca.exp(-((qd / prm["v_s"]) ** 2))) * ca.tanh(qd / prm["eps_f"])


def saturate(tau, prm):
    """(tau limited to +-tau_lim where tau_lim > 0, saturation flags); exactly +-tau_lim when saturated."""
    lim = joint_vector(prm, "tau_lim", tau.numel())
    sat = ca.logic_and(lim > 0, ca.fabs(tau) > lim)
    return ca.if_else(sat, ca.sign(tau) * lim, tau), sat


def anti_windup(rate, tau_cmd, tau, sat, d, prm):
    """The integral's rate with anti-windup: ``rate`` is its plain rate, d = d tau_cmd / d xi per joint.

    Clamp: no integration on a joint saturated in the direction the integral pushes; back-calculation:
    rate + k_b (tau - tau_cmd) / d.
    """
    clamp = ca.if_else(ca.logic_and(sat, d * rate * tau_cmd > 0), 0, rate)
    back = ca.if_else(d != 0, rate + prm["aw_gain"] * (tau - tau_cmd) / d, rate)
    return ca.if_else(prm["aw_mode"] == 1, clamp, ca.if_else(prm["aw_mode"] == 2, back, rate))


def _diag_jacobian(f, x):
    return ca.diag(ca.jacobian(f, x))


def tau_next_limit(tau_prev, tau, step):
    """tau moved from tau_prev by at most +-step (a rate limit over one sample)."""
    return tau_prev + ca.fmin(step, ca.fmax(-step, tau - tau_prev))


def payload_law(t, prm):
    """m_p(t) and I_p(t) of the payload law."""
    mp = prm["mp_mean"] + prm["mp_amp"] * ca.sin(prm["mp_w"] * t + prm["mp_phi"])
    return mp, prm["Ip_offset"] + prm["Ip_factor"] * mp


def _with_payload(prm: dict, mp, Ip, names) -> dict:
    out = {n: prm[n] for n in names}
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
        n = armf.n
        self.xi, self.e, self.ed = x[0:n], x[n:2 * n], x[2 * n:3 * n]
        mp, Ip = payload_law(t, prm)
        self.mp, self.Ip = mp, Ip
        self.plant = _with_payload(prm, mp, Ip, armf.arm_names)
        self.P, self.Pd, self.Pdd, self.q_d, self.qd_d, self.qdd_d = ref.motion(t, _kinematics(prm), armf)
        self.q, self.qd = self.q_d - self.e, self.qd_d - self.ed

    def estimate(self) -> dict:
        """Arm parameters of the internal model (estimated payload)."""
        p = self.prm
        mp_hat = p["est_exact"] * self.mp + (1 - p["est_exact"]) * p["mp_hat"]
        return _with_payload(p, mp_hat, p["Ip_offset"] + p["Ip_factor"] * mp_hat, self.armf.arm_names)

    def inverse_model(self, v):
        """M_hat(q) v + h_hat(q, q_dot) with the estimated payload."""
        est = self.estimate()
        return ca.mtimes(self.armf.mass_matrix(self.q, est), v) + self.armf.bias(self.q, self.qd, est)


def _state_names(coords: tuple[str, ...], layout: str) -> list[str]:
    ks = range(1, len(coords) + 1)
    if layout == "error":
        return [*(f"int_e{k}" for k in ks), *(f"e{k}" for k in ks), *(f"e{k}_dot" for k in ks)]
    third = [f"z{k}" for k in ks] if layout == "joint" else [f"{c}_ddot" for c in coords]
    return [*coords, *(f"{c}_dot" for c in coords), *third]


class _Builder:
    """Collects the functions of one model's closed loops."""

    def __init__(self, prefix: str, model, coords):
        armf = arm.ArmFunctions(model) if isinstance(model, arm.TwoLinkArm) else model
        self.prefix, self.armf, self.coords = prefix, armf, tuple(coords)
        self.n = n = armf.n
        self.arm_names = armf.arm_names
        self.actuator_names = _names(actuator_params(n))
        self.friction_names = _names(friction_params(n))
        self.digital_names = _names(digital_params(n))
        self.t, self.x, self.u = ca.SX.sym("t"), ca.SX.sym("x", 3 * n), ca.SX.sym("u", n)
        self.out: list[GenFunction] = []
        self.domain = None

    def symbols(self, names, ref: Reference):
        """The parameter vector of ``names`` and its entries; the functions added next lie in the
        physical domain of ``ref`` over these parameters (:meth:`Reference.domain`)."""
        p = ca.SX.sym("p", len(names))
        prm = {n: p[i] for i, n in enumerate(names)}
        self.domain = ref.domain(self.t, _kinematics(prm), self.armf)
        return p, prm

    def add(self, name, ins, outs, names_in, names_out, params, doc, meta=None):
        f = ca.Function(f"{self.prefix}_{name}", ins, ca.cse(list(outs)), names_in, names_out)
        domain = None if self.domain is None else ca.Function(
            f"{self.prefix}_{name}_domain", ins, [self.domain], names_in, ["margin"])
        self.out.append(GenFunction(f, tuple(params), doc, meta or {}, domain))

    def reference(self, ref: Reference):
        names = self.arm_names + tuple(q.name for q in ref.params)
        p, prm = self.symbols(names, ref)
        outs = ref.motion(self.t, _kinematics(prm), self.armf)
        self.add(f"{ref.name}_reference", [self.t, p], outs, ["t", "p"],
                 ["P", "P_dot", "P_ddot", "q_d", "q_d_dot", "q_d_ddot"], names,
                 f"planned motion '{ref.name}': tip path (m, m/s, m/s^2) and joint motion "
                 "(rad, rad/s, rad/s^2)")

    def loop(self, ref: Reference, ctrl: Controller):
        names = (self.arm_names + PAYLOAD_NAMES + tuple(q.name for q in ref.params)
                 + tuple(q.name for q in ctrl.params) + self.actuator_names + self.friction_names)
        p, prm = self.symbols(names, ref)
        if isinstance(ctrl, DrivePid):
            self._drive(ref, ctrl, p, prm, names)
        else:
            self._error_layout(ref, ctrl, p, prm, names)
        names = names + self.digital_names
        p, prm = self.symbols(names, ref)
        self._digital(ref, ctrl, p, prm, names)

    # ---- digital controllers ---------------------------------------------------------------------
    def _digital(self, ref, ctrl, p, prm, names):
        """The sampled loop: the plant's ODE between samples, the controller's update at each sample.

        State X = (q, q_dot, memory): between samples only the plant moves (the torque is held);
        at a sample instant the jump map measures (noise, quantisation), runs the controller step
        and holds the new torque. u = (T_d (n), angle noise in standard deviations (n), 1 at a
        sample instant and 0 at other breakpoints).
        """
        t, A, n = self.t, self.armf, self.n
        nm = len(MEMORY) * n
        X, u = ca.SX.sym("X", 2 * n + nm), ca.SX.sym("u", 2 * n + 1)
        q, qd, mem = X[0:n], X[n:2 * n], X[2 * n:]
        mp, Ip = payload_law(t, prm)
        plant = _with_payload(prm, mp, Ip, self.arm_names)
        drive = isinstance(ctrl, DrivePid)

        # plant between samples: the held torque (the motor torque for the drive-level PID)
        tau_held, Td = mem[0:n], u[0:n]
        if drive:
            r = prm["r"]
            M = A.mass_matrix(q, plant)
            J = prm["J_m"] + r**2 * ca.diag(M)
            B = joint_vector(prm, "B_m", 2) + r**2 * ca.vertcat(*[prm[c] for c in A.damping_names])
            w = ca.SX.sym("w", 2)
            off = M - ca.diag(ca.diag(M))
            d = prm["coupling"] * (ca.mtimes(off, w) + A.coriolis_vector(q, qd, plant)) + A.gravity(q, plant)
            F = J * w + B * qd + r**2 * (d - Td - friction(qd, prm)) - r * tau_held
            qdd = _solve_affine(F, w)
        else:
            qdd = A.forward_dynamics(q, qd, tau_held + Td + friction(qd, prm), plant)
        Xdot = ca.vertcat(qd, qdd, ca.SX.zeros(nm))

        # the controller step: (t, y, memory, p) -> (held torque, memory)
        y_in, m_in = ca.SX.sym("y", n), ca.SX.sym("m", nm)
        tau_out, m_out = self._step(ref, ctrl, t, y_in, m_in, prm)
        stem = f"{ref.name}_{ctrl.name}_digital"
        self.add(f"{stem}_step", [t, y_in, m_in, p], [tau_out, m_out], ["t", "y", "m", "p"], ["tau", "m_next"], names,
                 f"digital controller '{ctrl.name}' on reference '{ref.name}': one sample; y = measured angles "
                 "(rad), m = (held torque, integral, last measurement, last velocity estimate, last error, "
                 "delayed torque); returns the torque to hold (N*m) and the new memory")

        # the jump map at a sample instant: measure, step; identity at other breakpoints
        two_pi = 2 * ca.pi
        enc = joint_vector(prm, "enc", n)
        noisy = q + prm["sigma_n"] * u[n:2 * n]
        y = ca.if_else(enc > 0, ca.floor(noisy * enc / two_pi + 0.5) * (two_pi / ca.fmax(enc, 1)), noisy)
        _, m_new = self._step(ref, ctrl, t, y, mem, prm)
        X_plus = ca.if_else(u[2 * n] > 0, ca.vertcat(q, qd, m_new), X)

        P, _, _, q_d, qd_d, _ = ref.motion(t, _kinematics(prm), A)
        outputs = (q, qd, tau_held, q_d, qd_d, A.tip(q, plant, ref), P, ca.vertcat(mp, Ip), mem[2 * n:3 * n])
        state_names = [*self.coords, *(f"{c}_dot" for c in self.coords)] + [
            f"{m}{k}" for m in MEMORY for k in range(1, n + 1)
        ]
        io = ["t", "x", "u", "p"]
        meta = {
            "closed_loop": {
                "reference": ref.name,
                "controller": ctrl.name,
                "formulation": "I" if drive else None,
                "digital": True,
                "state": "digital",
                "state_names": state_names,
                "cartesian": ref.cartesian,
                "jac_x": f"{self.prefix}_{stem}_rhs_jac_x",
                "outputs": f"{self.prefix}_{stem}_outputs",
                "jump": f"{self.prefix}_{stem}_jump",
                "step": f"{self.prefix}_{stem}_step",
                "tracking_state": None,
                "reference_function": f"{self.prefix}_{ref.name}_reference",
            }
        }
        self.add(f"{stem}_rhs", [t, X, u, p], [Xdot], io, ["xdot"], names,
                 f"sampled closed loop ({ctrl.doc}, digital) between samples: the plant with the held torque; "
                 f"u = (T_d (N*m), noise ({n}), sample flag)", meta)
        self.add(f"{stem}_rhs_jac_x", [t, X, u, p], [ca.jacobian(Xdot, X)], io, ["A"], names,
                 f"state Jacobian of {self.prefix}_{stem}_rhs")
        self.add(f"{stem}_jump", [t, X, u, p], [X_plus], io, ["x_plus"], names,
                 f"state after the sample instant t of {self.prefix}_{stem}_rhs (measurement and controller step)")
        self.add(f"{stem}_outputs", [t, X, u, p], list(outputs), io,
                 ["q", "qd", "tau", "q_ref", "qd_ref", "tip", "tip_ref", "payload", "q_meas"], names,
                 f"signals of {self.prefix}_{stem}_rhs (as the continuous loop's, and the last measured angles)")

    def reference_input_step(self, ctrl: Controller):
        """``<prefix>_<ctrl>_ref_step(t, y, m, r, p)``: the digital controller step of :meth:`_digital`
        on the reference given as the input r = (q_ref, qd_ref, qdd_ref) (:class:`InputReference`).

        Its parameters are the digital loop's without a reference's. Not part of the model's C
        (``codegen/export.py`` emits it as an exported kernel only).
        """
        n = self.n
        names = (self.arm_names + PAYLOAD_NAMES + tuple(q.name for q in ctrl.params) + self.actuator_names
                 + self.friction_names + self.digital_names)
        y_in, m_in, r = ca.SX.sym("y", n), ca.SX.sym("m", len(MEMORY) * n), ca.SX.sym("r", 3 * n)
        ref = InputReference(r)
        p, prm = self.symbols(names, ref)
        tau_out, m_out = self._step(ref, ctrl, self.t, y_in, m_in, prm)
        self.add(f"{ctrl.name}_ref_step", [self.t, y_in, m_in, r, p], [tau_out, m_out],
                 ["t", "y", "m", "r", "p"], ["tau", "m_next"], names,
                 f"digital controller '{ctrl.name}' on a reference given as an input: one sample; y = measured "
                 "angles (rad), m = the memory of the scenario's step, r = (q_ref (rad), qd_ref (rad/s), "
                 "qdd_ref (rad/s^2)); returns the torque to hold (N*m) and the new memory")

    def _step(self, ref, ctrl, t, y, m, prm):
        """One sample of the digital controller: measured angles y and memory m -> (held torque, memory)."""
        A, n = self.armf, self.n
        tau_prev, xi, y_prev, v_prev, e_prev, tau_next = (m[n * i : n * i + n] for i in range(len(MEMORY)))
        Ts, Tf, disc = prm["Ts"], prm["Tf"], prm["disc"]
        _, _, _, q_d, qd_d, _ = ref.motion(t, _kinematics(prm), A)
        e = q_d - y
        dy = y - y_prev
        # the velocity estimate: s/(Tf s + 1) discretised; Tf = 0 is the plain difference
        v = ca.if_else(disc == 0, (1 - Ts / ca.fmax(Tf, Ts)) * v_prev + dy / ca.fmax(Tf, Ts),
              ca.if_else(disc == 1, (Tf * v_prev + dy) / (Tf + Ts),
                         ((2 * Tf - Ts) * v_prev + 2 * dy) / (2 * Tf + Ts)))
        ed = qd_d - v
        # the integral of e: 1/s discretised
        step = ca.if_else(disc == 0, Ts * e_prev, ca.if_else(disc == 1, Ts * e, Ts * (e + e_prev) / 2))
        xi_s = ca.SX.sym("xi_s", n)
        if isinstance(ctrl, DrivePid):
            KP, KI, KD = (joint_vector(prm, g, n) for g in ("KP", "KI", "KD"))
            law = (KP * e + KD * ed + KI * xi_s) / prm["r"]
        else:
            c = Context(t, ca.vertcat(xi_s, e, ed), ca.SX.zeros(n), prm, A, ref)
            law = ctrl.torque(c)
        tau_cmd = ca.substitute(law, xi_s, xi + step)
        d = ca.substitute(_diag_jacobian(law, xi_s), xi_s, xi + step)
        tau_sat, sat = saturate(tau_cmd, prm)
        clamp = ca.logic_and(sat, d * step * tau_cmd > 0)
        back = ca.if_else(d != 0, prm["aw_gain"] * Ts * (tau_sat - tau_cmd) / d, 0)
        xi_new = ca.if_else(prm["aw_mode"] == 1, ca.if_else(clamp, xi, xi + step),
                            ca.if_else(prm["aw_mode"] == 2, xi + step + back, xi + step))
        tau_cmd = ca.substitute(law, xi_s, xi_new)  # the torque of the integral kept
        tau_sat, _ = saturate(tau_cmd, prm)
        rate = joint_vector(prm, "rate_lim", n) * Ts
        limited = ca.if_else(rate > 0, tau_next_limit(tau_prev, tau_sat, rate), tau_sat)
        held = ca.if_else(prm["delay"] > 0, tau_next, limited)
        queued = ca.if_else(prm["delay"] > 0, limited, ca.SX.zeros(n))
        return held, ca.vertcat(held, xi_new, y, v, e, queued)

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
                 "reference (rad, rad/s), tip and planned tip (m), payload (kg, kg*m^2)")
        if tracking is not None:
            self.add(f"{stem}_tracking_state", [t, u, p], [tracking], ["t", "u", "p"], ["x"], names,
                     f"state of exact tracking of {self.prefix}_{stem}_rhs at t (zero error)")

    def _error_layout(self, ref, ctrl, p, prm, names):
        t, x, u, A, n = self.t, self.x, self.u, self.armf, self.n
        c = Context(t, x, u, prm, A, ref)
        tau_cmd = ctrl.torque(c)
        tau, sat = saturate(tau_cmd, prm)
        qdd = A.forward_dynamics(c.q, c.qd, tau + u + friction(c.qd, prm), c.plant)
        xi_dot = anti_windup(x[n:2 * n], tau_cmd, tau, sat, _diag_jacobian(tau_cmd, x[0:n]), prm)
        xdot = ca.vertcat(xi_dot, c.ed, c.qdd_d - qdd)
        outputs = (c.q, c.qd, tau, c.q_d, c.qd_d, A.tip(c.q, c.plant, ref), c.P, ca.vertcat(c.mp, c.Ip))
        tracking = None
        if ctrl.integral:
            xi = ca.SX.sym("xi", n)
            c0 = Context(t, ca.vertcat(xi, ca.SX.zeros(2 * n)), u, prm, A, ref)
            F = c0.qdd_d - A.forward_dynamics(c0.q, c0.qd, ctrl.torque(c0) + u, c0.plant)
            tracking = ca.vertcat(_solve_affine(F, xi), ca.SX.zeros(2 * n))
        self._emit(f"{ref.name}_{ctrl.name}", ref, ctrl, "error", None, p, names, xdot, outputs, tracking, ctrl.doc)

    def _drive(self, ref, ctrl, p, prm, names):
        if self.n != 2:
            raise ValueError("the drive-level PID is derived for the two-joint arms only")
        t, x, u, A = self.t, self.x, self.u, self.armf
        mp, Ip = payload_law(t, prm)
        plant = _with_payload(prm, mp, Ip, self.arm_names)
        P, _, _, q_d, qd_d, qdd_d = ref.motion(t, _kinematics(prm), A)
        r = prm["r"]
        KP, KI, KD = (ca.vertcat(prm[g + "1"], prm[g + "2"]) for g in ("KP", "KI", "KD"))

        def coupling_torque(q, qd, qdd):
            M = A.mass_matrix(q, plant)
            off = M - ca.diag(ca.diag(M))
            inertial = ca.mtimes(off, qdd) + A.coriolis_vector(q, qd, plant)
            return prm["coupling"] * inertial + A.gravity(q, plant)

        def command(q, qd, z):
            """The PID's output u = K_P e + K_D e_dot + K_I z and its value after the motor's torque limit."""
            u_cmd = KP * (q_d - q) + KD * (qd_d - qd) + KI * z
            V, sat = saturate(u_cmd / r, prm)
            return u_cmd, ca.if_else(sat, r * V, u_cmd), sat

        def residual(q, qd, qdd, z, limited=True):
            """J_eff q_ddot + B_eff q_dot + r^2 (d - T_d - T_f) - u with u the (limited) PID output."""
            J = prm["J_m"] + r**2 * ca.diag(A.mass_matrix(q, plant))
            B = joint_vector(prm, "B_m", 2) + r**2 * ca.vertcat(*[prm[c] for c in A.damping_names])
            d = coupling_torque(q, qd, qdd)
            u_cmd, u_sat, _ = command(q, qd, z)
            return J * qdd + B * qd + r**2 * (d - u - friction(qd, prm)) - (u_sat if limited else u_cmd)

        b, bd, third = x[0:2], x[2:4], x[4:6]
        w = ca.SX.sym("w", 2)
        tip = A.tip(b, plant, ref)
        payload = ca.vertcat(mp, Ip)

        # formulation I: x = (q, q_dot, z), z_dot = e (with anti-windup)
        bdd = _solve_affine(residual(b, bd, w, third), w)
        u_cmd, u_sat, sat = command(b, bd, third)
        z_dot = anti_windup(q_d - b, u_cmd / r, ca.if_else(sat, u_sat / r, u_cmd / r), sat, KI / r, prm)
        f1 = ca.vertcat(bd, bdd, z_dot)
        V1 = ca.if_else(sat, u_sat / r, u_cmd / r)
        zs = ca.SX.sym("z", 2)
        z_star = _solve_affine(residual(q_d, qd_d, qdd_d, zs, limited=False), zs)
        self._emit(f"{ref.name}_drive_pid", ref, ctrl, "joint", "I", p, names, f1,
                   (b, bd, V1, q_d, qd_d, tip, P, payload), ca.vertcat(q_d, qd_d, z_star), ctrl.doc)

        # formulation II (Eq. 36): the total time derivative of the residual along the motion,
        # x = (q, q_dot, q_ddot); z enters only as -K_I z, so its rate -K_I e replaces it.
        jerk = ca.SX.sym("jerk", 2)
        F = residual(b, bd, third, zs, limited=False)  # formulation II differentiates the law: no limit
        y = ca.vertcat(t, b, bd, third, zs)
        ydot = ca.vertcat(1, bd, third, jerk, q_d - b)
        Fdot = ca.jtimes(F, y, ydot)
        if ca.depends_on(Fdot, zs):
            raise RuntimeError("formulation II must not depend on the integral state")
        f2 = ca.vertcat(bd, third, _solve_affine(Fdot, jerk))
        # motor torque from the residual: r V = K_P e + K_D e_dot + K_I z = J q_ddot + B q_dot + r^2 (d - T_d)
        V2 = (residual(b, bd, third, ca.SX.zeros(2), limited=False) + KP * (q_d - b) + KD * (qd_d - bd)) / r
        self._emit(f"{ref.name}_drive_pid_x3", ref, ctrl, "joint_accel", "II", p, names, f2,
                   (b, bd, V2, q_d, qd_d, tip, P, payload), ca.vertcat(q_d, qd_d, qdd_d),
                   ctrl.doc + " (formulation II, Eq. 36)")


def closed_loop_functions(prefix: str, model, coords, loops=None, custom=None) -> list[GenFunction]:
    """The references and closed loops of one model: a two-joint ``arm.TwoLinkArm``, or the arm
    functions of any arm (``.n``, ``.arm_names`` and the methods of :class:`arm.ArmFunctions`, as
    :class:`codegen.models.chain.ChainFunctions`); ``loops`` names the (reference, controller)
    pairs (default: :func:`shipped_loops`); ``custom``: the trace of a user's law (:class:`Custom`)."""
    b = _Builder(prefix, model, coords)
    refs, pairs = loop_kinds(loops, b.n, custom)
    for ref in refs:
        b.reference(ref)
        for r, ctrl in pairs:
            if r is ref:
                b.loop(ref, ctrl)
    return b.out


def reference_input_steps(prefix: str, model, coords, names) -> list[GenFunction]:
    """The digital controller steps of ``controllers`` (names) on a reference given as an input,
    ``<prefix>_<controller>_ref_step(t, y, m, r, p)`` (:meth:`_Builder.reference_input_step`): for
    ``scarapid export``, never part of the model's C."""
    b = _Builder(prefix, model, coords)
    laws = controllers(b.n)
    for c in names:
        if c not in laws:
            raise ValueError(f"no controller {c!r}; controllers: {', '.join(laws)}")
        b.reference_input_step(laws[c])
    return b.out
