"""Zhang's Adept 550 (SPEC §4): the arm in absolute angles beta, uniform rods.

Presets: ``physical`` (I = m L^2/12, no gravity; the default) and ``paper``
(the paper's 7/12 coefficient, i.e. I = m L^2/3, and in-plane gravity 9.81).
Link lengths are Adept's public data; masses are assumptions (SPEC §4).

Besides the arm functions, ``build()`` derives the PID closed loop of SPEC §4
with the planned reference inside the generated code (no callback):

- the Cartesian path: linear segments with parabolic blends, all axes sharing
  t_f and t_b (so the tip moves along the straight line from start to end),
  at rest before 0 and after t_f;
- the desired joint motion beta^d, beta_dot^d, beta_ddot^d through the arm's
  symbolic inverse kinematics and its velocity/acceleration maps (Eq. 35);
- formulation (I), states (beta, beta_dot, z) with z_dot = beta^d - beta;
- formulation (II) (Eq. 36), states X = (beta, beta_dot, beta_ddot): the total
  time derivative of (I)'s residual, taken by CasADi, not typed in;
- the tip tracking error e = P(t) - FK(beta) and the Jacobian of (I).

The coupling torque d_k of link k is the arm's inverse dynamics without its own
D_kk beta_ddot_k and without damping (damping sits in B_eff): off-diagonal
inertia, Coriolis/centrifugal and gravity terms. The parameter ``coupling``
scales the inertial and velocity terms (1 = the model, 0 = decoupled joints).
"""

from __future__ import annotations

import casadi as ca

from codegen.models import arm
from codegen.models.closed_loop import PARAMS as CL_EXTRA_PARAMS
from codegen.models.closed_loop import closed_loop_functions
from codegen.models.spec import Derived, GenFunction, ModelSpec

L1, L2 = 0.300, 0.250
M1, M2, M3 = 10.0, 5.0, 2.0  # assumed: the paper prints no masses

#: drive, PID and path parameters after the 13 arm parameters (SI units)
LOOP_PARAMS = (
    "J_eff1", "J_eff2",  # effective inertia, link side (J_m + r^2 D_kk), kg*m^2
    "B_eff1", "B_eff2",  # effective damping, N*m*s/rad
    "r",                 # gear ratio beta = r theta_m
    "KP1", "KP2", "KI1", "KI2", "KD1", "KD2",
    "x_o", "y_o", "x_f", "y_f",  # path start and end, m
    "t_f", "t_b",        # move time and blend time, s
    "branch",            # elbow branch s = +1 or -1
    "coupling",          # 1: coupled links (SPEC §4 I); 0: coupling terms off
)
CL_PARAMS = arm.NAMES + LOOP_PARAMS


def _preset(rod_factor: float, g: float) -> dict[str, float]:
    return {
        "L1": L1, "L2": L2, "Lc1": L1 / 2, "Lc2": L2 / 2, "m1": M1, "m2": M2,
        "I1": rod_factor * M1 * L1**2, "I2": rod_factor * M2 * L2**2,
        "m_p": M3, "I_p": 0.0, "C1": 0.0, "C2": 0.0, "g_plane": g,
    }


def path_profile(t, t_f, t_b):
    """Normalised blend profile s(t), s_dot, s_ddot: 0 -> 1 over [0, t_f].

    Per axis the SPEC §4 position is x_o + (x_f - x_o) s(t) with cruise speed
    v = |x_f - x_o| / (t_f - t_b) and blend acceleration a = v / t_b.
    """
    v = 1.0 / (t_f - t_b)
    a = v / t_b
    tr = t_f - t
    s = ca.if_else(t < 0, 0,
        ca.if_else(t < t_b, 0.5 * a * t**2,
        ca.if_else(t < t_f - t_b, v * (t - 0.5 * t_b),
        ca.if_else(t <= t_f, 1 - 0.5 * a * tr**2, 1))))
    sd = ca.if_else(t < 0, 0,
         ca.if_else(t < t_b, a * t,
         ca.if_else(t < t_f - t_b, v,
         ca.if_else(t <= t_f, a * tr, 0))))
    sdd = ca.if_else(t < 0, 0,
          ca.if_else(t < t_b, a,
          ca.if_else(t < t_f - t_b, 0,
          ca.if_else(t <= t_f, -a, 0))))
    return s, sd, sdd


class _Arm:
    """The arm's symbolic methods as functions, so they accept expressions.

    ``TwoLinkArm`` differentiates with respect to its q argument, which must
    therefore be a pure symbol; wrapping each method in a ``casadi.Function``
    and calling it on expressions inlines the same graph.
    """

    def __init__(self, model: arm.TwoLinkArm):
        p, prm = arm.param_symbols()
        q, qd, qdd, v, a = (ca.SX.sym(n, 2) for n in ("q", "qd", "qdd", "v", "a"))
        pos, branch = ca.SX.sym("pos", 2), ca.SX.sym("branch")
        self.model = model
        self._f = {
            "ik": ca.Function("ik", [pos, branch, p], [model.ik(pos, branch, prm)]),
            "ik_vel": ca.Function("ik_vel", [q, v, p], [model.ik_vel(q, v, prm)]),
            "ik_acc": ca.Function("ik_acc", [q, qd, a, p], [model.ik_acc(q, qd, a, prm)]),
            "fk": ca.Function("fk", [q, p], [model.fk(q, prm)]),
            "mass_matrix": ca.Function("M", [q, p], [model.mass_matrix(q, prm)]),
            "coriolis_vector": ca.Function("c", [q, qd, p], [model.coriolis_vector(q, qd, prm)]),
            "gravity": ca.Function("g", [q, p], [model.gravity(q, prm)]),
        }

    def __getattr__(self, name):
        f = self._f[name]

        def call(*args):
            *xs, prm = args
            return f(*xs, ca.vertcat(*[prm[n] for n in arm.NAMES]))

        return call


def reference(t, prm, model: _Arm):
    """Tip path P, P_dot, P_ddot and desired joint motion (Eq. 35) at time t."""
    po = ca.vertcat(prm["x_o"], prm["y_o"])
    d = ca.vertcat(prm["x_f"], prm["y_f"]) - po
    s, sd, sdd = path_profile(t, prm["t_f"], prm["t_b"])
    P, Pd, Pdd = po + s * d, sd * d, sdd * d
    bd = model.ik(P, prm["branch"], prm)
    bdd = model.ik_vel(bd, Pd, prm)
    bddd = model.ik_acc(bd, bdd, Pdd, prm)
    return P, Pd, Pdd, bd, bdd, bddd


def coupling_torque(model: _Arm, b, bd, bdd, prm):
    """d(beta, beta_dot, beta_ddot): inverse dynamics minus D_kk beta_ddot_k and damping."""
    M = model.mass_matrix(b, prm)
    off = M - ca.diag(ca.diag(M))
    inertial = ca.mtimes(off, bdd) + model.coriolis_vector(b, bd, prm)
    return prm["coupling"] * inertial + model.gravity(b, prm)


def residual(model, t, b, bd, bdd, z, prm):
    """Formulation (I) residual: J beta_ddot + B beta_dot + r^2 d - (K_P e + K_D e_dot + K_I z)."""
    _, _, _, ref, ref_d, _ = reference(t, prm, model)
    e, ed = ref - b, ref_d - bd
    J = ca.vertcat(prm["J_eff1"], prm["J_eff2"])
    B = ca.vertcat(prm["B_eff1"], prm["B_eff2"])
    KP = ca.vertcat(prm["KP1"], prm["KP2"])
    KI = ca.vertcat(prm["KI1"], prm["KI2"])
    KD = ca.vertcat(prm["KD1"], prm["KD2"])
    d = coupling_torque(model, b, bd, bdd, prm)
    return J * bdd + B * bd + prm["r"] ** 2 * d - (KP * e + KD * ed + KI * z)


def _solve_affine(F, w):
    """w with F(w) = 0 for F affine in w (checked)."""
    A = ca.jacobian(F, w)
    if ca.depends_on(A, w):
        raise RuntimeError("closed-loop residual is not affine in the highest derivative")
    F0 = ca.substitute(F, w, ca.SX.zeros(w.sparsity()))
    return ca.solve(A, -F0)


def _function(name, ins, outs, names_in, names_out):
    """A casadi.Function with common subexpressions eliminated (shorter C)."""
    return ca.Function(name, ins, ca.cse(list(outs)), names_in, names_out)


def old_closed_loop_functions(absolute: arm.TwoLinkArm) -> list[GenFunction]:
    model = _Arm(absolute)
    p = ca.SX.sym("p", len(CL_PARAMS))
    prm = {n: p[i] for i, n in enumerate(CL_PARAMS)}
    t = ca.SX.sym("t")
    x = ca.SX.sym("x", 6)
    b, bd, third = x[0:2], x[2:4], x[4:6]
    w = ca.SX.sym("w", 2)  # the unknown highest derivative

    # (I): states (beta, beta_dot, z), z_dot = e
    _, _, _, ref, ref_d, ref_dd = reference(t, prm, model)
    bdd = _solve_affine(residual(model, t, b, bd, w, third, prm), w)
    f1 = ca.vertcat(bd, bdd, ref - b)

    # (II): total time derivative of the residual along the motion, states (beta, beta_dot, beta_ddot).
    # z enters the residual only as -K_I z, so its rate -K_I e replaces it and z drops out.
    zs, jerk = ca.SX.sym("z", 2), ca.SX.sym("jerk", 2)
    F = residual(model, t, b, bd, third, zs, prm)
    y = ca.vertcat(t, b, bd, third, zs)
    ydot = ca.vertcat(1, bd, third, jerk, ref - b)
    Fdot = ca.jtimes(F, y, ydot)
    if ca.depends_on(Fdot, zs):
        raise RuntimeError("formulation II must not depend on the integral state")
    f2 = ca.vertcat(bd, third, _solve_affine(Fdot, jerk))

    P, Pd, Pdd, _, _, _ = reference(t, prm, model)
    err = P - model.fk(b, prm)
    jac = ca.jacobian(f1, x)
    names = ("t", "x", "p")
    P_ = CL_PARAMS
    return [
        GenFunction(_function("zhang_reference", [t, p], [P, Pd, Pdd, ref, ref_d, ref_dd],
                                ["t", "p"], ["P", "P_dot", "P_ddot", "beta_d", "beta_d_dot", "beta_d_ddot"]),
                    P_, "planned tip path (m, m/s, m/s^2) and desired link motion (rad, rad/s, rad/s^2)"),
        GenFunction(_function("zhang_closed_loop_rhs", [t, x, p], [f1], names, ["xdot"]),
                    P_, "PID closed loop (I), x = (beta, beta_dot, z), z = integral of beta^d - beta"),
        GenFunction(_function("zhang_closed_loop_x3_rhs", [t, x, p], [f2], names, ["xdot"]),
                    P_, "PID closed loop (II, Eq. 36), x = (beta, beta_dot, beta_ddot)"),
        GenFunction(_function("zhang_tracking_error", [t, x, p], [err], names, ["e"]),
                    P_, "tip tracking error e = P(t) - FK(beta), m (beta = x[0:2])"),
        GenFunction(_function("zhang_closed_loop_jac", [t, x, p], [jac], names, ["A"]),
                    P_, "Jacobian d xdot / d x of closed loop (I)"),
        GenFunction(_function("zhang_coupling_torque", [b, bd, w, p], [coupling_torque(model, b, bd, w, prm)],
                                ["q", "qd", "qdd", "p"], ["d"]),
                    P_, "coupling torque d_k (without D_kk qdd_k and damping), N*m"),
    ]


COORDINATES = (("beta1", "rad"), ("beta2", "rad"))


def build():
    absolute = arm.TwoLinkArm("absolute")
    return (
        arm.arm_functions("zhang", absolute, with_jv=True)
        + old_closed_loop_functions(absolute)
        + closed_loop_functions("zhang", absolute, tuple(c for c, _ in COORDINATES))
    )


def _rods(factor: float, name: str) -> tuple[Derived, ...]:
    """Uniform rods: L_ci = L_i / 2 and I_i = factor m_i L_i^2 unless given."""
    return tuple(
        d
        for i in (1, 2)
        for d in (
            Derived(f"Lc{i}", 0.5, (f"L{i}",), "centre of mass at mid-link"),
            Derived(f"I{i}", factor, (f"m{i}", f"L{i}", f"L{i}"), f"uniform rod, {name}"),
        )
    )


MODEL = ModelSpec(
    name="zhang",
    doc="Adept 550 two-link arm, absolute link angles beta (Zhang 2010)",
    source=__file__,
    angles="absolute",
    coordinates=COORDINATES,
    params=arm.PARAMS,
    presets={"physical": _preset(1.0 / 12.0, 0.0), "paper": _preset(1.0 / 3.0, 9.81)},
    derived={
        "physical": _rods(1.0 / 12.0, "I = m L^2 / 12"),
        "paper": _rods(1.0 / 3.0, "the paper's 7/12 coefficient, I = m L^2 / 3"),
    },
    build=build,
    extra_params=CL_EXTRA_PARAMS,
)
