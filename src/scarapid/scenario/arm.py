"""``[arm]``: the model, its convention and its parameter overrides."""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import ClassVar

from scarapid._build import manifest
from scarapid._typing import JSONDict
from scarapid.errors import ParameterError
from scarapid.model import Arm, conventions, model, model_names

#: the keys of [arm] besides the model's declared parameters
ARM_FIXED_KEYS = ("model", "convention")


@lru_cache(maxsize=256)
def _arm(name: str, convention: str | None, items: tuple[tuple[str, float], ...]) -> Arm:
    return model(name, convention, **dict(items))


@dataclass(frozen=True)
class ArmSpec:
    """``[arm]``: the model, its convention and parameter overrides (SI units, declared names)."""

    model: str = "zhang"
    convention: str | None = None
    params: tuple[tuple[str, float], ...] = ()

    section: ClassVar[str] = "arm"

    @classmethod
    def from_table(cls, table: object) -> ArmSpec:
        """The arm section from its TOML table (parameters checked by :func:`scarapid.model`)."""
        if not isinstance(table, dict):
            raise ParameterError(f"[arm] must be a table, got {table!r}")
        name = table.get("model", "zhang")
        if not isinstance(name, str) or name not in model_names():
            raise ParameterError(f"[arm] model must be one of {model_names()}, got {name!r}")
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
        """The validated :class:`~scarapid.Arm` (cached)."""
        return _arm(self.model, self.convention, self.params)

    def to_table(self) -> JSONDict:
        """The TOML table of this section."""
        out: JSONDict = {"model": self.model, "convention": self.arm().convention}
        out.update(dict(self.params))
        return out

