"""The two-link arm models: validated parameters and batched mechanics.

Everything model-specific comes from the manifest written by ``codegen``: the
coordinate convention (absolute link angles or relative joint angles), the
parameter declarations with their domains, the presets (conventions) and the
rules for derived defaults (uniform rods, payload inertia).
"""

from __future__ import annotations

import numbers
from collections.abc import Callable
from types import MappingProxyType
from typing import TYPE_CHECKING, Any, Generic, TypeVar, Unpack, cast, overload

import numpy as np

from scarapid import _validate as V
from scarapid._build import core, manifest, models
from scarapid._typing import ArrayLike, FloatArray, JSONDict
from scarapid.errors import ParameterError, SingularityError, WorkspaceError
from scarapid.kernels import check_params, signature, signatures
from scarapid.simulate import SimulationResult, _SimKeywords, simulate
from scarapid.views.control import state_space

if TYPE_CHECKING:
    import control

#: |sin(beta2 - beta1)| below this is a singular configuration
SINGULAR_TOL = 1e-6
#: relative slack on the workspace radii (rounding only)
REACH_TOL = 1e-12


def model_names() -> tuple[str, ...]:
    """Names of the shipped models ("zhang", "ngamsom").

    An arm of a chain comes from :func:`scarapid.load_arm`.
    """
    return tuple(manifest()["models"])


_F = TypeVar("_F", bound=Callable[..., Any])


class _Kernel(Generic[_F]):
    """``Arm._k_<quantity>``: the compiled kernel ``<model>_<quantity>``, bound on first use.

    A non-data descriptor: its first read on an arm binds the kernel (:meth:`Arm._bind`) and sets it
    as the arm's own attribute of the same name, which every later read finds before the class's. The
    arm's classes need no ``__getattr__``, whose hook would slow every attribute read and method call
    of an arm (CPython does not specialise them on such a class): a one-point call is short enough
    for that to show.
    """

    def __set_name__(self, owner: type, name: str) -> None:
        self.name = name
        self.quantity = name.removeprefix("_k_")

    @overload
    def __get__(self, arm: None, owner: type | None = None) -> _Kernel[_F]: ...
    @overload
    def __get__(self, arm: Arm, owner: type | None = None) -> _F: ...
    def __get__(self, arm: Arm | None, owner: type | None = None) -> _Kernel[_F] | _F:
        if arm is None:
            return self
        fn = arm._bind(self.quantity)
        setattr(arm, self.name, fn)  # the arm's own attribute from now on
        return cast(_F, fn)


class Arm:
    """An arm with fixed, validated parameters.

    Construct with :func:`scarapid.model`. Every method accepts one point of
    shape (n_joints,) or a batch of shape (n, n_joints) per argument and
    returns arrays with the same leading shape. SI units throughout (m, kg,
    s, rad, N*m). The sizes come from the manifest: nothing here assumes two
    joints, except the workspace and singularity checks of the planar
    two-link arms (:attr:`reach`, :meth:`check_regular`, :meth:`check_reach`).
    """

    # the compiled kernels, bound to this arm's parameters on first use (:class:`_Kernel`)
    _k_mass_matrix: _Kernel[Callable[[ArrayLike], FloatArray]] = _Kernel()
    _k_coriolis_matrix: _Kernel[Callable[[ArrayLike, ArrayLike], FloatArray]] = _Kernel()
    _k_gravity: _Kernel[Callable[[ArrayLike], FloatArray]] = _Kernel()
    _k_bias: _Kernel[Callable[[ArrayLike, ArrayLike], FloatArray]] = _Kernel()
    _k_forward_dynamics: _Kernel[Callable[[ArrayLike, ArrayLike, ArrayLike], FloatArray]] = _Kernel()
    _k_forward_dynamics_jac: _Kernel[
        Callable[[ArrayLike, ArrayLike, ArrayLike], tuple[FloatArray, FloatArray, FloatArray]]] = _Kernel()
    _k_inverse_dynamics: _Kernel[Callable[[ArrayLike, ArrayLike, ArrayLike], FloatArray]] = _Kernel()
    _k_energy: _Kernel[
        Callable[[ArrayLike, ArrayLike], tuple[FloatArray | np.float64, FloatArray | np.float64]]] = _Kernel()
    _k_fk: _Kernel[Callable[[ArrayLike], FloatArray]] = _Kernel()
    _k_jacobian: _Kernel[Callable[[ArrayLike], FloatArray]] = _Kernel()
    _k_jv: _Kernel[Callable[[ArrayLike], FloatArray]] = _Kernel()
    _k_fk_vel: _Kernel[Callable[[ArrayLike, ArrayLike], FloatArray]] = _Kernel()
    _k_fk_acc: _Kernel[Callable[[ArrayLike, ArrayLike, ArrayLike], FloatArray]] = _Kernel()
    _k_ik: _Kernel[Callable[[ArrayLike, ArrayLike], FloatArray]] = _Kernel()
    _k_ik_vel: _Kernel[Callable[[ArrayLike, ArrayLike], FloatArray]] = _Kernel()
    _k_ik_acc: _Kernel[Callable[[ArrayLike, ArrayLike, ArrayLike], FloatArray]] = _Kernel()

    def __init__(
        self, name: str, params: dict[str, float], convention: str, given: dict[str, float] | None = None
    ) -> None:
        self.name = name
        self.convention = convention
        self._spec: JSONDict = models()[name]
        #: "absolute" (q = link angles beta) or "relative" (q = joint angles, beta = (q1, q1 + q2))
        self.angles: str = self._spec["angles"]
        self.param_names = tuple(p["name"] for p in self._spec["params"])
        self.units = {p["name"]: p["unit"] for p in self._spec["params"]}
        self.coordinates = tuple(c["name"] for c in self._spec["coordinates"])
        #: number of joints (generalized coordinates)
        self.n_joints = len(self.coordinates)
        #: parameter values by name (read-only; use :meth:`with_params` for a changed copy)
        self.params = MappingProxyType({n: float(params[n]) for n in self.param_names})
        #: the values given explicitly (the rest are preset values or derived defaults)
        self.given = MappingProxyType(dict(given or {}))
        p = np.array([self.params[n] for n in self.param_names], dtype=float).reshape(1, -1)
        p.setflags(write=False)
        #: parameter row (1, n_params) in declared order (read-only)
        self.p = p

    def __reduce__(self) -> tuple[type[Arm], tuple[str, dict[str, float], str, dict[str, float]]]:
        """Pickle as the constructor's arguments, so an arm crosses to Dask or multiprocessing workers."""
        return (Arm, (self.name, dict(self.params), self.convention, dict(self.given)))

    def __repr__(self) -> str:
        body = ", ".join(f"{k}={v:g}" for k, v in self.params.items())
        return f"scarapid.model({self.name!r}, convention={self.convention!r}, {body})"

    def with_params(self, **changes: float) -> Arm:
        """A copy with some parameters changed (validated again).

        Derived defaults follow the changed values exactly as in
        :func:`scarapid.model`: ``model("zhang").with_params(m1=20)`` equals
        ``model("zhang", m1=20)``.

        Parameters
        ----------
        **changes : float
            New parameter values by name (SI units).
        """
        return model(self.name, convention=self.convention, **{**self.given, **changes})

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Names of the joints, base first (the generalized coordinates)."""
        return self.coordinates

    def _planar_2r(self, what: str) -> None:
        if self.n_joints != 2 or "L1" not in self.params or "L2" not in self.params:
            raise ParameterError(
                f"{what} is defined for the planar two-link arms; model {self.name!r} has {self.n_joints} joints"
            )

    @property
    def reach(self) -> tuple[float, float]:
        """Inner and outer workspace radius, m (planar two-link arms)."""
        self._planar_2r("the annular workspace")
        L1, L2 = self.params["L1"], self.params["L2"]
        return abs(L1 - L2), L1 + L2

    @property
    def state_names(self) -> list[str]:
        """Names of the states (q, qd): the coordinates, then ``<coordinate>_dot``."""
        return [*self.coordinates, *(f"{c}_dot" for c in self.coordinates)]

    @property
    def input_names(self) -> list[str]:
        """Names of the inputs: the joint torques ``tau1``, ``tau2``, ... (N*m)."""
        return [f"tau{i + 1}" for i in range(self.n_joints)]

    # ---- plumbing ------------------------------------------------------
    def _bind(self, quantity: str) -> core.Bound:
        """The compiled kernel ``<model>_<quantity>`` bound to this arm's parameters.

        It checks its arguments (dtype, finiteness, shapes, batch lengths) in compiled code.
        """
        sig = signature(f"{self.name}_{quantity}")
        return core.Bound(
            sig.name,
            self.p[0],
            [n for n, _ in sig.inputs[:-1]],
            [n for n, _ in sig.outputs],
            [cast("tuple[int, int]", tuple(s)) for _, s in sig.outputs],
        )

    def _relative_elbow(self, q: FloatArray) -> FloatArray:
        return q[:, 1] - q[:, 0] if self.angles == "absolute" else q[:, 1]

    @property
    def _damping_names(self) -> tuple[str, ...]:
        """The parameters of the viscous joint damping, one per joint (N*m*s/rad)."""
        return tuple(f"C{i}" for i in range(1, self.n_joints + 1))

    def _workspace_centre(self) -> tuple[float, float]:
        """The centre of the annular workspace (:attr:`reach`): the base axis's (x, y), m."""
        return 0.0, 0.0

    def check_regular(self, q: ArrayLike, name: str = "q") -> None:
        """Refuse singular configurations (arm stretched or folded).

        Parameters
        ----------
        q : array_like, shape (2,) or (n, 2)
            Configurations, rad.
        name : str
            Argument name used in the error message.

        Raises
        ------
        SingularityError
            If any configuration has |sin(beta2 - beta1)| < SINGULAR_TOL.
        """
        self._planar_2r("the elbow singularity check")
        arr, _ = V.points(q, 2, name)
        s = np.abs(np.sin(self._relative_elbow(arr)))
        bad = np.flatnonzero(s < SINGULAR_TOL)
        if bad.size:
            i = int(bad[0])
            raise SingularityError(
                f"{name}[{i}] = ({arr[i, 0]:.6g}, {arr[i, 1]:.6g}) rad is singular: "
                f"|sin(beta2 - beta1)| = {s[i]:.3g} < {SINGULAR_TOL:g} (arm stretched or folded); "
                "the velocity and acceleration maps need a regular configuration"
            )

    def check_reach(self, pos: ArrayLike, name: str = "pos") -> None:
        """Refuse tip positions outside the annular workspace.

        Parameters
        ----------
        pos : array_like, shape (2,) or (n, 2)
            Tip positions, m.
        name : str
            Argument name used in the error message.

        Raises
        ------
        WorkspaceError
            With the distance outside the annulus, in mm.
        SingularityError
            For the base axis itself, where IK is not unique.
        """
        arr, _ = V.points(pos, 2, name)
        rho = np.hypot(arr[:, 0], arr[:, 1])
        r_in, r_out = self.reach
        over = rho - r_out * (1 + REACH_TOL)
        under = r_in * (1 - REACH_TOL) - rho
        for i in range(arr.shape[0]):
            pt = f"({_mm(arr[i, 0])}, {_mm(arr[i, 1])}) mm"
            if over[i] > 0:
                raise WorkspaceError(
                    f"{name} {pt} lies {_mm(rho[i] - r_out)} mm beyond reach "
                    f"(outer radius L1 + L2 = {1e3 * r_out:.2f} mm)"
                )
            if under[i] > 0:
                raise WorkspaceError(
                    f"{name} {pt} lies {_mm(r_in - rho[i])} mm inside the inner limit "
                    f"(|L1 - L2| = {1e3 * r_in:.2f} mm)"
                )
            if rho[i] < 1e-12:
                raise SingularityError(f"{name} {pt} is the base axis: inverse kinematics is not unique")

    # ---- dynamics --------------------------------------------------------
    def mass_matrix(self, q: ArrayLike) -> FloatArray:
        """Mass matrix M(q), kg*m^2, for q in rad.

        Shape (n_joints, n_joints), or (n, n_joints, n_joints) for a batch.
        """
        return self._k_mass_matrix(q)

    def coriolis_matrix(self, q: ArrayLike, qd: ArrayLike) -> FloatArray:
        """Christoffel Coriolis matrix C(q, qd), N*m*s/rad (q in rad, qd in rad/s)."""
        return self._k_coriolis_matrix(q, qd)

    def gravity(self, q: ArrayLike) -> FloatArray:
        """Gravity torque dV/dq at q (rad), N*m."""
        return self._k_gravity(q)

    def bias(self, q: ArrayLike, qd: ArrayLike) -> FloatArray:
        """Bias torques h(q, qd), N*m: Coriolis, gravity, damping (q rad, qd rad/s)."""
        return self._k_bias(q, qd)

    def forward_dynamics(self, q: ArrayLike, qd: ArrayLike, tau: ArrayLike) -> FloatArray:
        """Joint accelerations qdd = M^-1 (tau - h), rad/s^2.

        ``q`` in rad, ``qd`` in rad/s, ``tau`` in N*m; each (n_joints,) or (n, n_joints).
        """
        return self._k_forward_dynamics(q, qd, tau)

    def inverse_dynamics(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> FloatArray:
        """Joint torques tau = M qdd + h, N*m.

        ``q`` in rad, ``qd`` in rad/s, ``qdd`` in rad/s^2; each (n_joints,) or (n, n_joints).
        """
        return self._k_inverse_dynamics(q, qd, qdd)

    def energy(self, q: ArrayLike, qd: ArrayLike) -> tuple[FloatArray | np.float64, FloatArray | np.float64]:
        """Kinetic and potential energy (T, V), J, at q (rad) and qd (rad/s)."""
        return self._k_energy(q, qd)

    # ---- kinematics ------------------------------------------------------
    def fk(self, q: ArrayLike) -> FloatArray:
        """Tip position (x, y), m, at joint angles q (rad)."""
        return self._k_fk(q)

    def jacobian(self, q: ArrayLike) -> FloatArray:
        """Jacobian J_a = d fk / dq at q (rad), m/rad.

        Shape (2, n_joints), or (n, 2, n_joints) for a batch.
        """
        return self._k_jacobian(q)

    def jv(self, q: ArrayLike) -> FloatArray:
        """Zhang's J_v (Eq. 10) at q (rad), m: a = J qdd + J_v qd**2.

        Exists only in absolute link angles (the "zhang" model).
        """
        if f"{self.name}_jv" not in signatures():
            raise ParameterError(
                f"J_v exists only in absolute link angles; model {self.name!r} uses {self.angles} angles"
            )
        return self._k_jv(q)

    def fk_vel(self, q: ArrayLike, qd: ArrayLike) -> FloatArray:
        """Tip velocity J(q) qd, m/s (q in rad, qd in rad/s)."""
        return self._k_fk_vel(q, qd)

    def fk_acc(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> FloatArray:
        """Tip acceleration J qdd + Jdot qd, m/s^2.

        ``q`` in rad, ``qd`` in rad/s, ``qdd`` in rad/s^2.
        """
        return self._k_fk_acc(q, qd, qdd)

    def ik(self, pos: ArrayLike, branch: int = +1) -> FloatArray:
        """Joint angles reaching tip position ``pos`` (m) on elbow branch +1 or -1, rad."""
        b: object = branch  # checked as any value (mypy cannot relate int to numbers.Real)
        if isinstance(b, bool) or not isinstance(b, numbers.Real) or b not in (1, -1):
            raise ParameterError(f"branch must be +1 or -1 (a number, not an array), got {branch!r}")
        self.check_reach(pos)
        return self._k_ik(pos, [float(branch)])

    def ik_vel(self, q: ArrayLike, v: ArrayLike) -> FloatArray:
        """Joint rates J(q)^-1 v, rad/s, for tip velocity v (m/s).

        ``q`` (rad) must be regular (SingularityError otherwise).
        """
        self.check_regular(q)
        return self._k_ik_vel(q, v)

    def ik_acc(self, q: ArrayLike, qd: ArrayLike, a: ArrayLike) -> FloatArray:
        """Joint accelerations J^-1 (a - Jdot qd), rad/s^2.

        ``q`` (rad, regular), ``qd`` (rad/s), tip acceleration ``a`` (m/s^2).
        """
        self.check_regular(q)
        return self._k_ik_acc(q, qd, a)

    # ---- simulation ----------------------------------------------------
    def simulate(
        self, timepts: ArrayLike, x0: ArrayLike, tau: ArrayLike | None = None, **options: Unpack[_SimKeywords]
    ) -> SimulationResult:
        """Free or constant-torque motion of the arm.

        Parameters
        ----------
        timepts : array_like
            Output times, s.
        x0 : array_like, shape (2 n_joints,)
            Initial (q, qd) in rad and rad/s.
        tau : array_like, optional
            Joint torque, N*m: (n_joints,) or one row per segment between
            breakpoints (default: zero).
        **options
            Passed to :func:`scarapid.simulate` (method, dt, rtol, atol, ...).
        """
        u = np.zeros(self.n_joints) if tau is None else tau
        return simulate(f"{self.name}_rhs", timepts, x0, self.params, u=u, state_names=self.state_names,
                        input_names=self.input_names, **options)

    # ---- linearisation ------------------------------------------------
    def jacobians(self, q: ArrayLike, qd: ArrayLike, tau: ArrayLike | None = None) -> tuple[FloatArray, FloatArray]:
        """The state and input matrices (A, B) of the arm at one point (q, qd, tau).

        A = d(qd, qdd)/d(q, qd) = [[0, I], [dqdd/dq, dqdd/dqd]] and
        B = d(qd, qdd)/d tau = [[0], [M^-1]], from the generated Jacobians of
        the forward dynamics (exact, not finite differences).

        Parameters
        ----------
        q : array_like, shape (n_joints,)
            Joint angles, rad.
        qd : array_like, shape (n_joints,)
            Joint rates, rad/s.
        tau : array_like, shape (n_joints,), optional
            Joint torques, N*m (default: 0).

        Returns
        -------
        A : ndarray, shape (2 n_joints, 2 n_joints)
        B : ndarray, shape (2 n_joints, n_joints)
        """
        n = self.n_joints
        parts = []
        for v, what in ((q, "q"), (qd, "qd"), (np.zeros(n) if tau is None else tau, "tau")):
            arr, _ = V.points(v, n, what)
            if arr.shape[0] != 1:
                raise ParameterError(f"{what} must have shape ({n},): one operating point")
            parts.append(arr[0])
        dq, dqd, dtau = self._k_forward_dynamics_jac(*parts)
        A = np.block([[np.zeros((n, n)), np.eye(n)], [dq, dqd]])
        B = np.vstack([np.zeros((n, n)), dtau])
        return A, B

    def linearize(
        self, q: ArrayLike, qd: ArrayLike, tau: ArrayLike | None = None, *, name: str | None = None
    ) -> control.StateSpace:
        """The arm linearised about (q, qd, tau) as a named ``control.StateSpace``.

        States (q, qd) named as :attr:`state_names`, inputs :attr:`input_names`,
        outputs the states: A, B from :meth:`jacobians`, C = I, D = 0. Needs
        python-control.

        Parameters
        ----------
        q : array_like, shape (n_joints,)
            Joint angles, rad.
        qd : array_like, shape (n_joints,)
            Joint rates, rad/s.
        tau : array_like, shape (n_joints,), optional
            Joint torques, N*m (default: 0).
        name : str, optional
            System name (default: ``<model>_linearized``).
        """
        A, B = self.jacobians(q, qd, tau)
        return state_space(A, B, states=self.state_names, inputs=self.input_names,
                           name=name or f"{self.name}_linearized")


def _mm(d: float) -> str:
    """A distance in m as mm with enough digits to be nonzero (17.96, 0.0031, 2.2e-06)."""
    mm = 1e3 * d
    if mm == 0 or 0.01 <= abs(mm) < 1e9:
        return f"{mm:.2f}"
    return f"{mm:.3g}"


def conventions(name: str) -> tuple[str, ...]:
    """The conventions (presets) of model ``name``; the first is the default."""
    return tuple(models()[name]["conventions"])


def resolve_params(name: str, convention: str, given: dict[str, float]) -> dict[str, float]:
    """Preset values, then the derived defaults of ``convention``, then ``given``.

    Parameters
    ----------
    name : str
        The model's name (``zhang`` or ``ngamsom``).
    """
    spec = models()[name]
    values = dict(spec["presets"][convention])
    values.update(given)
    for rule in spec["derived"].get(convention, ()):
        if rule["name"] not in given:
            v = rule["factor"]
            for n in rule["of"]:
                v *= values[n]
            values[rule["name"]] = v
    return values


def model(name: str, convention: str | None = None, **params: float) -> Arm:
    """A validated arm model, "zhang" (absolute) or "ngamsom" (relative).

    Parameters
    ----------
    name : str
        Model name (C prefix of its generated functions).
    convention : str, optional
        A preset of the model; for ``"zhang"``: ``"physical"`` (uniform rods
        I = mL^2/12, no gravity; default) or ``"paper"`` (the paper's 7/12
        coefficient, I = mL^2/3, and in-plane gravity 9.81 m/s^2).
    **params : float
        Overrides of the declared parameters (SI units). Unknown names are
        rejected. Unspecified parameters with a derived default follow it
        (for ``"zhang"``: Lc_i = L_i/2 and the rod rule for I_i; for
        ``"ngamsom"``: I_p = 0.005 m^2 times m_p); ``scarapid info`` lists the
        rules.
    """
    names = model_names()
    if not isinstance(name, str) or name not in names:
        raise ParameterError(f"unknown model {name!r}; available: {', '.join(names)}")
    spec = models()[name]
    valid = conventions(name)
    convention = valid[0] if convention is None else convention
    if convention not in valid:
        raise ParameterError(f"model {name!r} has conventions {valid}, not {convention!r}")
    declared = [p["name"] for p in spec["params"]]
    unknown = sorted(set(params) - set(declared))
    if unknown:
        raise ParameterError(f"unknown parameter(s) {unknown} for model {name!r}; valid: {', '.join(declared)}")
    given = {k: V.scalar(v, k) for k, v in params.items()}
    values = resolve_params(name, convention, given)
    check_params(name, values, derived=sorted(set(values) - set(given)))
    arm = Arm(name, values, convention, given)
    _check_numerics(arm)
    return arm


def _check_numerics(arm: Arm) -> None:
    """Refuse parameter sets whose mass matrix overflows or is numerically singular."""
    if arm.n_joints == 2:
        q = np.array([[0.0, 0.0], [0.0, np.pi / 2], [0.0, np.pi]])  # elbow straight, bent, folded
        if arm.angles == "absolute":
            q[:, 1] += q[:, 0]
    else:  # the zero pose and every joint after the first at 0.5, then at 1 (rad or m)
        q = np.array([[0.0, *([v] * (arm.n_joints - 1))] for v in (0.0, 0.5, 1.0)])
    try:
        M = arm.mass_matrix(q)
    except ParameterError:
        raise ParameterError(
            f"parameters {dict(arm.params)} overflow the mass matrix; use magnitudes in SI units"
        ) from None
    eig = np.linalg.eigvalsh(M)
    if not np.all(eig[:, 0] > 1e-14 * eig[:, -1]):
        raise ParameterError(
            f"parameters give a numerically singular mass matrix (smallest/largest eigenvalue "
            f"{np.min(eig[:, 0] / eig[:, -1]):.3g}); check the inertias and masses {dict(arm.params)}"
        )
