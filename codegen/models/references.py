"""Reference motions for the scenario closed loops, as symbolic blocks.

Every reference gives the desired joint motion q_d(t), q_d_dot, q_d_ddot in the
arm's own coordinates and the planned tip position P(t), P_dot, P_ddot:

- ``lspb``: a straight Cartesian move with linear segments and parabolic
  blends (SPEC §4, corrected Eq. 33-34), all axes sharing t_f and t_b, at rest
  before 0 and after t_f; the joint motion through the arm's symbolic inverse
  kinematics and its velocity/acceleration maps (Eq. 35).
- ``sinusoid``: per joint q_d,k(t) = off_k + amp_k sin(w_k t + phi_k) in the
  model's own coordinates (Ngamsom's r(t) = (sin t, cos t) is off = 0,
  amp = 1, w = 1, phi = (0, pi/2)); the tip path is FK(q_d). A pose held
  still is the case amp = 0.
- ``ppoly`` (joint space) and ``ppoly_tip`` (tip space, through the inverse
  kinematics): a piecewise polynomial of up to ``PP_PIECES`` pieces of degree
  <= 5 per axis whose breakpoints and coefficients are parameters, so that a
  quintic, an S-curve, a path through via points or a SCARA cycle is new
  numbers, not new code (the scenario kinds compute them). Derived on demand
  only (``shipped = False``).

:class:`InputReference` is not a scenario kind (it is not in ``REFERENCES``): the joint motion
given as an input, for the exported controller step a planner on the target drives.
"""

from __future__ import annotations

import casadi as ca

from .arm import ArmFunctions
from .controllers import joint_vector, per_joint
from .spec import Param

LSPB_PARAMS = (
    Param("x_o", "m", "start of the tip path, x"),
    Param("y_o", "m", "start of the tip path, y"),
    Param("x_f", "m", "end of the tip path, x"),
    Param("y_f", "m", "end of the tip path, y"),
    Param("t_f", "s", "move time", "positive"),
    Param("t_b", "s", "blend time (0 < t_b <= t_f/2)", "positive"),
    Param("branch", "1", "elbow branch of the inverse kinematics, +1 or -1"),
)



def sinusoid_params(n: int) -> tuple[Param, ...]:
    """The joint sinusoid's offset, amplitude, angular frequency and phase, per joint."""
    return per_joint((("r_off", "rad", "reference offset"), ("r_amp", "rad", "reference amplitude"),
                      ("r_w", "rad/s", "reference angular frequency"), ("r_phi", "rad", "reference phase")), n)


SINUSOID_PARAMS = sinusoid_params(2)


#: the largest |cos| of the elbow angle at a planned tip inside a Cartesian move's physical domain
#: (about 8 degrees from the stretched or folded arm, where the Jacobian's determinant is 0)
REACH_COS = 0.99


#: pieces of the piecewise-polynomial references; the last one is the pose held after the motion
PP_PIECES = 32
#: the degree of every piece
PP_DEGREE = 5


def _pp_unit(unit: str, j: int) -> str:
    return unit if j == 0 else f"{unit}/s" if j == 1 else f"{unit}/s^{j}"


def pp_params(axes: tuple[str, ...], unit: str) -> tuple[Param, ...]:
    """The parameters of a piecewise polynomial on ``axes``: breakpoints, repetitions, coefficients.

    Piece k (0 <= k < PP_PIECES) starts at s_k (s_0 = 0, s_k = ``pp_t{k}``) and ends at
    ``pp_t{k+1}``; on it axis a is sum_j ``pp_{a}_{k}_{j}`` (t - s_k)^j. The motion over
    [0, T], T = ``pp_t{PP_PIECES}``, is run ``pp_cycles`` times.
    """
    K = PP_PIECES
    times = tuple(Param(f"pp_t{k}", "s", f"end of piece {k - 1} of the piecewise polynomial (start of piece {k}); "
                        "non-decreasing, unused pieces end at the last", "nonnegative") for k in range(1, K + 1))
    cycles = (Param("pp_cycles", "1", f"times the motion over [0, pp_t{K}] is run (it returns to its start at rest "
                    "when > 1)", "positive"),)
    coefs = tuple(Param(f"pp_{a}_{k}_{j}", _pp_unit(unit, j),
                        f"coefficient of (t - s_{k})^{j} of axis {a} on piece {k}")
                  for a in axes for k in range(K) for j in range(PP_DEGREE + 1))
    return times + cycles + coefs


def pp_profile(t, prm: dict, axes: tuple[str, ...]):
    """Position, velocity and acceleration (2-vectors) of the piecewise polynomial at time t.

    Before 0 the motion rests at its start, from ``pp_cycles * T`` on at its end (velocity and
    acceleration exactly 0). In between, the time within the cycle tc = t - T floor(t / T) picks
    its piece by comparisons (one-hot weights: the selection is exact), and Horner's rule
    evaluates it at tc - s_k.
    """
    K = PP_PIECES
    T = prm[f"pp_t{K}"]
    end = prm["pp_cycles"] * T
    moving = ca.logic_and(t >= 0, t < end)
    tc = ca.if_else(t < 0, 0, ca.if_else(t < end, t - T * ca.floor(t / T), T))
    ge = [tc >= prm[f"pp_t{k}"] for k in range(1, K)]  # tc >= s_k, k = 1 .. K-1
    w = [1 - ge[0], *(ge[k - 1] - ge[k] for k in range(1, K - 1)), ge[K - 2]]
    start = sum(w[k] * prm[f"pp_t{k}"] for k in range(1, K))
    tau = tc - start
    out = []
    for a in axes:
        c = [sum(w[k] * prm[f"pp_{a}_{k}_{j}"] for k in range(K)) for j in range(PP_DEGREE + 1)]
        p = c[5]
        for j in (4, 3, 2, 1, 0):
            p = p * tau + c[j]
        v = 5 * c[5]
        for j in (4, 3, 2, 1):
            v = v * tau + j * c[j]
        acc = 20 * c[5]
        for j in (4, 3, 2):
            acc = acc * tau + (j * (j - 1)) * c[j]
        out.append((p, ca.if_else(moving, v, 0), ca.if_else(moving, acc, 0)))
    return tuple(ca.vertcat(*(o[i] for o in out)) for i in range(3))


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


class Reference:
    """A reference kind for an arm of n joints: its parameters and its symbolic motion.

    A Cartesian kind plans the tip of a two-joint planar arm (x, y) and needs its inverse kinematics.
    """

    name: str
    #: the kind's parameters for its n joints (:meth:`_params`)
    params: tuple[Param, ...]
    #: True when the reference is planned in Cartesian space (tip error is a tracking metric)
    cartesian: bool
    #: True for the kinds generated ahead of time (``make generate``); the others are derived and
    #: compiled when a scenario first needs them
    shipped: bool = True

    def __init__(self, n: int = 2):
        self.n = n
        self.params = self._params(n)

    def _params(self, n: int) -> tuple[Param, ...]:
        raise NotImplementedError

    def motion(self, t, prm: dict, armf: ArmFunctions):
        """(P, P_dot, P_ddot, q_d, q_d_dot, q_d_ddot) at time t."""
        raise NotImplementedError

    def domain(self, t, prm: dict, armf: ArmFunctions):
        """An expression >= 0 where the motion at t is inside its physical domain (None: everywhere).

        A family built at run time is checked against CasADi at random points inside it only. A
        Cartesian move is inside while its planned tip is reachable, away from the workspace boundary
        (:data:`REACH_COS`): beyond it the inverse kinematics clamps to the stretched arm, whose
        Jacobian is singular, and the joint rates are rounding noise amplified ~1e15, different in
        every evaluation. Not emitted: the generated functions do not depend on it.
        """
        if not self.cartesian:
            return None
        P = self.motion(t, prm, armf)[0]
        return REACH_COS - ca.fabs(armf.elbow_cos(P, prm))


class Lspb(Reference):
    name = "lspb"
    cartesian = True

    def _params(self, n):
        return LSPB_PARAMS

    def domain(self, t, prm, armf):
        """Reachable, as every Cartesian move, and a blend that fits the move (t_b <= t_f / 2)."""
        return ca.fmin(super().domain(t, prm, armf), prm["t_f"] / 2 - prm["t_b"])

    def motion(self, t, prm, armf):
        po = ca.vertcat(prm["x_o"], prm["y_o"])
        d = ca.vertcat(prm["x_f"], prm["y_f"]) - po
        s, sd, sdd = path_profile(t, prm["t_f"], prm["t_b"])
        P, Pd, Pdd = po + s * d, sd * d, sdd * d
        qd = armf.ik(P, prm["branch"], prm)
        qdd = armf.ik_vel(qd, Pd, prm)
        qddd = armf.ik_acc(qd, qdd, Pdd, prm)
        return P, Pd, Pdd, qd, qdd, qddd


class Sinusoid(Reference):
    name = "sinusoid"
    cartesian = False

    def _params(self, n):
        return sinusoid_params(n)

    def motion(self, t, prm, armf):
        off, amp, w, phi = (joint_vector(prm, n, self.n) for n in ("r_off", "r_amp", "r_w", "r_phi"))
        arg = w * t + phi
        s, c = ca.sin(arg), ca.cos(arg)
        q = off + amp * s
        qd = amp * w * c
        qdd = -(amp * w * w) * s
        P = armf.fk(q, prm)
        Pd = armf.fk_vel(q, qd, prm)
        Pdd = armf.fk_acc(q, qd, qdd, prm)  # J qdd + Jdot qd
        return P, Pd, Pdd, q, qd, qdd


class Ppoly(Reference):
    """Joint space: q_d is the piecewise polynomial (rad), the tip path FK(q_d)."""

    name = "ppoly"
    cartesian = False
    shipped = False

    def _params(self, n):
        return pp_params(self.axes(n), "rad")

    @staticmethod
    def axes(n: int) -> tuple[str, ...]:
        return tuple(f"q{k}" for k in range(1, n + 1))

    def motion(self, t, prm, armf):
        q, qd, qdd = pp_profile(t, prm, self.axes(self.n))
        return armf.fk(q, prm), armf.fk_vel(q, qd, prm), armf.fk_acc(q, qd, qdd, prm), q, qd, qdd


class PpolyTip(Reference):
    """Tip space: P is the piecewise polynomial (m), q_d through the inverse kinematics on ``branch``."""

    name = "ppoly_tip"
    cartesian = True
    shipped = False

    def _params(self, n):
        return (*pp_params(("x", "y"), "m"), LSPB_PARAMS[-1])

    def motion(self, t, prm, armf):
        P, Pd, Pdd = pp_profile(t, prm, ("x", "y"))
        qd = armf.ik(P, prm["branch"], prm)
        qdd = armf.ik_vel(qd, Pd, prm)
        qddd = armf.ik_acc(qd, qdd, Pdd, prm)
        return P, Pd, Pdd, qd, qdd, qddd


KINDS: tuple[type[Reference], ...] = (Lspb, Sinusoid, Ppoly, PpolyTip)


def references(n: int = 2) -> dict[str, Reference]:
    """Every reference kind, for an arm of n joints, by name."""
    return {r.name: r(n) for r in KINDS}


#: the reference kinds of the two-joint arms
REFERENCES: dict[str, Reference] = references(2)


class InputReference(Reference):
    """The joint motion as an input ``r = (q_ref (n), qd_ref (n), qdd_ref (n))``, in the arm's own
    coordinates (rad, rad/s, rad/s^2); the tip path is FK(q_ref). Not a scenario reference (not in
    ``REFERENCES``): the digital controller step built on it is exported beside the scenario's
    (``codegen/export.py``)."""

    name = "input"
    cartesian = False
    shipped = False

    def __init__(self, r):
        if r.numel() % 3:
            raise ValueError("the reference input holds q_ref, qd_ref, qdd_ref: 3 n entries")
        super().__init__(r.numel() // 3)
        self.r = r

    def _params(self, n):
        return ()

    def motion(self, t, prm, armf):
        n = self.n
        q, qd, qdd = self.r[0:n], self.r[n:2 * n], self.r[2 * n:3 * n]
        return armf.fk(q, prm), armf.fk_vel(q, qd, prm), armf.fk_acc(q, qd, qdd, prm), q, qd, qdd

