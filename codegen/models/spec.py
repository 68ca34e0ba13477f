"""Declarations shared by every model: parameters, presets, function lists."""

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
class GenFunction:
    """A CasADi function to emit, with the parameter names of its ``p`` input."""

    function: ca.Function
    #: names of the entries of the input called "p", in order
    params: tuple[str, ...]
    doc: str


@dataclass
class ModelSpec:
    """A model: its C prefix, coordinates, parameters, presets and functions."""

    name: str
    doc: str
    #: module file that defines the model (hashed into the manifest)
    source: str
    #: generalized coordinate names and units
    coordinates: tuple[tuple[str, str], ...]
    params: tuple[Param, ...]
    #: preset name -> {parameter name: default value}
    presets: dict[str, dict[str, float]]
    #: builds the list of functions (called once by ``derive``)
    build: Callable[[], list[GenFunction]] = field(repr=False)
