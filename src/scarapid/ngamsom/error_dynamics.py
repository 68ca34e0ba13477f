"""The generated error dynamics of Ngamsom's Eq. 2-4, called in batches.

e = r - q with r = (sin t, cos t); x = (int e1, int e2, e1, e2, e1_dot,
e2_dot); the payload m_p(t) = k_mp (sin t + 1), I_p = c_p m_p.
"""

from __future__ import annotations

from typing import Any, cast

import numpy as np

from scarapid import _validate as V
from scarapid._typing import ArrayLike, FloatArray
from scarapid.errors import ParameterError
from scarapid.kernels import as_matrix, evaluate, signature
from scarapid.model import Arm, model
from scarapid.ngamsom import paper

#: the ten uncertain elements (0-based row, col) of A (rows 5-6, cols 4-6) and B (rows 5-6)
A_ELEMENTS = tuple((i, k) for i in (4, 5) for k in (3, 4, 5))
B_ELEMENTS = tuple((i, k) for i in (4, 5) for k in (0, 1))


def arm(**changes: float) -> Arm:
    """Ngamsom's arm (the paper's data, L2 = 0.30 m), payload entries unused here.

    Parameters
    ----------
    **changes : float
        Parameter values that differ from the paper's, by name (SI units).
    """
    return model("ngamsom", **cast(dict[str, Any], changes))  # parameter values only, never the convention


def default_k_mp() -> float:
    """k_mp = 0.3 m2 (kg), so that m_p,max = 0.6 m2."""
    return paper.MP_FACTOR * arm().params["m2"]


def params_for(fname: str, *, k_mp: float | None = None, c_p: float = paper.CP, **extra: float) -> FloatArray:
    """Parameter row (1, np) of a generated error-dynamics function.

    Parameters
    ----------
    fname : str
        Name of the generated function.
    k_mp : float, optional
        Payload amplitude k of m_p(t) = k (sin t + 1), kg (default: the paper's 0.3 m2).
    c_p : float
        Payload inertia factor c_p of I_p = c_p m_p, m^2 (default: the paper's 0.005).
    **extra : float
        Further parameters of that function, by name.
    """
    sig = signature(fname)
    values = dict(arm().params)
    values["k_mp"] = default_k_mp() if k_mp is None else V.scalar(k_mp, "k_mp (kg)", nonnegative=True)
    values["c_p"] = V.scalar(c_p, "c_p (m^2)", nonnegative=True)
    values.update(extra)
    missing = [n for n in sig.params if n not in values]
    if missing:
        raise ParameterError(f"{fname} needs parameters {missing}")
    return np.array([[float(values[n]) for n in sig.params]])


def gain_params(K: ArrayLike) -> dict[str, float]:
    """K (2 x 6) as the K11..K26 entries of the PID closed loop."""
    K = V.real_array(K, "K")
    if K.shape != (2, 6):
        raise ParameterError(f"K must be 2 x 6, got shape {K.shape}")
    return {f"K{i + 1}{j + 1}": K[i, j] for i in range(2) for j in range(6)}


def linearization(t: ArrayLike, mp: ArrayLike, *, c_p: float = paper.CP) -> tuple[FloatArray, FloatArray]:
    """A(t, m_p) (n, 6, 6) and B(t, m_p) (n, 6, 2), batched.

    ``t`` (s) and ``mp`` (kg) are matching 1-D arrays.

    Parameters
    ----------
    c_p : float
        Payload inertia factor c_p of I_p = c_p m_p, m^2 (default: the paper's 0.005).
    """
    t = np.atleast_1d(V.real_array(t, "t")).reshape(-1, 1)
    mp = np.atleast_1d(V.real_array(mp, "m_p")).reshape(-1, 1)
    if np.any(mp < 0):
        raise ParameterError(f"payload mass m_p must be >= 0 kg, got min {mp.min():g}")
    V.same_batch((t, "t"), (mp, "m_p"))
    p = params_for("ngamsom_error_lin", c_p=c_p)
    A, B = evaluate("ngamsom_error_lin", t, mp, p)
    return as_matrix(A, (6, 6)), as_matrix(B, (6, 2))


def perturbation(t: ArrayLike, Td: ArrayLike, *, k_mp: float | None = None) -> FloatArray:
    """w(t) (n, 6) of Eq. 4 for disturbance torques Td (n, 2) N*m.

    Parameters
    ----------
    k_mp : float, optional
        Payload amplitude k of m_p(t) = k (sin t + 1), kg (default: the paper's 0.3 m2).
    """
    t = np.atleast_1d(V.real_array(t, "t")).reshape(-1, 1)
    Td, _ = V.points(Td, 2, "Td")
    return evaluate("ngamsom_perturbation", t, Td, params_for("ngamsom_perturbation", k_mp=k_mp))[0]


def error_accel_numpy(
    t: float, e: FloatArray, ed: FloatArray, tau: FloatArray, mp: float, c_p: float = paper.CP
) -> FloatArray:
    """Nonlinear e_ddot via the compiled forward dynamics (checks).

    Parameters
    ----------
    t : float
        Time, s.
    e : ndarray, shape (2,) or (n, 2)
        Tracking error, rad.
    ed : ndarray, shape (2,) or (n, 2)
        Its rate, rad/s.
    tau : ndarray, shape (2,) or (n, 2)
        Joint torque, N*m.
    mp : float
        Payload mass, kg.
    c_p : float
        Payload inertia factor c_p of I_p = c_p m_p, m^2 (default: the paper's 0.005).
    """
    a = arm(m_p=mp, I_p=c_p * mp)
    r: FloatArray = np.array([np.sin(t), np.cos(t)])
    rd: FloatArray = np.array([np.cos(t), -np.sin(t)])
    return -r - a.forward_dynamics(r - e, rd - ed, tau)
