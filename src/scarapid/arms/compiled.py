"""A chain compiled into an :class:`~scarapid.Arm`: :func:`load_arm`.

The chain's arm-level family (``codegen/models/chain.py``) is built at run time by
:func:`scarapid.build`, keyed by the chain's structure, not its numbers: the family is derived from
the chain's *template* (every number of ``p`` replaced by a placeholder, ``chain_params.template``),
so an arm that differs only in masses, lengths, damping, limits or gravity loads the same compiled
module from the cache. The numbers come back as the arm's parameter values, by name.

``codegen/models/chain_params.py`` computes the template and the values with NumPy alone; it is
loaded by its file path from the codegen package shipped beside scarapid, so that a chain already
in the cache loads without CasADi.
"""

from __future__ import annotations

import importlib.util
import math
import numbers
import sys
from collections.abc import Callable, Mapping
from functools import cache
from os import PathLike
from types import ModuleType
from typing import Any

import numpy as np

from scarapid import _validate as V
from scarapid._runtime import Family, build, codegen_dir
from scarapid._typing import ArrayLike, FloatArray, JSONDict
from scarapid.arms.chain import Chain
from scarapid.arms.table import load
from scarapid.errors import BuildError, ParameterError, SingularityError, WorkspaceError
from scarapid.kernels import check_params, signatures
from scarapid.model import REACH_TOL, Arm, _check_numerics, _Kernel, _mm, resolve_params

#: the family's builder in the codegen package
BUILDER = "models.chain:spec"
#: the functions of an arm of a chain (every method of :class:`ChainArm`), and ``ik`` where it has a closed form
FUNCTIONS = ("mass_matrix", "coriolis_matrix", "gravity", "bias", "forward_dynamics", "inverse_dynamics",
             "forward_dynamics_jac", "energy", "rhs", "fk", "jacobian", "fk_vel", "fk_acc", "fk_pose",
             "geometric_jacobian")
#: the one preset of a chain's family (every value is given)
CONVENTION = "default"


@cache
def chain_params() -> ModuleType:
    """``codegen/models/chain_params.py``, loaded by its path (NumPy only; the codegen package is not imported)."""
    path = codegen_dir() / "models" / "chain_params.py"
    name = "scarapid._chain_params"
    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:  # pragma: no cover - a file that exists always has a spec
        raise BuildError(f"cannot load {path}")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module  # its dataclass looks its module up
    spec.loader.exec_module(module)
    return module


def family(chain: Chain) -> Family:
    """The run-time family of a chain: its template's arm-level functions (``ik`` where it has a closed form)."""
    cp = chain_params()
    d = chain.to_dict()
    functions = FUNCTIONS + (("ik",) if cp.ik_kind(d) else ())
    return Family(BUILDER, {"chain": cp.template(d)}, functions)


def chain_values(chain: Chain) -> dict[str, float]:
    """The parameter values of a chain by name, in the order of ``p`` (the payload ``m_p``, ``I_p`` zero)."""
    return {e.name: float(e.value) for e in chain_params().parameters(chain.to_dict())}


def load_arm(source: str | PathLike[str] | Mapping[str, Any] | Chain) -> ChainArm:
    """The compiled arm of a chain (a TOML or URDF file, a mapping or a Chain).

    The source is a ``.toml`` file holding ``[arm]``, a ``.urdf`` file, an ``[arm]`` mapping or a
    :class:`~scarapid.arms.Chain`.

    The chain is validated first (nothing is built for a bad one); its family is then loaded from the
    cache or derived, compiled and checked now (:func:`scarapid.build`; a build needs CasADi and a C++
    compiler, a load neither). Changing a number of the chain (a mass, a length, damping, gravity)
    builds nothing new; changing its structure (joint kinds, axes, names, which parts exist) does.

    Parameters
    ----------
    source : path, mapping or Chain
        The arm's description (:func:`scarapid.arms.load`).

    Returns
    -------
    ChainArm
        An :class:`~scarapid.Arm` with ``n_joints``, ``joint_names`` and every method, its parameter
        values named as ``p`` of the chain (``j2_mass_kg``, ``tool_z_m``, ``m_p``, ...);
        ``build_report`` is the report of :func:`scarapid.build`.
    """
    chain = source if isinstance(source, Chain) else load(source)
    return _arm(chain, chain_values(chain), build(family(chain)))


#: the template of each chain loaded in this process, by its model name (a scenario's closed loop on
#: the arm is derived from the same template: ``scarapid.scenario.loops``)
_TEMPLATES: dict[str, JSONDict] = {}


def chain_template(model: str) -> JSONDict | None:
    """The template (``chain_params.template``) of the chain arm ``model`` loaded in this process, else None.

    Parameters
    ----------
    model : str
        The arm's model name (``rt_<key>``).
    """
    return _TEMPLATES.get(model)


def _arm(chain: Chain, given: Mapping[str, float], report: JSONDict) -> ChainArm:
    name = "rt_" + str(report["cache_key"])[:12]
    _TEMPLATES.setdefault(name, chain_params().template(chain.to_dict()))
    values = resolve_params(name, CONVENTION, dict(given))
    check_params(name, values)
    arm = ChainArm(chain, name, values, dict(given), report)
    _check_numerics(arm)
    return arm


def _unpickle(chain: JSONDict, given: dict[str, float]) -> ChainArm:
    """An arm of a pickle: its chain built (or loaded from the cache) in this process, then its values."""
    c = Chain.from_dict(chain)
    return _arm(c, given, build(family(c)))


class ChainArm(Arm):
    """An :class:`~scarapid.Arm` of a serial chain, compiled at run time (:func:`load_arm`).

    Besides the methods of every arm (sized n: ``fk`` and ``jacobian`` give the tool point in three
    dimensions, m, and its 3 x n Jacobian), it has :meth:`fk_pose` and :meth:`geometric_jacobian`, and
    :meth:`ik` where the chain has a closed form (a planar 2R arm; an RRPR SCARA).
    """

    # the compiled kernels of a chain besides those of every arm (bound on first use)
    _k_fk_pose: _Kernel[Callable[[ArrayLike], tuple[FloatArray, FloatArray]]] = _Kernel()
    _k_geometric_jacobian: _Kernel[Callable[[ArrayLike], FloatArray]] = _Kernel()

    def __init__(self, chain: Chain, name: str, params: dict[str, float], given: dict[str, float],
                 report: JSONDict) -> None:
        super().__init__(name, params, CONVENTION, given)
        #: the description the arm was loaded from (its numbers as loaded; :attr:`params` are the arm's own)
        self.chain = chain
        #: the report of :func:`scarapid.build` that made the family callable (``built``, ``build_s``, ...)
        self.build_report = dict(report)

    def __reduce__(self) -> tuple[Any, ...]:
        """Pickle as the chain's description and the values: a fresh process builds or loads the family."""
        return (_unpickle, (self.chain.to_dict(), dict(self.given)))

    def __repr__(self) -> str:
        own = chain_values(self.chain)
        changed = ", ".join(f"{k}={v:g}" for k, v in self.params.items() if own.get(k) != v)
        joints = ", ".join(self.joint_names)
        tail = f".with_params({changed})" if changed else ""
        return f"scarapid.load_arm(<chain {self.chain.name!r}: {self.n_joints} joints {joints}>){tail}"

    def with_params(self, **changes: float) -> ChainArm:
        """A copy with some parameter values changed (validated again; nothing is built).

        Parameters
        ----------
        **changes : float
            New values by name (``j1_mass_kg``, ``j3_damping``, ``g_z_m_s2``, ``m_p``, ...; SI units).
        """
        unknown = sorted(set(changes) - set(self.param_names))
        if unknown:
            raise ParameterError(f"unknown parameter(s) {unknown} for the chain {self.chain.name!r}; "
                                 f"valid: {', '.join(self.param_names)}")
        given = {**self.given, **{k: V.scalar(v, k) for k, v in changes.items()}}
        return _arm(self.chain, given, {**self.build_report, "built": False, "build_s": 0.0})

    # ---- kinematics of a chain ---------------------------------------------------------------
    def fk_pose(self, q: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """The tool's position (3,), m, and rotation (3, 3) in the base frame at q (rad; m for prismatic joints)."""
        pos, R = self._k_fk_pose(q)
        return pos, R

    def geometric_jacobian(self, q: ArrayLike) -> FloatArray:
        """The tool's geometric Jacobian (6, n_joints), in base axes.

        Linear velocity (m/s) over angular velocity (rad/s) per joint rate.

        Parameters
        ----------
        q : array_like, shape (n_joints,) or (n, n_joints)
            Joint positions (rad, or m for a prismatic joint).
        """
        return self._k_geometric_jacobian(q)

    @property
    def ik_kind(self) -> str | None:
        """The chain's closed-form inverse kinematics: ``"planar_2r"``, ``"rrpr"`` or None (none)."""
        kind: str | None = chain_params().ik_kind(self.chain.to_dict())
        return kind

    def _planar_2r(self, what: str) -> None:
        if self.ik_kind != "planar_2r":
            raise ParameterError(f"{what} is defined for the planar two-link arms; the chain {self.chain.name!r} "
                                 f"({self.n_joints} joints) is not a planar 2R arm (two rotary joints about z, no "
                                 "rotated origins)")

    @property
    def _damping_names(self) -> tuple[str, ...]:
        return tuple(f"j{i}_damping" for i, j in enumerate(self.chain.joints, start=1) if j.moving)

    def _workspace_centre(self) -> tuple[float, float]:
        x0, y0, _, _ = self._ik_geometry()
        return x0, y0

    def _relative_elbow(self, q: FloatArray) -> FloatArray:
        """The tool arm's angle to link 1 (0: stretched, pi: folded), rad, of a planar 2R chain at q."""
        _, _, lx, ly, ax, ay = self._planar_offsets()
        return super()._relative_elbow(q) - math.atan2(ly, lx) + math.atan2(ay, ax)

    def _planar_offsets(self) -> tuple[float, float, float, float, float, float]:
        """Joint 1's (x, y), joint 2's (x, y) in link 1's axes and the tool's (x, y) in link 2's (the sum of
        the later offsets), m, of a chain with a closed-form IK."""
        p, js = self.params, self.chain.joints
        ax = p["tool_x_m"] + sum(p[f"j{i}_origin_x_m"] for i in range(3, len(js) + 1))
        ay = p["tool_y_m"] + sum(p[f"j{i}_origin_y_m"] for i in range(3, len(js) + 1))
        return p["j1_origin_x_m"], p["j1_origin_y_m"], p["j2_origin_x_m"], p["j2_origin_y_m"], ax, ay

    def _ik_geometry(self) -> tuple[float, float, float, float]:
        """Joint 1's (x, y), m, and the two link lengths L1, L2, m, of a chain with a closed-form IK."""
        x1, y1, lx, ly, ax, ay = self._planar_offsets()
        return x1, y1, math.hypot(lx, ly), math.hypot(ax, ay)

    @property
    def reach(self) -> tuple[float, float]:
        """Inner and outer radius of the tool's annular workspace about joint 1, m (chains with a closed-form IK)."""
        self._has_ik()
        _, _, L1, L2 = self._ik_geometry()
        return abs(L1 - L2), L1 + L2

    def _has_ik(self) -> int:
        if f"{self.name}_ik" not in signatures():
            raise ParameterError(
                f"the chain {self.chain.name!r} has no closed-form inverse kinematics (a planar 2R arm or an "
                "RRPR SCARA with its axes along z and no rotated origins)"
            )
        return 2 if self.n_joints == 2 else 4

    def check_reach(self, pos: ArrayLike, name: str = "pos") -> None:
        """Refuse tool positions outside the annular workspace about joint 1 (in x, y).

        Parameters
        ----------
        pos : array_like, shape (w,) or (n, w)
            Tool targets: (x, y) m for a planar 2R arm, (x, y, z m, yaw rad) for an RRPR SCARA.
        name : str
            Argument name used in the error message.
        """
        arr, _ = V.points(pos, self._has_ik(), name)
        x0, y0, L1, L2 = self._ik_geometry()
        rho = np.hypot(arr[:, 0] - x0, arr[:, 1] - y0)
        r_in, r_out = abs(L1 - L2), L1 + L2
        for i in range(arr.shape[0]):
            pt = f"(x, y) = ({_mm(arr[i, 0])}, {_mm(arr[i, 1])}) mm"
            if rho[i] > r_out * (1 + REACH_TOL):
                raise WorkspaceError(f"{name}[{i}] {pt} lies {_mm(rho[i] - r_out)} mm beyond reach "
                                     f"(outer radius L1 + L2 = {1e3 * r_out:.2f} mm about joint 1)")
            if rho[i] < r_in * (1 - REACH_TOL):
                raise WorkspaceError(f"{name}[{i}] {pt} lies {_mm(r_in - rho[i])} mm inside the inner limit "
                                     f"(|L1 - L2| = {1e3 * r_in:.2f} mm about joint 1)")
            if rho[i] < 1e-12:
                raise SingularityError(f"{name}[{i}] {pt} is on joint 1's axis: inverse kinematics is not unique")

    def ik(self, pos: ArrayLike, branch: int = +1) -> FloatArray:
        """Joint positions reaching the tool target ``pos`` on elbow branch +1 or -1.

        ``pos`` is (x, y), m, for a planar 2R chain and (x, y, z m, tool yaw rad) for an RRPR SCARA; one
        target (w,) or a batch (n, w). Returns q in rad (m for the quill), the shape of ``pos`` with
        n_joints columns. A chain without a closed form raises ParameterError.
        """
        b: object = branch
        if isinstance(b, bool) or not isinstance(b, numbers.Real) or b not in (1, -1):
            raise ParameterError(f"branch must be +1 or -1 (a number, not an array), got {branch!r}")
        self.check_reach(pos)
        return self._k_ik(pos, [float(branch)])
