"""The shipped presets: the papers' scenarios as TOML files beside this module."""

from __future__ import annotations

from importlib import resources

from scarapid import config
from scarapid.errors import ParameterError


def _files():
    return {p.name[: -len(".toml")]: p for p in resources.files("scarapid.scenario").joinpath("presets").iterdir()
            if p.name.endswith(".toml")}  # fmt: skip


def names() -> tuple[str, ...]:
    """Names of the shipped presets, sorted."""
    return tuple(sorted(_files()))


def document(name: str) -> dict:
    """The preset ``name`` as a TOML-shaped mapping."""
    files = _files()
    if name not in files:
        raise ParameterError(f"unknown preset {name!r}; presets: {', '.join(sorted(files))}")
    return config.read_toml(files[name])


def describe() -> dict[str, str]:
    """Preset name -> its one-line description."""
    return {n: document(n).get("description", "") for n in names()}
