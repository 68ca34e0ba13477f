"""A scenario: everything one closed-loop study needs, declared once, and how it runs.

``Scenario.from_mapping`` builds one strictly from a TOML-shaped mapping;
:meth:`Scenario.plan` resolves it into the compiled closed loop to integrate
(chosen from the manifest by model, generated reference and controller), its
parameter vector (packed strictly by name), the initial state in the loop's
own state layout, the output times, the breakpoints and the disturbance on
every segment. :func:`execute` runs any number of plans as compiled batches
(one per group of plans sharing a kernel, time grid and options) and is the
one path behind both :meth:`Scenario.run` and :func:`scarapid.run_batch`.
"""

from __future__ import annotations

import copy
import math
import time
from collections.abc import Callable, Hashable, Iterable, Mapping, Sequence
from dataclasses import dataclass, fields, replace
from functools import cached_property, lru_cache
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeAlias, TypeVar, cast

import numpy as np

from scarapid import _validate as V
from scarapid import config
from scarapid._typing import ArrayLike, FloatArray, JSONDict
from scarapid.errors import IntegrationError, ParameterError, ScarapidError, TrajectoryError
from scarapid.kernels import check_param_rows, evaluate, pack_params, signature
from scarapid.model import Arm
from scarapid.scenario import presets
from scarapid.scenario.arm import ArmSpec
from scarapid.scenario.base import Controller, Disturbance, Payload, Reference, ScenarioContext, per_joint
from scarapid.scenario.controller import Pid, place_gains
from scarapid.scenario.format import SECTIONS, section_from_table
from scarapid.scenario.linear import closed_loop_linearization, joint_margins
from scarapid.scenario.loops import check_arm, closed_loop, closed_loop_entry, loop_key, reference_function
from scarapid.scenario.options import Initial, Requirement, Simulation
from scarapid.scenario.plan import Plan
from scarapid.scenario.plant import Actuator, Friction, Sensor
from scarapid.scenario.reference import Lspb, Planned, Sinusoid
from scarapid.scenario.results import (
    BatchScenarioResult,
    ScenarioResult,
    failed_metrics,
    grid_stride,
    j_off_grid,
    read_runs,
)
from scarapid.scenario.uncertainty import Uncertainty
from scarapid.simulate import SimOptions, simulate_batch

if TYPE_CHECKING:
    from dataclasses import Field
    from os import PathLike

    import control
    from _typeshed import DataclassInstance

    from scarapid.design.operating_set import ErrorBounds, ErrorLinearization, RiccatiDesign
    from scarapid.design.robust import RobustDesign

    # run_batch's variations: one override mapping per run, or the values of every key, one per run
    _Variations: TypeAlias = Iterable[Mapping[str, object]] | Mapping[str, Iterable[object]]

#: relative tolerance for times that must fall on a grid
_GRID_TOL = 1e-9


#: the Scenario field of a section, where the two differ
_FIELD = {"arm": "arm_spec"}


@dataclass(frozen=True)
class Scenario:
    """A closed-loop study: arm, reference, controller, payload and the rest.

    Build one with :func:`scarapid.load_scenario` (TOML file, preset or mapping)
    or :meth:`from_mapping`; change it with :meth:`with_`; run it with
    :meth:`run` or many variations at once with :func:`scarapid.run_batch`.
    """

    arm_spec: ArmSpec
    reference: Reference
    controller: Controller
    payload: Payload
    disturbance: Disturbance
    actuator: Actuator
    friction: Friction
    sensor: Sensor
    initial: Initial
    simulation: Simulation
    requirement: Requirement
    #: ``[uncertainty]``: the operating set of designs and certificates (runs ignore it)
    uncertainty: Uncertainty = Uncertainty()
    name: str = ""
    description: str = ""
    #: ``[export] name``: the C name of the package the scenario was exported as ("": none)
    export_name: str = ""

    # ---- construction --------------------------------------------------------------
    @classmethod
    def from_mapping(cls, document: object, *, name: str = "", description: str | None = None) -> Scenario:
        """A validated scenario from a TOML-shaped mapping ({section: {key: value}}).

        Parameters
        ----------
        document : mapping
            Sections ``arm``, ``reference``, ``controller``, ``payload``,
            ``disturbance``, ``actuator``, ``friction``, ``sensor``, ``initial``,
            ``simulation``, ``requirement``, ``uncertainty`` (and an optional
            top-level ``description`` string and ``[export] name``, the C name of
            an exported package, which the simulation does not use).
        name : str
            A short name (the preset's or the file's).
        description : str, optional
            One line saying what the scenario is (default: the document's).

        Raises
        ------
        ParameterError
            For an unknown section or key, a wrong type or an out-of-range
            value (the message names the key), or components that do not fit
            together (an unreachable path, a design with no solution, ...).
        """
        if not isinstance(document, Mapping):
            raise ParameterError(f"a scenario must be a mapping of sections, got {type(document).__name__}")
        unknown = [k for k in document if k not in SECTIONS and k not in ("description", "export")]
        if unknown:
            raise ParameterError(
                f"unknown scenario section [{unknown[0]}]; valid: {', '.join(SECTIONS)} (and description, export)"
            )
        desc = document.get("description", "") if description is None else description
        if not isinstance(desc, str):
            raise ParameterError(f"description must be a string, got {desc!r}")
        export = document.get("export", {})
        if not isinstance(export, Mapping) or set(export) - {"name"} or not isinstance(export.get("name", ""), str):
            raise ParameterError(
                f'[export] holds one key, name = "...", the C name of the exported package; got {export!r}'
            )
        parts: dict[str, Any] = {  # the components, of several types
            _FIELD.get(section, section): section_from_table(section, document.get(section, {})) for section in SECTIONS
        }
        sc = cls(**parts, name=name, description=desc, export_name=export.get("name", ""))
        sc.plan  # noqa: B018 - resolve everything now, so a bad scenario fails before it runs
        return sc

    def to_mapping(self) -> JSONDict:
        """The fully resolved scenario as a TOML-shaped mapping (every key, defaults included)."""
        out: JSONDict = {"description": self.description} if self.description else {}
        out["arm"] = self.arm_spec.to_table()
        for section in ("reference", "controller", "payload", "disturbance"):
            comp = getattr(self, section)
            out[section] = {"kind": comp.kind, **config.to_table(comp)}
        for section in ("actuator", "friction", "sensor", "initial", "simulation", "requirement"):
            out[section] = config.to_table(getattr(self, section))
        if self.uncertainty.declared:  # (absent: the scenario's own operating set, and its mapping as before)
            out["uncertainty"] = config.to_table(self.uncertainty)
        if self.export_name:
            out["export"] = {"name": self.export_name}
        return out

    def with_(self, overrides: Mapping[str, object] | None = None, /, **sections: Mapping[str, object]) -> Scenario:
        """A copy with some keys changed, validated again.

        Parameters
        ----------
        overrides : mapping, optional
            ``{"section.key": value}`` (``"section.key[i]"`` for one entry), or
            ``{"section": {key: value}}``. Setting a section's ``kind`` replaces
            the section.
        **sections : mapping
            Sections as keyword arguments, e.g. ``with_(payload={"mass_kg": 3})``.
        """
        changes = {**(overrides or {}), **sections}
        touched = {k.split(".", 1)[0].split("[", 1)[0] for k in changes}
        unknown = [t for t in touched if t not in SECTIONS]
        if unknown:
            raise ParameterError(f"unknown scenario section [{unknown[0]}]; valid: {', '.join(SECTIONS)}")
        document = config.apply({t: self._tables.get(t, {}) for t in touched}, changes)
        # the components, of several types
        parts: dict[str, Any] = {_FIELD.get(t, t): section_from_table(t, document[t]) for t in touched}
        sc = replace(self, **parts)
        sc.plan  # noqa: B018 - validate the combination now
        return sc

    def __reduce__(self) -> tuple[type[Scenario], tuple[object, ...]]:
        """Pickle as the components (its configuration), not the resolved plan: small, rebuilt on first use."""
        return (Scenario, tuple(getattr(self, f.name) for f in fields(self)))

    @cached_property
    def _tables(self) -> JSONDict:
        """The resolved sections (TOML tables), for :meth:`with_`."""
        return self.to_mapping()

    # ---- what the components ask of the scenario ------------------------------------
    @property
    def arm(self) -> Arm:
        """The :class:`~scarapid.Arm` of the scenario."""
        return self.arm_spec.arm()

    def reference_at(self, t: ArrayLike) -> dict[str, FloatArray]:
        """The planned motion at times ``t`` (s): P, P_dot, P_ddot (m, m/s, m/s^2), q_d, q_d_dot, q_d_ddot."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        if t.size <= 4:  # the start state, the design pose: cached
            return _reference_at(self.arm_spec, self.reference, tuple(t.tolist()))
        return _reference_at.__wrapped__(self.arm_spec, self.reference, tuple(t.tolist()))

    def joint_inertia(self, payload_kg: float | None = None) -> FloatArray:
        """M_kk at the reference's start pose with tip mass ``payload_kg`` (default: the payload's mean), kg*m^2."""
        key = _inertia_key(self, payload_kg)
        hit = _INERTIA.get(key)
        if hit is not None:
            return hit.copy()
        arm_spec, reference, a, ip = key
        arm = self.arm.with_params(m_p=a, I_p=ip)
        q0 = self.reference_at([0.0])["q_d"][0]
        out = np.diag(arm.mass_matrix(q0))
        _remember(key, out)
        return out

    def joint_damping(self) -> FloatArray:
        """The arm's viscous joint damping per joint (C1, C2; a chain's j<i>_damping), N*m*s/rad."""
        return np.array([self.arm.params[n] for n in self.arm._damping_names])

    def riccati_design(self, rho: float, eta: float) -> RiccatiDesign:
        """Ngamsom's Riccati design on this scenario's operating set (cached).

        Parameters
        ----------
        rho : float
            Design weight rho > 0.
        eta : float
            Gain multiplier eta >= 1.
        """
        return _riccati(self.arm_spec, self.reference, self.payload, self.uncertainty, self.t_end, rho, eta)

    def robust_design(self, rho_range: tuple[float, float], eta_range: tuple[float, float], n: int) -> RobustDesign:
        """The Riccati design whose gain has the largest decay rate certified on the sampled operating set (cached).

        Over a log-spaced n x n grid of (rho, eta) and a local refinement, the decay rate of each
        gain is the LMI's (a common quadratic Lyapunov function of the sampled closed loops,
        :func:`scarapid.design.robust.robust_design`); the best design's P is re-verified on
        an independent random sample. Needs the ``lmi`` extra (cvxpy, Clarabel).

        Parameters
        ----------
        rho_range : (float, float)
            Range of the Riccati weight rho > 0 searched.
        eta_range : (float, float)
            Range of the gain multiplier eta >= 1 searched.
        n : int
            Grid values along each axis.
        """
        return _robust(self.arm_spec, self.reference, self.payload, self.uncertainty, self.t_end,
                       (rho_range[0], rho_range[1]), (eta_range[0], eta_range[1]), int(n))

    def error_bounds(self) -> ErrorBounds:
        """The element-wise extremes of the error linearisation over the scenario's operating set, sampled.

        The operating set is the ``[uncertainty]`` section's (absent keys: the payload's own range
        over time, the reference's design window, no parameter varied): sampled on a grid, every
        extremum refined by a bounded local search (:func:`scarapid.design.operating_set.error_bounds`).
        ``matrices()`` gives A_lower, A_upper, B_lower, B_upper; ``box()`` the uncertain model of
        the Riccati design.
        """
        from scarapid.design.operating_set import error_bounds  # keeps scipy out of import scarapid

        lin, window, mp_range, ranges = _operating_set(
            self.arm_spec, self.reference, self.payload, self.uncertainty, self.t_end
        )
        return error_bounds(lin, window, mp_range, param_ranges=ranges)

    def error_linearization(
        self, t: ArrayLike, payload_kg: ArrayLike | None = None, params: Mapping[str, float] | None = None
    ) -> tuple[FloatArray, FloatArray]:
        """The tracking-error dynamics linearised along the reference: x_dot = A x + B tau (Ngamsom's Eq. 2-4).

        The state is x = (int e, e, e_dot) with e = q_d - q, 3n entries for an n-joint arm;
        about exact tracking at zero torque, A's last n rows are the Jacobians of the forward
        dynamics in q and q_dot along q_d(t), B's the negated Jacobian in the torque. The reference
        stays the scenario's (the planned joint motion); ``params`` changes the arm it drives.

        Parameters
        ----------
        t : float or array_like
            Time(s) along the reference, s.
        payload_kg : float or array_like, optional
            Tip mass at each time, kg (default: the scenario's payload m_p(t)); its inertia follows
            the payload's rule.
        params : mapping, optional
            Arm parameter overrides by name (SI units; derived defaults follow), e.g. ``{"m1": 9.0}``.

        Returns
        -------
        A : ndarray, shape (3n, 3n) or (N, 3n, 3n)
            State matrix, SI units (1/s^2, 1/s, 1).
        B : ndarray, shape (3n, n) or (N, 3n, n)
            Input matrix, 1/(kg*m^2) for revolute joints.

        Raises
        ------
        ParameterError
            For a non-finite time, a negative or non-finite payload, a name the arm does not declare
            (or the payload's m_p, I_p: give ``payload_kg``), or a value outside its domain.
        """
        scalar = np.ndim(t) == 0
        ts = np.atleast_1d(V.real_array(t, "t (s)")).reshape(-1)
        if payload_kg is None:
            a, b, w, phi = self.payload.law(self)
            mp = a + b * np.sin(w * ts + phi)
        else:
            mp = np.atleast_1d(V.real_array(payload_kg, "payload_kg (kg)")).reshape(-1)
            if mp.size == 1:
                mp = np.full(ts.size, mp[0])
            if mp.size != ts.size:
                raise ParameterError(f"payload_kg has {mp.size} values for {ts.size} times")
            if np.any(mp < 0):
                raise ParameterError(f"payload_kg must be >= 0 kg, got min {mp.min():g} kg")
        changes = _param_changes(self.arm_spec, params)
        A, B = _error_lin(self.arm_spec, self.reference, self.payload, changes)(ts, mp)
        return (A[0], B[0]) if scalar else (A, B)

    # ---- resolution ---------------------------------------------------------------------
    @property
    def t_end(self) -> float:
        """The horizon, s."""
        return _horizon(self.simulation, self.reference)

    @property
    def digital(self) -> bool:
        """True for a digital (sampled) controller."""
        return self.controller.sample_time_s is not None

    @property
    def rhs(self) -> str:
        """The generated closed loop this scenario integrates (built on demand if not shipped: see
        :mod:`scarapid.scenario.loops`)."""
        key = loop_key(self)
        if self.digital and key[3] == "II":
            raise ParameterError(
                "[controller] formulation = 'II' differentiates the control law: a digital controller needs "
                "formulation 'I'"
            )
        return closed_loop(key)

    def params(self) -> dict[str, float]:
        """The named entries of the closed loop's parameter vector."""
        return self._params()[0]

    def _params(self) -> tuple[dict[str, float], tuple[str, ...]]:
        """:meth:`params` and the names of the controller's entries (its law's, not its sampling's)."""
        prm = dict(_cached(_arm_params, (self.arm_spec,)))
        prm.update(self.payload.params(self))
        prm.update(_reference_params(self.arm_spec, self.reference))
        law = self.controller.params(self)
        prm.update(law)
        Ts = self.controller.sample_time_s
        prm.update(_cached(_plant_params, (self.actuator, self.friction, self.sensor, Ts, self.arm_spec)))
        prm.update(self.controller.digital_params(self))
        return prm, tuple(law)

    @cached_property
    def plan(self) -> Plan:
        """The resolved run (kernel, parameters, initial state, grids, disturbance); validates everything."""
        if isinstance(self.reference, Lspb | Planned):
            check_arm(self)  # (a chain that cannot plan the tip: refused before its path is checked)
            _check_path(self.reference, self.arm_spec)
        self.controller.check_sampling()
        self.uncertainty.check(self.arm_spec, self.t_end)
        if getattr(self.controller, "formulation", None) == "II" and self.actuator.torque_limit_Nm is not None:
            raise ParameterError(
                "[actuator] torque_limit_Nm: formulation 'II' differentiates the control law, which a saturation "
                "makes non-smooth; use formulation 'I'"
            )
        rhs = self.rhs
        prm, law = self._params()
        p = pack_params(signature(rhs), prm)
        Ts = self.controller.sample_time_s
        grid = _cached(_grid, (rhs, self.arm_spec, self.reference, Ts, self.disturbance,
                               self.sensor if Ts is not None else None, self.simulation))
        x0 = self._initial_state(rhs, p, grid.u[0, :self.arm.n_joints])
        if grid.t_move is not None:
            _cached(_check_samples, (self.requirement, grid))
        return Plan(rhs, grid.timepts, grid.breaks, grid.u, x0, p, grid.options, grid.t_move, law, grid.key)

    def _initial_state(self, rhs: str, p: FloatArray, u0: FloatArray) -> FloatArray:
        x = _cached(_start, (rhs, self.initial, self.arm_spec, self.reference, self.controller.sample_time_s))
        if closed_loop_entry(rhs)["state"] != "joint_accel":
            return x
        x = x.copy()  # q_ddot(0) of formulation I at that state (same parameters)
        key_i = (self.arm.name, self.reference.generated_reference, self.controller.kind, "I", False)
        rhs_i = closed_loop(key_i)
        f = evaluate(rhs_i, np.zeros((1, 1)), x.reshape(1, -1), u0.reshape(1, -1), p.reshape(1, -1))[0][0]
        x[4:] = f[2:4]
        return x

    # ---- running ------------------------------------------------------------------------------
    def run(self) -> ScenarioResult:
        """Simulate the scenario; returns a :class:`~scarapid.scenario.results.ScenarioResult`.

        Raises
        ------
        IntegrationError
            If the run diverges, underflows its step or hits the step limit.
        """
        res = execute([self], n_threads=1, on_failure="flag")
        if res.failures:
            raise IntegrationError(res.failures[0])
        return res.results[0]

    def linearize(
        self, t: ArrayLike = 0.0, *, x: ArrayLike | None = None, u: ArrayLike | None = None
    ) -> control.StateSpace | list[control.StateSpace]:
        """The coupled closed loop linearised about exact tracking, as a named ``control.StateSpace``.

        At time ``t`` along the reference (a time after a Cartesian move: at
        rest at its end pose), or along it for an array of times (a list of
        systems); see :func:`scarapid.control.closed_loop_linearization`. A
        digital controller gives the discrete-time system (dt = T_s), with
        z-plane ``poles()``; :meth:`margins` gives its per-joint margins.

        Parameters
        ----------
        t : float or array_like
            Time(s) along the reference, s (default: 0).
        x : array_like, optional
            State(s) in the loop's own layout (default: exact tracking).
        u : array_like, optional
            Disturbance torque (2,), N*m (default: 0).
        """
        return closed_loop_linearization(self, t, x=x, u=u)

    def margins(self, t: float = 0.0, *, u: ArrayLike | None = None) -> list[JSONDict]:
        """Gain and phase margins per joint of the sampled (digital) loop at time ``t``.

        Each joint's loop is cut at its torque with the others closed; see
        :func:`scarapid.control.joint_margins`.

        Parameters
        ----------
        t : float
            Time along the reference, s (default: 0).
        u : array_like, optional
            Disturbance torque (n,), N*m (default: 0).
        """
        return joint_margins(self, t, u=u)

    def __repr__(self) -> str:
        c = self.controller
        return (
            f"Scenario({self.name or 'unnamed'!r}: arm {self.arm.name} ({self.arm.convention}), reference "
            f"{self.reference.kind}, controller {c.kind}, payload {self.payload.kind}, disturbance "
            f"{self.disturbance.kind}, {self.simulation.method} over {self.t_end:g} s)"
        )


@lru_cache(maxsize=1024)
def _reference_at(arm_spec: ArmSpec, reference: Reference, t: tuple[float, ...]) -> dict[str, FloatArray]:
    arm = arm_spec.arm()
    name = reference_function(arm.name, reference.generated_reference)
    sig = signature(name)
    prm = {**arm.params, **reference.params(_Probe(arm_spec, reference, None))}
    p = np.array([[prm[n] for n in sig.params]])
    out = evaluate(name, np.array(t, dtype=float).reshape(-1, 1), p)
    for a in out:
        a.setflags(write=False)
    return dict(zip((n for n, _ in sig.outputs), out, strict=True))


@lru_cache(maxsize=256)
def _check_path(reference: Lspb | Planned, arm_spec: ArmSpec) -> None:
    try:
        reference.path().check(arm_spec.arm())
    except TrajectoryError as exc:
        raise TrajectoryError(f"[reference]: {exc}") from None


@lru_cache(maxsize=32)
def _riccati(
    arm_spec: ArmSpec, reference: Reference, payload: Payload, uncertainty: Uncertainty, t_end: float, rho: float,
    eta: float,
) -> RiccatiDesign:
    from scarapid.design.operating_set import riccati  # keeps scipy out of import scarapid

    lin, window, mp_range, ranges = _operating_set(arm_spec, reference, payload, uncertainty, t_end)
    return riccati(lin, window, mp_range, rho, eta, param_ranges=ranges)


def _periodic(sc: Scenario) -> tuple[float | None, str]:
    """(period s, '') of the scenario's own loop when its reference and payload are periodic, else (None, why)."""
    ref = sc.reference
    if not isinstance(ref, Sinusoid):
        return None, f"the reference {ref.kind!r} is not periodic"
    w = set(ref.frequency_rad_s) - {0.0}
    if len(w) != 1:
        return None, "the joints' sinusoids have no common frequency" if w else "the reference holds still"
    period = 2 * math.pi / w.pop()
    _, b, wp, _ = sc.payload.law(sc)
    if b != 0 and wp > 0:
        cycles = period * wp / (2 * math.pi)
        if round(cycles) < 1 or abs(cycles - round(cycles)) > 1e-9 * cycles:
            return None, f"the payload's period {2 * math.pi / wp:.6g} s does not divide the reference's {period:.6g} s"
    return period, ""


@lru_cache(maxsize=8)
def _robust(
    arm_spec: ArmSpec, reference: Reference, payload: Payload, uncertainty: Uncertainty, t_end: float,
    rho_range: tuple[float, float], eta_range: tuple[float, float], n: int,
) -> RobustDesign:
    from scarapid.design.lyapunov import lmi_skipped
    from scarapid.design.robust import LoopForm, robust_design  # keeps scipy out of import scarapid

    skipped = lmi_skipped(True)
    if skipped is not None:
        raise ParameterError(f"[controller] design = 'robust' certifies each gain by the LMI: {skipped}")
    lin, window, mp_range, ranges = _operating_set(arm_spec, reference, payload, uncertainty, t_end)
    period, _ = _periodic(_Probe(arm_spec, reference, payload))  # type: ignore[arg-type]
    form = LoopForm("pid", lin, np.zeros((2, 6)), window, mp_range, ranges)
    return robust_design(form, period is not None and window == (0.0, period), rho_range, eta_range, n)


def _operating_set(
    arm_spec: ArmSpec, reference: Reference, payload: Payload, uncertainty: Uncertainty, t_end: float
) -> tuple[ErrorLinearization, tuple[float, float], tuple[float, float], tuple[tuple[str, float, float], ...]]:
    """The linearisation, time window (s), payload range (kg) and parameter intervals a design covers."""
    sc = _Probe(arm_spec, reference, payload)
    lin = _error_lin(arm_spec, reference, payload, ())
    window = uncertainty.window_s if uncertainty.window_s is not None else reference.design_window(t_end)
    mp_range = uncertainty.payload_kg if uncertainty.payload_kg is not None else payload.mass_range(sc)
    ranges = uncertainty.param_ranges(arm_spec) if uncertainty.varies_params else ()
    return lin, window, mp_range, ranges


@lru_cache(maxsize=64)
def _error_lin(
    arm_spec: ArmSpec, reference: Reference, payload: Payload, changes: tuple[tuple[str, float], ...]
) -> ErrorLinearization:
    """The error linearisation of the arm (its parameters ``changes`` changed) along the reference."""
    from scarapid.design.operating_set import ErrorLinearization  # keeps scipy out of import scarapid

    sc = _Probe(arm_spec, reference, payload)
    name = reference_function(sc.arm.name, reference.generated_reference)
    prm = {**sc.arm.params, **reference.params(sc)}
    ref_p = np.array([[prm[n] for n in signature(name).params]])
    arm = sc.arm.with_params(**dict(changes)) if changes else sc.arm
    return ErrorLinearization(sc.arm.name, arm.params, (name, ref_p), payload.inertia(sc), arm)


def _param_changes(arm_spec: ArmSpec, params: Mapping[str, float] | None) -> tuple[tuple[str, float], ...]:
    """``params`` of :meth:`Scenario.error_linearization` checked: declared names, finite numbers, the arm valid."""
    if params is None:
        return ()
    if not isinstance(params, Mapping):
        raise ParameterError(f"params must be a mapping of arm parameters by name, got {type(params).__name__}")
    arm = arm_spec.arm()
    valid = [n for n in arm.params if n not in ("m_p", "I_p")]
    out = []
    for name, v in params.items():
        if name in ("m_p", "I_p"):
            raise ParameterError(f"params: the payload's {name} is given by payload_kg (kg), not params")
        if name not in valid:
            raise ParameterError(f"params: model {arm.name!r} has no parameter {name!r}; valid: {', '.join(valid)}")
        out.append((name, config.convert(float, v, f"params {name}")))
    changes = tuple(out)
    try:
        arm.with_params(**dict(changes))
    except ParameterError as exc:
        raise ParameterError(f"params: {exc}") from None
    return changes


@dataclass(frozen=True)
class _Probe:
    """The parts of a scenario a design needs before the controller exists (a ``HasArm``)."""

    arm_spec: ArmSpec
    reference: Reference
    payload: Payload | None

    @property
    def arm(self) -> Arm:
        return self.arm_spec.arm()


# ---- the resolved pieces of a plan, shared by every scenario that has the same parts ----------
_K = TypeVar("_K", bound=Hashable)
_R = TypeVar("_R")


#: the last key and result of each cached piece: the variations of a batch share their parts as objects
_LAST: dict[Callable[..., Any], tuple[tuple[object, ...], Any]] = {}


def _cached(fn: Callable[[_K], _R], key: _K) -> _R:
    """``fn(key)`` for a tuple ``key`` through its cache; a key that does not hash (a list inside) is computed."""
    last = _LAST.get(fn)
    parts = cast("tuple[object, ...]", key)
    if last is not None and len(last[0]) == len(parts) and all(a is b for a, b in zip(last[0], parts)):
        return cast("_R", last[1])
    try:
        hash(key)
    except TypeError:
        return cast("_R", cast(Any, fn).__wrapped__(key))  # (an lru_cache's function, uncached)
    out = fn(key)
    _LAST[fn] = (parts, out)
    return out


@lru_cache(maxsize=64)
def _arm_params(key: tuple[ArmSpec]) -> dict[str, float]:
    """The arm's entries of the parameter vector (the payload's m_p and I_p are the payload's)."""
    return {k: v for k, v in key[0].arm().params.items() if k not in ("m_p", "I_p")}


@lru_cache(maxsize=64)
def _plant_params(key: tuple[Actuator, Friction, Sensor, float | None, ArmSpec]) -> dict[str, float]:
    """The actuator's, friction's and sensor's entries of the parameter vector (they ask only for the sampling
    and the arm's joints)."""
    actuator, friction, sensor, Ts, arm_spec = key
    sc = _Sampled(Ts, arm_spec)
    prm: dict[str, float] = {}
    for comp in (actuator, friction, sensor):
        prm.update(comp.params(cast("ScenarioContext", sc)))
    return prm


@dataclass(frozen=True)
class _Sampled:
    """What the plant's components ask of the scenario: whether (and how often) its controller samples, and
    the arm (its joints)."""

    sample_time_s: float | None
    arm_spec: ArmSpec

    @property
    def controller(self) -> _Sampled:
        return self

    @property
    def arm(self) -> Arm:
        return self.arm_spec.arm()


@lru_cache(maxsize=256)
def _reference_params(arm_spec: ArmSpec, reference: Reference) -> dict[str, float]:
    """The reference's entries of the parameter vector (a path validated once, not per variation)."""
    return reference.params(_Probe(arm_spec, reference, None))


#: M_kk at a reference's start pose by (arm, reference, tip mass, tip inertia): what a pole placement designs on
_INERTIA: dict[tuple[ArmSpec, Reference, float, float], FloatArray] = {}
_INERTIA_MAX = 4096


def _inertia_key(sc: Scenario, payload_kg: float | None) -> tuple[ArmSpec, Reference, float, float]:
    a = sc.payload.law(sc)[0] if payload_kg is None else payload_kg
    ip, k = sc.payload.inertia(sc)
    return sc.arm_spec, sc.reference, a, ip + k * a


def _remember(key: tuple[ArmSpec, Reference, float, float], value: FloatArray) -> None:
    if len(_INERTIA) >= _INERTIA_MAX:
        _INERTIA.clear()
    _INERTIA[key] = _frozen(value.copy())


def _warm_designs(scenarios: Sequence[Scenario]) -> None:
    """The inertias the pole-placement designs of ``scenarios`` ask for, computed in one compiled call per arm.

    Each variation of a payload sweep designs its gains on M_kk at its own tip mass (Eq. 29 with
    ``design_payload_kg`` absent): instead of building an arm and evaluating its mass matrix per
    variation, the rows of the arm's parameter vector with each (m_p, I_p) go through the kernel at
    once. Bitwise what :meth:`Scenario.joint_inertia` computes per variation (the same kernel on the
    same inputs); a design refused later is refused there, with its message.
    """
    todo: dict[tuple[ArmSpec, Reference], set[tuple[float, float]]] = {}
    pid: list[Scenario] = []
    for sc in scenarios:
        c = sc.controller
        if not (isinstance(c, Pid) and c.design == "pole_placement"):
            continue
        try:
            arm_spec, reference, a, ip = _inertia_key(sc, c.design_payload_kg)
        except ScarapidError:
            continue  # (the plan says why)
        pid.append(sc)
        if (arm_spec, reference, a, ip) not in _INERTIA:
            todo.setdefault((arm_spec, reference), set()).add((a, ip))
    if len(_INERTIA) + sum(map(len, todo.values())) > _INERTIA_MAX:
        _INERTIA.clear()  # (room for the whole block: none of it is dropped before its plan reads it)
    for (arm_spec, reference), masses in todo.items():
        if len(masses) < 2:
            continue
        arm = arm_spec.arm()
        name = f"{arm.name}_mass_matrix"
        sig = signature(name)
        pairs = sorted(masses)
        try:
            first = arm.with_params(m_p=pairs[0][0], I_p=pairs[0][1])
            q0 = _reference_at(arm_spec, reference, (0.0,))["q_d"]
        except ScarapidError:
            continue
        im, ii = sig.params.index("m_p"), sig.params.index("I_p")
        row = np.array([arm.params[n] for n in sig.params])
        P = np.repeat(row[None, :], len(pairs), axis=0)
        P[:, im], P[:, ii] = [m for m, _ in pairs], [i for _, i in pairs]
        if not np.array_equal(P[0], [first.params[n] for n in sig.params]):
            continue  # the arm derives another parameter from the tip mass: each variation builds its own
        try:
            check_param_rows(sig, P)
        except ParameterError:
            continue
        M = evaluate(name, q0, P)[0]  # (n, 4): column-major 2 x 2 per row
        for (a, ip), m in zip(pairs, M):
            _remember((arm_spec, reference, a, ip), m[[0, 3]])
    designs = []
    for sc in pid:
        c = cast(Pid, sc.controller)
        J = _INERTIA.get(_inertia_key(sc, c.design_payload_kg))
        if J is not None:
            designs.append((J, sc.joint_damping(), c.p_per_s, c.zeta, c.omega_n_rad_s))
    if len(designs) > 1:
        place_gains(*(np.array([d[k] for d in designs], dtype=float) for k in range(5)))


def _horizon(simulation: Simulation, reference: Reference) -> float:
    """``[simulation] t_end``, else the reference's own horizon, s."""
    t = simulation.t_end if simulation.t_end is not None else reference.horizon()
    if t is None:
        raise ParameterError(f"[simulation] t_end is needed with a {reference.kind!r} reference")
    return t


def _frozen(a: FloatArray) -> FloatArray:
    a.setflags(write=False)  # shared by every plan with these parts
    return a


@dataclass(frozen=True)
class _Timing:
    """What a run's time grids depend on: its kernel, reference, sampling, disturbance, noise and options."""

    rhs: str
    arm_spec: ArmSpec
    reference: Reference
    Ts: float | None  # [controller] sample_time_s
    disturbance: Disturbance
    sensor: Sensor | None  # a digital loop's (its noise draws)
    simulation: Simulation

    @property
    def arm(self) -> Arm:
        return self.arm_spec.arm()

    @property
    def t_end(self) -> float:
        return _horizon(self.simulation, self.reference)

    def n_times(self, t_end: float, opts: SimOptions) -> tuple[int, str]:
        """The number of output times and the key that sets them (as ``key = value over t_end``)."""
        s = self.simulation
        # (opts.dt: a fixed-step method has one)
        dt_out = s.output_dt if s.output_dt is not None else (cast(float, opts.dt) if opts.fixed_step else t_end / 1000)
        n = t_end / dt_out
        where = "[simulation] output_dt" if s.output_dt is not None else "[simulation] dt"
        if abs(n - round(n)) > _GRID_TOL * max(1.0, n) or round(n) < 1:
            raise ParameterError(f"[simulation] t_end = {t_end:g} s must be a whole number of {where} = {dt_out:g} s")
        n = int(round(n))
        if opts.fixed_step:
            steps = t_end / cast(float, opts.dt)
            if steps > opts.max_steps:
                raise ParameterError(
                    f"[simulation] t_end = {t_end:g} s with dt = {opts.dt:g} s needs {steps:.4g} steps, more than "
                    f"[simulation] max_steps = {opts.max_steps}; use a larger dt or raise max_steps"
                )
        return n + 1, f"{where} = {dt_out:g} s over [simulation] t_end = {t_end:g} s ({n + 1} output times)"

    def check_size(self, t_end: float, n_times: int, where: str, n_kinks: int, opts: SimOptions) -> None:
        """Refuse a run whose breakpoints exceed the step budget or whose arrays would not fit, counted first."""
        n_sw = self.disturbance.n_switches(t_end)
        Ts = self.Ts
        n_samp = 0
        if Ts is not None:
            n_samp = int(np.floor(t_end / Ts * (1 + 1e-12))) if Ts * 2.0**62 > t_end else 2**62
        n_seg = n_sw + n_samp + n_kinks + 1
        if n_samp > n_sw:
            drive = f"[controller] sample_time_s = {Ts:g} s ({n_samp} samples)"
        else:
            drive = f"{self.disturbance.switch_key()} ({n_sw} switches)"
        drive += f" over [simulation] t_end = {t_end:g} s"
        osig = signature(closed_loop_entry(self.rhs)["outputs"])
        n_out = sum(osig.size_out(j) for j in range(len(osig.outputs)))
        items = V.footprint(1, n_times, signature(self.rhs).size_in(1), n_segments=n_seg,
                            n_inputs=5 if Ts is not None else 2, n_outputs=n_out)
        keys = {"states": where, "outputs": where, "output grid": where, "breakpoints": drive}
        V.check_footprint(items, keys, "use fewer output times, switches or samples, or a shorter t_end")
        if n_seg > opts.max_steps:
            raise ParameterError(
                f"{drive} makes {n_seg} segments between breakpoints, at least one step each: more than "
                f"[simulation] max_steps = {opts.max_steps}; use fewer switches or samples, or raise max_steps"
            )

    def samples(
        self, switches: FloatArray, u_dist: FloatArray, kinks: list[float], t_end: float, opts: SimOptions
    ) -> tuple[FloatArray, FloatArray]:
        """Breakpoints and per-segment inputs of a digital loop: the samples join the switches and kinks.

        u = (T_d (2), the sample's noise draws (2), 1 if the segment starts at a sample else 0).
        """
        Ts = cast(float, self.Ts)  # a digital controller's
        if Ts > t_end:
            raise ParameterError(
                f"[controller] sample_time_s = {Ts:g} s is longer than the horizon [simulation] t_end = {t_end:g} s"
            )
        n = int(np.floor(t_end / Ts * (1 + 1e-12)))
        samples = Ts * np.arange(n + 1)
        dt = cast(float, opts.dt)  # (read with a fixed-step method, which has one)
        if opts.fixed_step and abs(Ts / dt - round(Ts / dt)) > 1e-9 * Ts / dt:
            raise ParameterError(
                f"[controller] sample_time_s = {Ts:g} s must be a whole number of [simulation] dt = {opts.dt:g} s"
            )
        tol = 1e-9 * Ts
        inside = samples[(samples > tol) & (samples < t_end - tol)]
        extra = [b for b in (*switches, *kinks) if np.min(np.abs(inside - b), initial=np.inf) > tol]
        breaks = np.unique(np.concatenate([inside, np.asarray(extra, dtype=float)]))
        starts = np.concatenate([[0.0], breaks])
        nj = self.arm.n_joints
        u = np.zeros((starts.size, 2 * nj + 1))  # (T_d, the noise draws, the sample flag)
        u[:, :nj] = u_dist[np.searchsorted(switches, starts + tol, side="right")]
        k = np.rint(starts / Ts)
        at_sample = np.abs(starts - k * Ts) <= tol
        noise = cast(Sensor, self.sensor).noise(n + 1, nj)  # (a digital loop's)
        u[at_sample, nj:2 * nj] = noise[k[at_sample].astype(int)]
        u[:, 2 * nj] = at_sample
        return breaks, u


@dataclass(frozen=True, eq=False)  # (compared and hashed as itself: one per distinct timing, from _grid)
class _Grid:
    """A run's time grids: options, output times, breakpoints, the input per segment, the move's end."""

    options: SimOptions
    timepts: FloatArray
    breaks: FloatArray
    u: FloatArray
    t_move: float | None
    key: tuple[str, bytes, bytes, SimOptions]  # Plan.group_key


@lru_cache(maxsize=64)
def _grid(key: tuple[str, ArmSpec, Reference, float | None, Disturbance, Sensor | None, Simulation]) -> _Grid:
    """The time grids of a :class:`_Timing`, checked (size, step budget, sampling), once per distinct timing."""
    tm = _Timing(*key)
    opts = tm.simulation.options()
    t_end = tm.t_end
    kinks = [] if opts.fixed_step else [k for k in tm.reference.kinks(tm) if 0 < k < t_end]
    n_times, where = tm.n_times(t_end, opts)
    tm.check_size(t_end, n_times, where, len(kinks), opts)  # before any array is built
    timepts = np.linspace(0.0, t_end, n_times)
    switches, u_dist = tm.disturbance.schedule(t_end, tm.arm.n_joints)
    if tm.Ts is not None:
        breaks, u = tm.samples(np.asarray(switches, dtype=float), u_dist, kinks, t_end, opts)
    else:
        breaks, u = _merge(np.asarray(switches, dtype=float), u_dist, kinks, t_end)
    t_move = cast(float, tm.reference.horizon()) if tm.reference.cartesian else None  # a Cartesian move's end
    timepts, breaks, u = (_frozen(np.array(a, dtype=float)) for a in (timepts, breaks, u))
    return _Grid(opts, timepts, breaks, u, t_move, (tm.rhs, timepts.tobytes(), breaks.tobytes(), opts))


@lru_cache(maxsize=64)
def _check_samples(key: tuple[Requirement, _Grid]) -> None:
    """Refuse a requirement that cannot be judged on the grid of a Cartesian move (once per pair)."""
    req, grid = key
    t_move, timepts = cast(float, grid.t_move), grid.timepts
    N = req.J_samples
    if t_move > timepts[-1] * (1 + _GRID_TOL):
        raise ParameterError(
            f"[simulation] t_end = {timepts[-1]:g} s ends before the move ([reference] t_f_s = {t_move:g} s)"
        )
    step = timepts[1] - timepts[0]
    if grid_stride(t_move / N, step) is not None:
        return
    if req.J_max_mm2 is not None:  # without a J requirement, J is reported as not evaluated instead
        raise ParameterError(j_off_grid(t_move, N, step))
    if req.e_tf_max_mm is not None and grid_stride(t_move, step) is None:
        raise ParameterError(
            f"[requirement] e_tf_max_mm needs the end of the move t_f = {t_move:g} s on the output grid of "
            f"{step:g} s"
        )


@lru_cache(maxsize=256)
def _start(key: tuple[str, Initial, ArmSpec, Reference, float | None]) -> FloatArray:
    """The initial state in the loop's own layout (for ``joint_accel``: q_ddot(0) still to fill)."""
    rhs, ini, arm_spec, reference, Ts = key
    ref = _reference_at(arm_spec, reference, (0.0,))
    qd0, qdd0 = ref["q_d"][0], ref["q_d_dot"][0]
    n = qd0.size
    zero = np.zeros(n)
    q_rad, qd_rad_s, error_rad, error_rate, integral = (
        None if v is None else np.array(v, dtype=float)
        for v in (per_joint(n, ini, k) for k in ("q_rad", "qd_rad_s", "error_rad", "error_rate_rad_s",
                                                  "integral_rad_s")))
    if error_rad is not None:
        e = error_rad
        ed = zero if error_rate is None else error_rate
    elif q_rad is not None:
        e = qd0 - q_rad
        ed = qdd0 - (zero if qd_rad_s is None else qd_rad_s)
    else:
        e, ed = zero, zero
    xi = cast("FloatArray", integral)
    layout = closed_loop_entry(rhs)["state"]
    if layout == "digital":
        # (q, q_dot, memory): no torque held yet, the integral, and the memory of a controller that has
        # been sampling the arm moving at q_dot(0) (so the first velocity estimate is q_dot(0), no kick)
        if q_rad is None:
            q, qd = qd0 - e, qdd0 - ed
        else:
            q, qd = q_rad, zero if qd_rad_s is None else qd_rad_s
        return _frozen(np.concatenate([q, qd, zero, xi, q - cast(float, Ts) * qd, qd, zero, zero]))
    if layout == "error":
        return _frozen(np.concatenate([xi, e, ed]))
    if error_rad is not None or q_rad is None:
        q, qd = qd0 - e, qdd0 - ed
    else:
        q, qd = q_rad, zero if qd_rad_s is None else qd_rad_s
    return _frozen(np.concatenate([q, qd, xi]))


def _merge(switches: FloatArray, u_dist: FloatArray, kinks: list[float], t_end: float) -> tuple[FloatArray, FloatArray]:
    """Breakpoints (disturbance switches and reference kinks) and the disturbance on every segment."""
    tol = 1e-12 * t_end
    extra = [k for k in kinks if switches.size == 0 or np.min(np.abs(switches - k)) > tol]
    if not extra:
        return switches, u_dist
    breaks = np.unique(np.concatenate([switches, extra]))
    starts = np.concatenate([[-np.inf], breaks])
    return breaks, u_dist[np.searchsorted(switches, starts, side="right")]


def load_scenario(
    source: str | PathLike[str] | Mapping[str, object], overrides: Mapping[str, object] | None = None
) -> Scenario:
    """A scenario from a TOML file, a preset name or a mapping, strictly.

    Parameters
    ----------
    source : str, path or mapping
        A path to a ``.toml`` file, the name of a shipped preset (see
        :func:`scarapid.presets`) or a mapping of sections.
    overrides : mapping, optional
        ``{"section.key": value}`` changes applied before validation (as
        ``scarapid run --set section.key=value``).

    Raises
    ------
    ParameterError
        For a missing or invalid file, an unknown preset, and every invalid
        section, key, type or value (the message names the key).
    """
    if isinstance(source, Mapping):
        document, name = copy.deepcopy(dict(source)), ""
    elif isinstance(source, str) and source in presets.names():
        document, name = presets.document(source), source
    else:
        path = Path(source)
        if path.suffix != ".toml" and not path.exists():
            raise ParameterError(
                f"{source!r} is neither a scenario file nor a preset; presets: {', '.join(presets.names())}"
            )
        document, name = config.read_toml(path), path.stem
        arm = document.get("arm")
        if isinstance(arm, dict) and isinstance(arm.get("urdf"), str) and not Path(arm["urdf"]).is_absolute():
            arm["urdf"] = str(path.parent / arm["urdf"])  # a chain's URDF beside its scenario file
    if overrides:
        document = config.apply(document, overrides, "override")
    return Scenario.from_mapping(document, name=name)


# ---- execution ------------------------------------------------------------------------------
def execute(
    scenarios: Sequence[Scenario],
    *,
    n_threads: int | None,
    on_failure: str,
    signals: bool = True,
    prepare_s: float = 0.0,
) -> BatchScenarioResult:
    """Run scenarios as compiled batches (one per group sharing kernel, grid and options).

    Returns a :class:`~scarapid.scenario.results.BatchScenarioResult` in the
    order of ``scenarios``.

    Parameters
    ----------
    n_threads : int or None
        Threads of the compiled batches (None: all cores).
    on_failure : str
        "raise" on the first failed run or "flag" it in the result.
    signals : bool
        Keep every run's signals (False: metrics only, less memory).
    prepare_s : float
        Seconds already spent preparing the scenarios (reported in ``timing``).
    """
    t0 = time.perf_counter()
    plans = [s.plan for s in scenarios]
    groups: dict[tuple[str, bytes, bytes, SimOptions], list[int]] = {}
    for i, pl in enumerate(plans):
        groups.setdefault(pl.group_key(), []).append(i)
    _check_batch(scenarios, plans, groups, signals)
    results: list[ScenarioResult | None] = [None] * len(plans)
    status = np.zeros(len(plans), dtype=int)
    failures: dict[int, str] = {}
    timing = {"prepare_s": prepare_s + time.perf_counter() - t0, "simulate_s": 0.0, "evaluate_s": 0.0}
    for idx in groups.values():
        first = plans[idx[0]]
        t1 = time.perf_counter()
        res = simulate_batch(  # the plans were checked: straight to the compiled core
            first.rhs, first.timepts, np.array([plans[i].x0 for i in idx]), np.array([plans[i].p for i in idx]),
            u=np.array([plans[i].u for i in idx]), breakpoints=first.breaks, options=first.options,
            n_threads=n_threads, on_failure=on_failure, jump=closed_loop_entry(first.rhs).get("jump"), checked=True,
        )
        t2 = time.perf_counter()
        fails = {j: res.failures[j] for j in range(len(idx)) if res.status[j]}
        runs = read_runs(
            [scenarios[i] for i in idx], [plans[i] for i in idx], res.x, res.stats, fails, keep_signals=signals
        )
        for j, i in enumerate(idx):
            status[i] = res.status[j]
            if j in fails:
                failures[i] = fails[j]
            results[i] = runs[j]
        timing["simulate_s"] += t2 - t1
        timing["evaluate_s"] += time.perf_counter() - t2
    return BatchScenarioResult(list(scenarios), cast("list[ScenarioResult]", results), status, failures, timing)


def _group_footprint(plan: Plan, n_runs: int, signals: bool) -> dict[str, float]:
    osig = signature(closed_loop_entry(plan.rhs)["outputs"])
    return V.footprint(
        n_runs, plan.timepts.size, plan.x0.size, n_segments=plan.breaks.size + 1, n_inputs=plan.u.shape[1],
        n_outputs=sum(osig.size_out(j) for j in range(len(osig.outputs))), signals=signals,
    )


def _check_footprint(items: dict[str, float], sc: Scenario, n_runs: int, n_times: int) -> None:
    sim = sc.simulation
    grid = f"[simulation] output_dt = {sim.output_dt:g} s" if sim.output_dt is not None else "the output grid"
    what = f"a batch of {n_runs} runs x {n_times} output times ({grid}, [simulation] t_end = {sc.t_end:g} s)"
    hint = "run fewer variations at a time, pass signals=False (metrics only) or use fewer output times"
    V.check_footprint(items, {"states": what, "outputs": what, "output grid": what, "breakpoints": what}, hint)


def _check_batch(
    scenarios: Sequence[Scenario], plans: list[Plan], groups: dict[Any, list[int]], signals: bool
) -> None:
    """Refuse a batch whose arrays (states, outputs, inputs, breakpoints) would not fit, before any run."""
    if len(plans) < 2:
        return  # (one run: checked by its plan)
    items: dict[str, float] = {}
    for idx in groups.values():
        for k, v in _group_footprint(plans[idx[0]], len(idx), signals).items():
            items[k] = items.get(k, 0.0) + v
    _check_footprint(items, scenarios[0], len(plans), plans[0].timepts.size)


def check_batch_size(scenario: Scenario, n_runs: int, *, signals: bool = True) -> None:
    """Refuse, before any run, a batch of ``n_runs`` variations of ``scenario`` that would not fit in memory.

    Parameters
    ----------
    scenario : Scenario
        The runs' scenario (its variations share its grids).
    n_runs : int
        Runs of the batch.
    signals : bool
        Every run's signals kept (as :func:`run_batch`).

    Raises
    ------
    ParameterError
        Naming the key that sets the size and the bytes needed against those allowed.
    """
    n = V.count(n_runs, "n_runs")
    plan = scenario.plan
    _check_footprint(_group_footprint(plan, n, signals), scenario, n, plan.timepts.size)


def run_batch(
    scenario: Scenario,
    variations: _Variations,
    *,
    n_threads: int | None = None,
    signals: bool = True,
) -> BatchScenarioResult:
    """Many variations of one scenario in compiled batches; failures flagged per run.

    Parameters
    ----------
    scenario : Scenario
        The base scenario.
    variations : list of mappings, or mapping of arrays
        Either one override mapping per run (``[{"payload.mass_kg": 3.0}, ...]``,
        keys as in :meth:`Scenario.with_`), or ``{"section.key": values}``
        with one value per run for every key (all of the same length; a
        value may itself be a list, e.g. an array of shape (n, 2) for a pair).
    n_threads : int, optional
        Threads of the compiled batches (default: all cores); the results do
        not depend on it.
    signals : bool
        Keep every run's signals (default); ``False`` keeps the metrics only.

    Returns
    -------
    BatchScenarioResult
        Per-run results (``result[i]``), ``status`` (0 = ok), ``failures``
        (index -> message) and the metrics as columns (``metrics``). A
        variation that cannot be built (a design without a solution, an
        unreachable move: any :class:`~scarapid.errors.ScarapidError` but a
        :class:`~scarapid.errors.ParameterError`) is a failed run with status
        ``NOT_BUILT``; a malformed variation (unknown key, wrong type, value
        out of its range) raises ``ParameterError``.
    """
    t0 = time.perf_counter()
    rows = _variation_rows(variations)
    touched = {k.split(".", 1)[0].split("[", 1)[0] for r in rows for k in r}
    if not touched & _GRID_SECTIONS:  # every run has the base's grids: refuse before building any variation
        check_batch_size(scenario, len(rows), signals=signals)
    built, not_built = {}, {}
    for i, made in enumerate(build_variations(scenario, rows)):
        if isinstance(made, ParameterError):
            raise made
        if isinstance(made, ScarapidError):  # the combination has no solution: a failed run
            not_built[i] = f"{type(made).__name__}: {made}"
        else:
            built[i] = made
    prepare_s = time.perf_counter() - t0
    res = execute(list(built.values()), n_threads=n_threads, on_failure="flag", signals=signals, prepare_s=prepare_s)
    if not not_built:
        return res
    order = dict(zip(built, range(len(built))))
    results, status, failures = [], np.empty(len(rows), dtype=int), {}
    for i in range(len(rows)):
        if i in not_built:
            results.append(ScenarioResult(None, np.empty(0), None, [], failed_metrics(not_built[i]), {}, ""))
            status[i], failures[i] = NOT_BUILT, not_built[i]
        else:
            j = order[i]
            results.append(res.results[j])
            status[i] = res.status[j]
            if j in res.failures:
                failures[i] = res.failures[j]
    return BatchScenarioResult([built.get(i) for i in range(len(rows))], results, status, failures, res.timing)


#: the fields of a Scenario
_SCENARIO_FIELDS = tuple(f.name for f in fields(Scenario))

#: the sections whose keys may change a run's output grid, breakpoints or samples
_GRID_SECTIONS = frozenset({"simulation", "reference", "disturbance", "controller"})

#: ``status`` of a :func:`run_batch` variation that could not be built (its scenario is None)
NOT_BUILT = -1


def build_variations(base: Scenario, rows: Sequence[Mapping[str, object]]) -> list[Scenario | ScarapidError]:
    """``base.with_(row)`` for every row, or the error it raises; the same scenarios, built as data.

    A row that changes only numbers of the components (``section.key`` or
    ``section.key[i]``, no ``kind``, not ``[arm]``) keeps the base's other
    components as they are: each new value is converted and checked as the
    file format checks it, the component is copied with it (its own checks run
    again), and the plan reuses what is resolved once per distinct part (the
    time grids, the reference's path, the initial state). Any other row, and
    any row whose value is refused, goes through :meth:`Scenario.with_`, whose
    error is the one returned.

    Parameters
    ----------
    base : Scenario
        The scenario the rows change.
    rows : sequence of mappings
        ``{"section.key": value}`` per variation (see :meth:`Scenario.with_`).
    """
    out: list[Scenario | ScarapidError] = []
    for b0 in range(0, len(rows), _BLOCK):
        out += _build_block(base, rows[b0 : b0 + _BLOCK])
    return out


#: variations built at once (their designs computed together; fewer than the memos of the designs hold)
_BLOCK = 1024


def _build_block(base: Scenario, rows: Sequence[Mapping[str, object]]) -> list[Scenario | ScarapidError]:
    quick = [_quick_variant(base, row) if row else base for row in rows]
    _warm_designs([sc for sc in quick if sc is not None])
    out: list[Scenario | ScarapidError] = []
    for row, sc in zip(rows, quick):
        if sc is not None:
            try:
                sc.plan  # noqa: B018 - validate the combination now
                out.append(sc)
                continue
            except ScarapidError:
                pass  # refused: the general path below gives the error (the same checks, in its order)
        try:
            out.append(base.with_(row))
        except ScarapidError as exc:
            out.append(exc)
    return out


def _quick_variant(base: Scenario, row: Mapping[str, object]) -> Scenario | None:
    """The scenario of ``row`` built field by field, not yet planned; None: it needs :meth:`Scenario.with_`."""
    changes = _field_changes(base, row)
    if changes is None:
        return None
    try:
        parts: dict[str, Any] = {  # the components, of several types
            name: replace(getattr(base, name), **values) for name, values in changes.items()
        }
    except ScarapidError:
        return None
    return _copy_with(base, parts)


def _copy_with(base: Scenario, parts: Mapping[str, object]) -> Scenario:
    """``dataclasses.replace(base, **parts)`` without its per-field machinery (a Scenario checks nothing itself)."""
    sc = object.__new__(Scenario)
    state = {name: base.__dict__[name] for name in _SCENARIO_FIELDS}  # not what is cached on the base
    state.update(parts)
    sc.__dict__.update(state)
    return sc


@lru_cache(maxsize=1024)
def _address(key: str) -> tuple[str, str, tuple[int, ...]] | None:
    """(component field, key, index) of ``"section.key[i]"`` for a component built field by field, else None."""
    try:
        section, name, index = config.parse_path(key)
    except ParameterError:
        return None
    if section not in SECTIONS or section == "arm" or name == "kind":
        return None
    return _FIELD.get(section, section), name, index


def _keys_of(base: Scenario, field: str) -> dict[str, tuple[object, Field[Any]]]:
    """The TOML keys of the base's component ``field`` (a dataclass, as every section but [arm])."""
    return config.fields_of(cast("type[DataclassInstance]", type(getattr(base, field))))


def _field_changes(base: Scenario, row: Mapping[str, object]) -> dict[str, dict[str, object]] | None:
    """The new values of ``row`` by component field and key, converted and checked; None: not numbers only."""
    items: list[tuple[str, object]] = []
    for k, v in row.items():
        if isinstance(k, str) and "." not in k and isinstance(v, Mapping):
            items += [(f"{k}.{kk}", vv) for kk, vv in v.items()]
        else:
            items.append((k, v))
    raw: dict[tuple[str, str], object] = {}
    for k, v in items:
        if not isinstance(k, str) or v is config.REMOVE:
            return None
        where = _address(k)
        if where is None:
            return None
        field, name, index = where
        if name not in _keys_of(base, field):
            return None
        if not index:
            raw[field, name] = v
            continue
        if (field, name) not in raw:  # the key's value as its table holds it (lists, new ones)
            current = getattr(getattr(base, field), name)
            raw[field, name] = None if current is None else config._plain(current)
        else:
            raw[field, name] = copy.deepcopy(raw[field, name])
        target = raw[field, name]
        for depth, i in enumerate(index):
            if not isinstance(target, list) or not 0 <= i < len(target):
                return None
            if depth == len(index) - 1:
                target[i] = v
            else:
                target = target[i]
    out: dict[str, dict[str, object]] = {}
    try:
        for (field, name), v in raw.items():
            hint, f = _keys_of(base, field)[name]
            out.setdefault(field, {})[name] = config.value_of(hint, f, v, f"[{field}] {name}")
    except ParameterError:
        return None
    return out


def _variation_rows(variations: _Variations) -> list[dict[str, object]]:
    if isinstance(variations, Mapping):
        cols = {k: (v.tolist() if hasattr(v, "tolist") else list(v)) for k, v in variations.items()}
        lengths = {k: len(v) for k, v in cols.items()}
        if len(set(lengths.values())) > 1:
            raise ParameterError(f"variations: every key needs the same number of values, got {lengths}")
        n = next(iter(lengths.values()), 0)
        rows = [{k: v[i] for k, v in cols.items()} for i in range(n)]
    else:
        rows = [dict(r) for r in variations]
        for i, r in enumerate(rows):
            if not all(isinstance(k, str) for k in r):
                raise ParameterError(f"variations[{i}]: keys must be 'section.key' strings")
    if not rows:
        raise ParameterError("variations is empty: give at least one run")
    return rows
