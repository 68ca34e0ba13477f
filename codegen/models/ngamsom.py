"""Ngamsom's load-varying SCARA (SPEC §5): the arm in relative joint angles q.

L2 is not printed in the paper; 0.30 m reproduces its matrices. The payload
defaults to zero; the Python layer sets I_p = c_p m_p (c_p = 0.005 m^2) when
only m_p is given.

Besides the arm functions, ``build()`` derives the tracking-error dynamics of
SPEC §5 with the references r = (sin t, cos t) and the payload law
m_p(t) = k_mp (sin t + 1), I_p = c_p m_p substituted symbolically:

* e = r - q, state x = (int e1, int e2, e1, e2, e1_dot, e2_dot);
* ``ngamsom_error_lin(t, mp, p)``: A(t, m_p) and B(t, m_p) of Eq. 4, rows 5-6
  the Jacobian of the error acceleration at e = e_dot = 0, T = 0, with t and
  the payload mass as independent inputs (the bounds vary them separately);
* ``ngamsom_perturbation(t, u, p)``: w(t) = f_bar + g_bar T_d (u = T_d);
* ``ngamsom_floquet_rhs``: the state-transition matrix of the linearised loop
  x_dot = (A(t, m_p(t)) - B(t, m_p(t)) K) x, for the monodromy matrix.

The nonlinear closed loops (PID T_c = -K x, sliding mode, computed torque) are
the scenario closed loops of :mod:`codegen.models.closed_loop`
(``ngamsom_sinusoid_<controller>_rhs``), which the ``ngamsom-case1/2`` presets use.

As in the paper (Eq. 1) the payload's time variation enters M(q, m_p(t)) and
C only; the momentum term dm_p/dt is not modelled.

In every error-dynamics function the entries m_p and I_p of the arm block of
``p`` are unused: the payload comes from the input ``mp`` or the law above.
"""

from __future__ import annotations

from functools import partial

import casadi as ca

from . import arm
from .closed_loop import closed_loop_functions, loop_params, reference_input_steps
from .spec import Derived, GenFunction, ModelSpec, Param

CP = 0.005  # m^2, payload shape factor I_p = CP * m_p

#: the PID gain K (2 x 6) as p entries, row-major: K11..K16, K21..K26
K_NAMES = tuple(f"K{i}{j}" for i in (1, 2) for j in range(1, 7))
LOAD_NAMES = ("k_mp", "c_p")


def reference(t):
    """r(t) = (sin t, cos t) and its first two derivatives."""
    r = ca.vertcat(ca.sin(t), ca.cos(t))
    return r, ca.vertcat(ca.cos(t), -ca.sin(t)), -r


def with_payload(prm: dict, mp, cp) -> dict:
    out = dict(prm)
    out["m_p"] = mp
    out["I_p"] = cp * mp
    return out


def at(expr_of, q, qd):
    """Evaluate ``expr_of(qs, qds)`` (which differentiates with respect to its
    symbolic arguments) and substitute the expressions q, qd afterwards."""
    qs, qds = ca.SX.sym("qs", 2), ca.SX.sym("qds", 2)
    return ca.substitute(expr_of(qs, qds), ca.vertcat(qs, qds), ca.vertcat(q, qd))


def error_accel(a: arm.TwoLinkArm, t, e, ed, tau, prm):
    """e_ddot = r_ddot - q_ddot(q = r - e, q_dot = r_dot - e_dot, tau)."""
    r, rd, rdd = reference(t)
    return rdd - at(lambda q, qd: a.forward_dynamics(q, qd, tau, prm), r - e, rd - ed)


def _payload_law(t, prm):
    return prm["k_mp"] * (ca.sin(t) + 1)


def error_functions() -> list[GenFunction]:
    a = arm.TwoLinkArm("relative")
    p_arm, prm_arm = arm.param_symbols()
    t, mp = ca.SX.sym("t"), ca.SX.sym("mp")
    u = ca.SX.sym("u", 2)
    out = []

    def fn(name, ins, outs, onames, extra, doc, prm_extra):
        p = ca.vertcat(p_arm, prm_extra)
        f = ca.Function(f"ngamsom_{name}", list(ins.values()) + [p], outs, list(ins.keys()) + ["p"], onames)
        out.append(GenFunction(f, arm.NAMES + extra, doc))

    # ---- linearisation A(t, m_p), B(t, m_p) --------------------------------
    cp = ca.SX.sym("c_p")
    prm = with_payload(prm_arm, mp, cp)
    ev, edv, tau = ca.SX.sym("ev", 2), ca.SX.sym("edv", 2), ca.SX.sym("tau", 2)
    edd = error_accel(a, t, ev, edv, tau, prm)
    dev = ca.vertcat(ev, edv, tau)
    J = ca.substitute(ca.jacobian(edd, dev), dev, ca.DM.zeros(6))
    A = ca.SX.zeros(6, 6)
    A[0:4, 2:6] = ca.SX.eye(4)
    A[4:6, 2:6] = J[:, 0:4]
    B = ca.SX.zeros(6, 2)
    B[4:6, :] = J[:, 4:6]
    fn(
        "error_lin",
        {"t": t, "mp": mp},
        [A, B],
        ["A", "B"],
        ("c_p",),
        "A(t, m_p), B(t, m_p) of the linearised error dynamics (Eq. 4); m_p, I_p of p unused",
        cp,
    )

    # ---- payload law and the perturbation w(t) ------------------------------
    load = ca.SX.sym("load", 2)
    prm_l = dict(prm_arm, k_mp=load[0], c_p=load[1])
    prm_t = with_payload(prm_l, _payload_law(t, prm_l), load[1])
    w = ca.vertcat(ca.SX.zeros(4), error_accel(a, t, ca.DM.zeros(2), ca.DM.zeros(2), u, prm_t))
    fn(
        "perturbation",
        {"t": t, "u": u},
        [w],
        ["w"],
        LOAD_NAMES,
        "w(t) = f_bar + g_bar T_d at the origin, m_p(t) = k_mp (sin t + 1); u = T_d",
        load,
    )
    k = ca.SX.sym("K", 12)
    K = ca.reshape(k, 6, 2).T  # row-major entries -> 2 x 6

    # ---- Floquet: state-transition matrix of the linearised PID loop ------------
    phi = ca.SX.sym("Phi", 36)
    Af = ca.substitute(A, ca.vertcat(mp, cp), ca.vertcat(_payload_law(t, prm_l), load[1]))
    Bf = ca.substitute(B, ca.vertcat(mp, cp), ca.vertcat(_payload_law(t, prm_l), load[1]))
    Acl = Af - ca.mtimes(Bf, K)
    dphi = ca.reshape(ca.mtimes(Acl, ca.reshape(phi, 6, 6)), 36, 1)
    fn(
        "floquet_rhs",
        {"t": t, "x": phi},
        [dphi],
        ["Phi_dot"],
        LOAD_NAMES + K_NAMES,
        "d/dt vec(Phi) = (A(t, m_p(t)) - B(t, m_p(t)) K) Phi, column-major",
        ca.vertcat(load, k),
    )
    return out


COORDINATES = (("q1", "rad"), ("q2", "rad"))


def build(prefix: str = "ngamsom", loops=None, arm_functions: bool = True, custom=None):
    """Every function of the model (``loops`` None: the shipped closed loops and the error dynamics),
    or, for a family built at run time under ``prefix``, the arm and the closed loops of ``loops``:
    (reference, controller) name pairs; ``arm_functions`` False: the closed loops and their references
    only (a scenario's loop built on demand); ``custom``: the trace of a user's law in ``loops``."""
    relative = arm.TwoLinkArm("relative")
    return (
        (arm.arm_functions(prefix, relative) if arm_functions else [])
        + (error_functions() if loops is None else [])
        + closed_loop_functions(prefix, relative, tuple(c for c, _ in COORDINATES), loops, custom)
    )


def export_steps(prefix: str, controllers) -> list:
    """The digital controller steps of ``controllers`` on a reference given as an input, in the
    model's relative angles (for ``scarapid export``: not part of the model's C)."""
    return reference_input_steps(prefix, arm.TwoLinkArm("relative"), tuple(c for c, _ in COORDINATES), controllers)


def spec(prefix: str = "ngamsom", loops=None, arm_functions: bool = True, custom=None) -> ModelSpec:
    """The model under the C prefix ``prefix`` (``MODEL`` is ``spec()``); ``loops``, ``arm_functions`` and
    ``custom`` as :func:`build`."""
    return ModelSpec(
        name=prefix,
        doc="load-varying SCARA, relative joint angles q (Ngamsom)",
        source=__file__,
        angles="relative",
        coordinates=COORDINATES,
        params=arm.PARAMS,
        presets={
            "default": {
                "L1": 0.3,
                "L2": 0.30,
                "Lc1": 0.178,
                "Lc2": 0.2,
                "m1": 2.61,
                "m2": 3.45,
                "I1": 0.198,
                "I2": 0.184,
                "m_p": 0.0,
                "I_p": 0.0,
                "C1": 0.0,
                "C2": 0.0,
                "g_plane": 0.0,
            }
        },
        derived={"default": (Derived("I_p", CP, ("m_p",), "payload shape factor c_p = 0.005 m^2 (Ngamsom §4)"),)},
        build=partial(build, prefix, loops, arm_functions, custom),
        reference_input_steps=partial(export_steps, prefix),
        extra_params=loop_params(loops, custom=custom)
        + (
            Param("k_mp", "kg", "payload law m_p(t) = k_mp (sin t + 1) of the error dynamics", "nonnegative"),
            Param("c_p", "m^2", "payload shape factor, I_p = c_p m_p", "nonnegative"),
        ),
    )


MODEL = spec()
