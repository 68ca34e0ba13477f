"""The shipped presets: the papers' scenarios as TOML resources of the package (read from any install, zipped too)."""

from __future__ import annotations

from importlib import resources
from typing import TYPE_CHECKING

from scarapid.errors import ParameterError

if TYPE_CHECKING:
    from importlib.resources.abc import Traversable

    from scarapid._typing import JSONDict


def _files() -> dict[str, Traversable]:
    folder = resources.files("scarapid.scenario").joinpath("presets")
    return {p.name[: -len(".toml")]: p for p in folder.iterdir() if p.name.endswith(".toml")}


def names() -> tuple[str, ...]:
    """Names of the shipped presets, sorted."""
    return tuple(sorted(_files()))


def document(name: str) -> JSONDict:
    """The preset ``name`` as a TOML-shaped mapping."""
    from scarapid import config  # loads NumPy (through the type aliases): not for the names (start-up time)

    files = _files()
    if name not in files:
        raise ParameterError(f"unknown preset {name!r}; presets: {', '.join(sorted(files))}")
    return config.parse_toml(files[name].read_bytes(), f"preset {name}")  # a resource, not always a file


def describe() -> dict[str, str]:
    """Preset name -> its one-line description."""
    return {n: document(n).get("description", "") for n in names()}
