"""Your own control law: a Python function of CasADi symbols, traced once and compiled on demand.

``custom(name, law, params=...)`` registers ``law`` under ``name``; a scenario's ``[controller]
kind = "custom"`` with ``law = name`` runs it. ``law(s)`` receives a :class:`LawSymbols` (the time,
the joint state, the reference, the integral of the error, the declared parameters, and the arm's
model as callables ``s.M(q)``, ``s.h(q, qd)``, ``s.g(q)``) and returns the joint torque T_c (n,),
N*m. It is traced in CasADi for the arm's joint count: the torque's expression, with each model call
an input (its result) and an output (its arguments), becomes one serialised ``casadi.Function``,
the *trace*. The trace is data: the codegen's closed-loop builder evaluates the model calls on the
internal model (the payload estimate, as ``ctc``'s) and derives the continuous and digital loops
from it like any built-in law's, and the family is keyed by it (a new law is a new build, the same
law loads from the cache). The law is registered in the process that uses it: a worker process
(Dask, multiprocessing) must register it too, e.g. by importing the module that defines it.
"""

from __future__ import annotations

import hashlib
import keyword
import threading
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

from scarapid._optional import require
from scarapid._typing import JSONDict
from scarapid.errors import ParameterError

#: the model functions a law may call (its ``LawSymbols`` method -> the codegen arm function)
CALLS = {"M": "mass_matrix", "h": "bias", "g": "gravity"}


@dataclass
class LawSymbols:
    """What a custom law receives: CasADi SX symbols (column vectors of the n joints) and the model.

    ``t`` (s), ``q`` (rad; m for a prismatic joint), ``qd``, the reference ``q_ref``, ``qd_ref``,
    ``qdd_ref``, ``xi`` = the integral of e = q_ref - q (rad*s), ``params`` (name -> symbol, the
    declared parameters), ``n`` the joint count; ``M(q)`` the mass matrix, ``h(q, qd)`` the bias
    forces (Coriolis, gravity, damping) and ``g(q)`` the gravity force of the internal model, each
    callable on any expression of the symbols.
    """

    t: Any
    q: Any
    qd: Any
    q_ref: Any
    qd_ref: Any
    qdd_ref: Any
    xi: Any
    params: dict[str, Any]
    n: int
    _calls: list[tuple[str, Any, Any]] = field(default_factory=list, repr=False)

    def _call(self, which: str, args: list[Any], shape: tuple[int, int]) -> Any:
        ca = require("casadi")
        for a in args:
            if not isinstance(a, ca.SX) or a.shape != (self.n, 1):
                raise ParameterError(f"custom law: {which}(...) takes column vectors of the {self.n} joints (casadi "
                                     f"SX, shape ({self.n}, 1)), got {getattr(a, 'shape', type(a).__name__)}")
        result = ca.SX.sym(f"{which}{len(self._calls)}", *shape)
        self._calls.append((which, ca.vertcat(*args), result))
        return result

    def M(self, q: Any) -> Any:  # noqa: N802 - the mass matrix's own letter
        """The internal model's mass matrix M(q) (n x n), kg*m^2."""
        return self._call("M", [q], (self.n, self.n))

    def h(self, q: Any, qd: Any) -> Any:
        """The internal model's bias forces h(q, qd) = C(q, qd) qd + g(q) + damping (n,), N*m."""
        return self._call("h", [q, qd], (self.n, 1))

    def g(self, q: Any) -> Any:
        """The internal model's gravity force g(q) (n,), N*m."""
        return self._call("g", [q], (self.n, 1))


@dataclass(frozen=True)
class CustomLaw:
    """A registered control law: its name, the Python function and its declared parameters (defaults)."""

    name: str
    law: Callable[[LawSymbols], Any]
    params: tuple[tuple[str, float], ...]

    def trace(self, n: int) -> JSONDict:
        """The trace of the law for an arm of ``n`` joints (cached; see the module docstring).

        Parameters
        ----------
        n : int
            The arm's joint count.

        Raises
        ------
        ParameterError
            The law raises, returns another shape than (n,), uses a symbol it was not given (named), is
            not affine in the integral state ``xi``, or calls the model on arguments that depend on
            another call's result.
        """
        with _LOCK:
            key = (self.name, n, id(self.law))
            if key not in _TRACED:
                _TRACED[key] = _trace(self, n)
                _BY_ID[_TRACED[key]["id"]] = _TRACED[key]
            return _TRACED[key]


#: registered laws by name; traces by (name, n, the function's id) and by id
_LAWS: dict[str, CustomLaw] = {}
_TRACED: dict[tuple[str, int, int], JSONDict] = {}
_BY_ID: dict[str, JSONDict] = {}
_LOCK = threading.Lock()


def custom(name: str, law: Callable[[LawSymbols], Any], params: Mapping[str, float] | None = None) -> CustomLaw:
    """Register a control law written in Python, for ``[controller] kind = "custom"``, ``law = name``.

    Parameters
    ----------
    name : str
        A Python identifier naming the law (registering it again replaces it).
    law : callable
        ``law(s: LawSymbols) -> T_c``, the joint torque (n,) in N*m as a CasADi expression of the
        symbols of ``s`` (module docstring).
    params : mapping, optional
        The law's parameters and their default values (a scenario's ``parameters`` table overrides them);
        ``s.params[name]`` is each one's symbol. Their units are the law's own.

    Returns
    -------
    CustomLaw
        The registered law (``trace(n)`` traces it for n joints).

    Raises
    ------
    ParameterError
        A name that is not an identifier, a law that is not callable, a parameter that is not an
        identifier or whose value is not a finite number.
    """
    if not isinstance(name, str) or not name.isidentifier() or keyword.iskeyword(name):
        raise ParameterError(f"a custom law's name must be a Python identifier, got {name!r}")
    if not callable(law):
        raise ParameterError(f"custom law {name!r}: law must be a callable law(s) -> torque, got {law!r}")
    values: list[tuple[str, float]] = []
    for k, v in (params or {}).items():
        if not isinstance(k, str) or not k.isidentifier():
            raise ParameterError(f"custom law {name!r}: parameter names must be identifiers, got {k!r}")
        if isinstance(v, bool) or not isinstance(v, int | float) or v != v or abs(v) == float("inf"):
            raise ParameterError(f"custom law {name!r}: parameter {k} must be a finite number, got {v!r}")
        values.append((k, float(v)))
    out = CustomLaw(name, law, tuple(values))
    with _LOCK:
        _LAWS[name] = out
    return out


def registered(name: str) -> CustomLaw:
    """The law registered under ``name``.

    Parameters
    ----------
    name : str
        The law's name.

    Raises
    ------
    ParameterError
        No such law in this process (the message lists those registered).
    """
    try:
        return _LAWS[name]
    except KeyError:
        have = ", ".join(sorted(_LAWS)) or "none"
        raise ParameterError(f"[controller] law: no custom law {name!r} is registered in this process (registered: "
                             f"{have}); register it with scarapid.controllers.custom(name, law, params=...)") from None


def trace_of(law_id: str) -> JSONDict:
    """The trace whose ``id`` (its generated controller name) is ``law_id``, traced in this process.

    Parameters
    ----------
    law_id : str
        ``custom_<digest>``.
    """
    try:
        return _BY_ID[law_id]
    except KeyError:
        raise ParameterError(f"no traced custom law {law_id!r} in this process") from None


def _trace(law: CustomLaw, n: int) -> JSONDict:
    ca = require("casadi")
    where = f"custom law {law.name!r}"
    t = ca.SX.sym("t")
    q, qd, q_ref, qd_ref, qdd_ref, xi = (ca.SX.sym(s, n) for s in ("q", "qd", "q_ref", "qd_ref", "qdd_ref", "xi"))
    names = [k for k, _ in law.params]
    P = ca.SX.sym("params", len(names))
    s = LawSymbols(t, q, qd, q_ref, qd_ref, qdd_ref, xi, {k: P[i] for i, k in enumerate(names)}, n)
    try:
        out = law.law(s)
    except ParameterError:
        raise
    except Exception as exc:
        raise ParameterError(f"{where} raised {type(exc).__name__}: {exc}") from exc
    try:
        tau = ca.SX(out) if not isinstance(out, list | tuple) else ca.vertcat(*out)
    except Exception:  # noqa: BLE001 - anything that is not an expression: say what it was
        raise ParameterError(f"{where} must return the torque as a CasADi expression of shape ({n},), got "
                             f"{type(out).__name__}") from None
    if tau.shape == (1, n) and n > 1:
        tau = tau.T
    if tau.shape != (n, 1):
        raise ParameterError(f"{where} returned shape {tau.shape}; the torque of {n} joints is ({n},), N*m")
    results = [r for _, _, r in s._calls]
    given = [t, q, qd, q_ref, qd_ref, qdd_ref, xi, P, *results]
    known = {str(v) for g in given for v in ca.symvar(g)}
    stray = sorted({str(v) for v in ca.symvar(tau)} - known)
    if stray:
        raise ParameterError(f"{where} uses the symbol(s) {', '.join(stray)} it was not given (use the symbols and "
                             "params of its argument)")
    for which, args, _ in s._calls:
        if results and ca.depends_on(args, ca.vertcat(*[ca.vec(r) for r in results])):
            raise ParameterError(f"{where} calls {which}(...) on another model call's result; call the model on the "
                                 "symbols of its argument")
        if {str(v) for v in ca.symvar(args)} - known:
            raise ParameterError(f"{where} calls {which}(...) on a symbol it was not given")
    integral = bool(ca.depends_on(tau, xi))
    if integral and ca.depends_on(ca.jacobian(tau, xi), xi):
        raise ParameterError(f"{where} must be affine in the integral state xi (the state of exact tracking solves "
                             "for it)")
    f = ca.Function("law", given, [tau, *(a for _, a, _ in s._calls)])
    serial = f.serialize()
    digest = hashlib.sha256(f"{law.name}\n{n}\n{names}\n{serial}".encode()).hexdigest()
    return {"id": f"custom_{digest[:12]}", "name": law.name, "n": n, "params": names,
            "calls": [CALLS[w] for w, _, _ in s._calls], "function": serial, "integral": integral}
