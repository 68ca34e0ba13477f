"""Control laws for the scenario closed loops, as symbolic blocks.

Two state layouts, declared per controller and recorded in the manifest:

- ``error``: x = (int e, e, e_dot) with e = q_d - q (Ngamsom's Eq. 2-4); the
  law gives the joint torque T_c and the arm is M(q, m_p(t)) q_ddot + h = T_c + T_d.
- ``joint``: x = (q, q_dot, z), z = int e (Zhang's formulation I), or
  ``joint_accel``: x = (q, q_dot, q_ddot) (formulation II, Eq. 36). Only the
  drive-level PID uses them; its plant is the arm behind a gear (see
  :class:`DrivePid`).

The internal model of sliding mode, computed torque and the PID's model
feed-forward uses the arm's own link parameters with an estimated payload
m_hat(t) = est_exact m_p(t) + (1 - est_exact) mp_hat (est_exact is 1 for the
plant's own payload, 0 for a constant estimate mp_hat, which is 0 for the
payload-free nominal model).
"""

from __future__ import annotations

import casadi as ca

from .spec import Param


def k_names(n: int = 2) -> tuple[str, ...]:
    """The PID gain K (n x 3n) as p entries, row-major (T_c = -K x): K11..K26 for two joints,
    K1_1..Kn_3n beyond (the digits of two joints run together)."""
    if n == 2:
        return tuple(f"K{i}{j}" for i in (1, 2) for j in range(1, 7))
    return tuple(f"K{i}_{j}" for i in range(1, n + 1) for j in range(1, 3 * n + 1))


def per_joint(stems, n: int) -> tuple[Param, ...]:
    """Parameters ``<stem><k>`` for k = 1..n, stem by stem: ``stems`` of (stem, unit, doc[, domain])."""
    return tuple(Param(f"{s[0]}{k}", s[1], f"{s[2]}, joint {k}", *s[3:]) for s in stems for k in range(1, n + 1))


def joint_vector(prm: dict, stem: str, n: int):
    """The n-vector of the parameters ``<stem>1`` .. ``<stem>n``."""
    return ca.vertcat(*[prm[f"{stem}{k}"] for k in range(1, n + 1)])


#: the PID gain K (2 x 6) of the two-joint arms
K_NAMES = k_names(2)

ESTIMATE_PARAMS = (
    Param("est_exact", "1", "1: the internal model uses the plant's payload m_p(t); 0: the constant mp_hat"),
    Param("mp_hat", "kg", "payload mass of the internal model when est_exact = 0", "nonnegative"),
)


class Controller:
    """A control law on the error layout of an arm of n joints: ``torque(ctx)`` -> T_c (n,)."""

    name: str
    #: the law's parameters for its n joints (:meth:`_params`)
    params: tuple[Param, ...]
    #: the layout of the closed-loop state (see the module docstring)
    state: str = "error"
    #: True when the integral state enters the torque (an exact-tracking state exists)
    integral: bool = True
    #: True for the kinds generated ahead of time (``make generate``); the others are derived and
    #: compiled when a scenario first needs them
    shipped: bool = True
    doc: str

    def __init__(self, n: int = 2):
        self.n = n
        self.params = self._params(n)
        self.doc = type(self).doc.format(n=n, m=3 * n)  # the sizes a law's doc names

    def _params(self, n: int) -> tuple[Param, ...]:
        return ()

    def torque(self, ctx):
        raise NotImplementedError


class Pid(Controller):
    name = "pid"
    doc = "PID with a full {n} x {m} gain, T_c = -K (int e, e, e_dot)"

    def _params(self, n):
        return tuple(Param(k, "N*m/rad (per state unit)", f"PID gain entry {k} of K (T_c = -K x)") for k in k_names(n))

    def torque(self, ctx):
        n = self.n
        K = ca.reshape(ca.vertcat(*[ctx.prm[k] for k in k_names(n)]), 3 * n, n).T
        return -ca.mtimes(K, ctx.x)


class SlidingMode(Controller):
    name = "smc"
    integral = False
    doc = "sliding mode, s = e_dot + lambda e, boundary layer phi, model-based equivalent control"

    def _params(self, n):
        return ESTIMATE_PARAMS + per_joint((("lam", "1/s", "sliding surface slope", "positive"),
                                            ("ksm", "rad/s^2", "switching gain", "nonnegative")), n) + (
            Param("phi", "rad/s", "boundary-layer width", "positive"),)

    def torque(self, ctx):
        p = ctx.prm
        lam, ks = joint_vector(p, "lam", self.n), joint_vector(p, "ksm", self.n)
        s = ctx.ed + lam * ctx.e
        sat = ca.fmin(1, ca.fmax(-1, s / p["phi"]))
        v = ctx.qdd_d + lam * ctx.ed + ks * sat
        return ctx.inverse_model(v)


class ComputedTorque(Controller):
    name = "ctc"
    doc = "computed torque with a PID outer loop, T_c = M_hat (q_d_ddot + Kd e_dot + Kp e + Ki int e) + h_hat"

    def _params(self, n):
        return ESTIMATE_PARAMS + per_joint((("kp", "1/s^2", "outer-loop P gain"), ("kd", "1/s", "outer-loop D gain"),
                                            ("ki", "1/s^3", "outer-loop I gain")), n)

    def torque(self, ctx):
        g = {k: joint_vector(ctx.prm, k, self.n) for k in ("kp", "kd", "ki")}
        v = ctx.qdd_d + g["kd"] * ctx.ed + g["kp"] * ctx.e + g["ki"] * ctx.xi
        return ctx.inverse_model(v)


def feedforward_params(n: int) -> tuple[Param, ...]:
    """The model feed-forward of ``pid_ff``: its kind and the per-joint velocity and acceleration gains."""
    return (
        Param("ff_id", "1", "feed-forward: 1 the inverse dynamics M_hat(q_d) q_d_ddot + h_hat(q_d, q_d_dot); 0 "
              "the gravity g_hat(q_d) alone"),
        *per_joint((("kvff", "N*m*s/rad", "velocity feed-forward gain on q_d_dot"),
                    ("kaff", "N*m*s^2/rad", "acceleration feed-forward gain on q_d_ddot")), n),
    )


class PidFeedForward(Pid):
    """The PID of :class:`Pid` plus a feed-forward evaluated on the reference alone.

    T_c = T_ff - K x with T_ff = M_hat(q_d) q_d_ddot + h_hat(q_d, q_d_dot) (``ff_id`` = 1) or
    g_hat(q_d) (``ff_id`` = 0), plus K_v q_d_dot + K_a q_d_ddot per joint; the hats are the
    internal model's (the estimated payload). T_ff depends on t only, so a digital controller
    evaluates it at the sample instant, and the integral's anti-windup sees the PID's K_I.
    """

    name = "pid_ff"
    shipped = False
    doc = ("PID with model feed-forward, T_c = T_ff - K (int e, e, e_dot), T_ff = M_hat(q_d) q_d_ddot "
           "+ h_hat(q_d, q_d_dot) or g_hat(q_d), plus K_v q_d_dot + K_a q_d_ddot")

    def _params(self, n):
        return super()._params(n) + ESTIMATE_PARAMS + feedforward_params(n)

    def feedforward(self, ctx):
        """T_ff (n,) of the reference at ctx.t."""
        p, est, A = ctx.prm, ctx.estimate(), ctx.armf
        inverse = ca.mtimes(A.mass_matrix(ctx.q_d, est), ctx.qdd_d) + A.bias(ctx.q_d, ctx.qd_d, est)
        model = p["ff_id"] * inverse + (1 - p["ff_id"]) * A.gravity(ctx.q_d, est)
        kv, ka = (joint_vector(p, g, self.n) for g in ("kvff", "kaff"))
        return model + kv * ctx.qd_d + ka * ctx.qdd_d

    def torque(self, ctx):
        return self.feedforward(ctx) + super().torque(ctx)


class NoControl(Controller):
    name = "none"
    integral = False
    doc = "no control, T_c = 0"

    def torque(self, ctx):
        return ca.SX.zeros(self.n)


class DrivePid(Controller):
    """Zhang's drive-level PID (SPEC §4, Eq. 24-28) on the arm behind a gear.

    Per joint, in the arm's coordinates: J_eff,k(q) q_ddot_k + B_eff,k q_dot_k
    + r^2 (d_k - T_d,k) = K_P e + K_D e_dot + K_I z with J_eff,k = J_m + r^2 M_kk(q)
    (constant in absolute link angles), B_eff,k = B_m,k + r^2 C_k and d_k the
    coupling torque: the arm's inverse dynamics without its own M_kk q_ddot_k
    and without damping, whose inertial and velocity terms are scaled by
    ``coupling``. The motor torque is V = u / r.
    """

    name = "drive_pid"
    state = "joint"
    doc = "drive-level PID (Zhang Eq. 24-28), J_eff q_ddot + B_eff q_dot + r^2 d = K_P e + K_D e_dot + K_I z"

    def _params(self, n):
        return (
            Param("J_m", "kg*m^2", "rotor inertia of the (shared) motor", "nonnegative"),
            Param("r", "1", "gear ratio, q = r theta_motor", "positive"),
            *(Param(f"B_m{k}", "N*m*s/rad", f"drive damping joint {k} (motor side, link-scaled)", "nonnegative")
              for k in range(1, n + 1)),
            *per_joint((("KP", "N*m/rad", "PID gain KP"), ("KI", "N*m/(rad*s)", "PID gain KI"),
                        ("KD", "N*m*s/rad", "PID gain KD")), n),
            Param("coupling", "1", "1: coupled links; 0: the coupling torques' inertial and velocity terms off"),
        )


class Custom(Controller):
    """A user's law, traced in CasADi by ``scarapid.controllers.custom`` and carried as data.

    ``law`` is the trace: ``{"id", "name", "n", "params", "calls", "function", "integral"}`` with
    ``function`` a serialised ``casadi.Function`` of (t, q, q_dot, q_d, q_d_dot, q_d_ddot, int e,
    the law's parameters, then the result of each model call) returning (T_c, then the arguments of
    each model call); ``calls`` names each call's model function (``mass_matrix``, ``bias``,
    ``gravity``), evaluated here on the internal model (the estimated payload, as ``ctc``'s). The
    arguments depend on the inputs alone (the trace checks it), so they are evaluated first and the
    torque after, with the calls' results in place.
    """

    name = "custom"  # the kind; each law's instance is named by its trace's id
    shipped = False
    doc = "custom law"

    def __init__(self, n: int, law: dict):
        if law["n"] != n:
            raise ValueError(f"the custom law {law['name']!r} was traced for {law['n']} joints, not {n}")
        self.law, self.name = law, law["id"]
        self.integral = bool(law["integral"])
        super().__init__(n)
        self.doc = f"custom law {law['name']!r}"

    def _params(self, n):
        return ESTIMATE_PARAMS + tuple(Param(f"law_{k}", "", f"parameter {k!r} of the custom law {self.law['name']!r}")
                                       for k in self.law["params"])

    def torque(self, ctx):
        f = ca.Function.deserialize(self.law["function"])
        n, p = self.n, ctx.prm
        base = [ctx.t, ctx.q, ctx.qd, ctx.q_d, ctx.qd_d, ctx.qdd_d, ctx.xi,
                ca.vertcat(*[p[f"law_{k}"] for k in self.law["params"]])]
        k0 = len(base)
        args = f(*base, *[ca.SX.zeros(f.sparsity_in(k0 + i)) for i in range(len(self.law["calls"]))])[1:]
        est, A = ctx.estimate(), ctx.armf
        results = []
        for call, a in zip(self.law["calls"], args):
            if call == "mass_matrix":
                results.append(A.mass_matrix(a[:n], est))
            elif call == "bias":
                results.append(A.bias(a[:n], a[n:2 * n], est))
            elif call == "gravity":
                results.append(A.gravity(a[:n], est))
            else:
                raise ValueError(f"custom law {self.law['name']!r}: unknown model call {call!r}")
        return f(*base, *results)[0]


KINDS: tuple[type[Controller], ...] = (Pid, SlidingMode, ComputedTorque, NoControl, DrivePid, PidFeedForward)


def controllers(n: int = 2, custom: dict | None = None) -> dict[str, Controller]:
    """Every control law, for an arm of n joints, by name; with ``custom`` (a trace: :class:`Custom`) that law too."""
    out = {c.name: c(n) for c in KINDS}
    if custom is not None:
        law = Custom(n, custom)
        out[law.name] = law
    return out


#: the control laws of the two-joint arms
CONTROLLERS: dict[str, Controller] = controllers(2)
