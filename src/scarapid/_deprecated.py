"""Module paths that moved: importable for one more release, with a :class:`DeprecationWarning`.

``MOVED`` maps an old dotted path to the modules that now hold its public names. Importing an old
path warns once and gives a module whose attributes are looked up in the new homes, in order; no
file is left at the old place. The finder is installed by ``import scarapid``.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import importlib.util
import sys
import types
import warnings
from collections.abc import Sequence

#: old module path -> the modules that hold its names now (searched in order); one entry per line
MOVED: dict[str, tuple[str, ...]] = {
    "scarapid.scenario.designs": ("scarapid.design.operating_set", "scarapid.design.pole_placement"),
    "scarapid.scenario.components": (
        "scarapid.scenario.base", "scarapid.scenario.arm", "scarapid.scenario.reference", "scarapid.scenario.payload",
        "scarapid.scenario.disturbance", "scarapid.scenario.controller", "scarapid.scenario.plant",
        "scarapid.scenario.options", "scarapid.scenario.format",
    ),
    "scarapid._tables": ("scarapid.views.tables",),
    "scarapid.plot": ("scarapid.views.plot",),
}


class _Alias(types.ModuleType):
    """An old module path: every attribute is taken from its new homes."""

    __homes__: tuple[str, ...]

    def __getattr__(self, name: str) -> object:
        if name.startswith("__"):
            raise AttributeError(name)
        for home in self.__homes__:
            module = importlib.import_module(home)
            if hasattr(module, name):
                return getattr(module, name)
        homes = ", ".join(self.__homes__)
        raise AttributeError(f"module {self.__name__!r} (moved to {homes}) has no attribute {name!r}")

    def __dir__(self) -> list[str]:
        names: set[str] = set()
        for home in self.__homes__:
            names.update(n for n in dir(importlib.import_module(home)) if not n.startswith("_"))
        return sorted(names)


class _Finder(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Finds the old paths of :data:`MOVED` (after every real module, so a real file always wins)."""

    def find_spec(
        self, fullname: str, path: Sequence[str] | None, target: types.ModuleType | None = None
    ) -> importlib.machinery.ModuleSpec | None:
        if fullname not in MOVED:
            return None
        return importlib.util.spec_from_loader(fullname, self)

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> types.ModuleType:
        module = _Alias(spec.name)
        module.__homes__ = MOVED[spec.name]
        return module

    def exec_module(self, module: types.ModuleType) -> None:
        homes = MOVED[module.__name__]
        warnings.warn(
            f"{module.__name__} is deprecated and will be removed in the next release; "
            f"import from {' or '.join(homes)}",
            DeprecationWarning,
            stacklevel=2,
        )


if not any(isinstance(f, _Finder) for f in sys.meta_path):
    sys.meta_path.append(_Finder())
