"""``[arm]``: the model, its convention and its parameter overrides; or a chain of joints.

A paper arm is ``model = "zhang" | "ngamsom"`` with its declared parameters as keys. Any other arm is
a serial chain (:mod:`scarapid.arms`): ``[[arm.joints]]`` tables, or ``urdf = "file.urdf"``
(relative to the scenario file); its closed loops are derived and compiled on first use from the
chain's template, as :func:`scarapid.load_arm` builds the arm itself.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from functools import lru_cache
from os import PathLike
from typing import ClassVar

from scarapid._build import manifest
from scarapid._typing import JSONDict
from scarapid.arms import from_table as chain_from_table
from scarapid.arms import to_table as chain_to_table
from scarapid.arms.compiled import load_arm
from scarapid.errors import ParameterError
from scarapid.model import Arm, conventions, model, model_names

#: the keys of [arm] besides the model's declared parameters
ARM_FIXED_KEYS = ("model", "convention")
#: the keys that make [arm] a chain of joints
CHAIN_MARKERS = ("joints", "urdf")


@lru_cache(maxsize=256)
def _arm(name: str, convention: str | None, items: tuple[tuple[str, float], ...]) -> Arm:
    return model(name, convention, **dict(items))


@lru_cache(maxsize=64)
def _chain_arm(chain: str) -> Arm:
    return load_arm(json.loads(chain))


def is_chain(table: object) -> bool:
    """True when an ``[arm]`` table describes a chain of joints (``joints`` or ``urdf``)."""
    return isinstance(table, dict) and any(k in table for k in CHAIN_MARKERS)


@dataclass(frozen=True)
class ArmSpec:
    """``[arm]``: the model, its convention and parameter overrides (SI units, declared names), or
    ``chain``: a chain of joints as its ``[arm]`` table (canonical JSON, every joint spelled out)."""

    model: str = "zhang"
    convention: str | None = None
    params: tuple[tuple[str, float], ...] = ()
    chain: str = ""

    section: ClassVar[str] = "arm"

    @classmethod
    def from_table(cls, table: object, base_dir: str | PathLike[str] | None = None) -> ArmSpec:
        """The arm section from its TOML table (parameters checked by :func:`scarapid.model`, a chain by
        :mod:`scarapid.arms`; a relative ``urdf`` path is read from ``base_dir``)."""
        if not isinstance(table, dict):
            raise ParameterError(f"[arm] must be a table, got {table!r}")
        if is_chain(table):
            chain = chain_from_table(table, base_dir)
            spec = cls(model="chain", chain=json.dumps(chain_to_table(chain), sort_keys=True, allow_nan=False))
            spec.arm()
            return spec
        name = table.get("model", "zhang")
        if not isinstance(name, str) or name not in model_names():
            raise ParameterError(f"[arm] model must be one of {model_names()} (or a chain: [[arm.joints]] "
                                 f"tables or urdf = FILE), got {name!r}")
        conv = table.get("convention", conventions(name)[0])
        if conv not in conventions(name):
            raise ParameterError(f"[arm] convention must be one of {conventions(name)}, got {conv!r}")
        declared = [p["name"] for p in manifest()["models"][name]["params"]]
        params = []
        for k, v in table.items():
            if k in ARM_FIXED_KEYS:
                continue
            if k not in declared:
                raise ParameterError(f"[arm]: unknown key {k!r}; valid keys: {', '.join([*ARM_FIXED_KEYS, *declared])}")
            if isinstance(v, bool) or not isinstance(v, int | float):
                raise ParameterError(f"[arm] {k} must be a number, got {v!r}")
            params.append((k, float(v)))
        spec = cls(name, conv, tuple(params))
        try:
            spec.arm()
        except ParameterError as exc:
            raise ParameterError(f"[arm]: {exc}") from None
        return spec

    def arm(self) -> Arm:
        """The validated :class:`~scarapid.Arm` (cached; a chain's is built or loaded on first use)."""
        if self.chain:
            return _chain_arm(self.chain)
        return _arm(self.model, self.convention, self.params)

    def to_table(self) -> JSONDict:
        """The TOML table of this section."""
        if self.chain:
            out: JSONDict = json.loads(self.chain)
            return out
        out = {"model": self.model, "convention": self.arm().convention}
        out.update(dict(self.params))
        return out
