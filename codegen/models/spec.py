"""Declarations shared by every model: parameters, presets, derived defaults, function lists."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import casadi as ca


@dataclass(frozen=True)
class Param:
    """One scalar parameter: name, SI unit, meaning, and bounds for validation."""

    name: str
    unit: str
    doc: str
    #: "positive" (> 0), "nonnegative" (>= 0) or "real" (any finite value)
    domain: str = "real"


@dataclass(frozen=True)
class Derived:
    """A default that follows from other parameters: ``name = factor * prod(of)``.

    Applied only when ``name`` is not given explicitly (uniform-rod inertia,
    centre of mass at mid-link, payload inertia proportional to its mass).
    """

    name: str
    factor: float
    of: tuple[str, ...]
    doc: str


@dataclass(frozen=True)
class GenFunction:
    """A CasADi function to emit, with the parameter names of its ``p`` input."""

    function: ca.Function
    #: names of the entries of the input called "p", in order
    params: tuple[str, ...]
    doc: str
    #: extra facts recorded in the manifest (e.g. the state layout of a closed loop)
    meta: dict = field(default_factory=dict)
    #: where its inputs are physical: a function of the same inputs, >= 0 inside (None: everywhere);
    #: the check of a family built at run time draws its points there (not emitted)
    domain: ca.Function | None = None


@dataclass
class ModelSpec:
    """A model: its C prefix, coordinates, parameters, presets and functions."""

    name: str
    doc: str
    #: module file that defines the model (hashed into the manifest)
    source: str
    #: "absolute" (q = link angles beta) or "relative" (q = joint angles, beta = (q1, q1 + q2))
    angles: str
    #: generalized coordinate names and units
    coordinates: tuple[tuple[str, str], ...]
    params: tuple[Param, ...]
    #: preset name -> {parameter name: default value}; the first preset is the default convention
    presets: dict[str, dict[str, float]]
    #: preset name -> defaults derived from other parameters unless given
    derived: dict[str, tuple[Derived, ...]]
    #: builds the list of functions (called once by ``derive``)
    build: Callable[[], list[GenFunction]] = field(repr=False)
    #: parameters of the generated functions beyond the arm's (name -> Param), for validation
    extra_params: tuple[Param, ...] = ()
    #: builds, for the named controllers, the digital controller step on a reference given as an
    #: input (``codegen/export.py`` emits it for ``scarapid export``; never part of the model's C)
    reference_input_steps: Callable[[tuple[str, ...]], list[GenFunction]] | None = field(default=None, repr=False)
