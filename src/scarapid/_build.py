"""Load the compiled extension and prove it matches the shipped manifest; add the families built at run time."""

from __future__ import annotations

import json
from functools import lru_cache
from importlib import resources
from types import ModuleType
from typing import TYPE_CHECKING

from scarapid import _sigint
from scarapid._typing import JSONDict
from scarapid.errors import StaleBuildError

REBUILD = "rebuild and reinstall the package (`make build`, or `pip install .`)"


@lru_cache(maxsize=1)
def manifest() -> JSONDict:
    """The MANIFEST.json of the generated/ this package was built from."""
    try:
        text = resources.files("scarapid").joinpath("MANIFEST.json").read_text()
    except FileNotFoundError as exc:
        raise StaleBuildError(f"scarapid/MANIFEST.json is missing; {REBUILD}") from exc
    data: JSONDict = json.loads(text)
    return data


def load_core(expected_digest: str | None = None) -> ModuleType:
    """Import ``scarapid._core`` and check its compiled-in manifest digest."""
    try:
        # nanobind aborts the process if a KeyboardInterrupt lands in the module's start-up
        # (it creates its enums in Python): a Ctrl-C then is raised once the import is done
        with _sigint.deferred():
            from scarapid import _core
    except ImportError as exc:
        raise StaleBuildError(f"the compiled extension scarapid._core cannot be imported ({exc}); {REBUILD}") from exc
    want = manifest()["digest"] if expected_digest is None else expected_digest
    if _core.MANIFEST_DIGEST != want:
        raise StaleBuildError(
            f"scarapid._core was built from generated/ with digest {_core.MANIFEST_DIGEST[:12]}..., "
            f"but the shipped manifest has digest {want[:12]}...; {REBUILD}"
        )
    # the build hashed every generated file it compiled; they must be the manifest's outputs
    compiled, recorded = _core.source_hashes(), manifest()["outputs"]
    names = (set(compiled) | set(recorded)) - {"MANIFEST.json"}
    differ = sorted(n for n in names if compiled.get(n) != recorded.get(n))
    if differ:
        raise StaleBuildError(
            f"scarapid._core was compiled from generated/ files whose sha256 differs from the shipped manifest "
            f"({', '.join(differ)}); {REBUILD}"
        )
    return _core


#: families built at run time and loaded into this process (scarapid._runtime): model name -> manifest entry
_FAMILIES: dict[str, JSONDict] = {}
#: their shared modules, loaded for the life of the process (the core's table points into them)
_MODULES: list[object] = []


def models() -> dict[str, JSONDict]:
    """Every model whose kernels the compiled core holds: the shipped manifest's, then the families loaded since."""
    shipped: dict[str, JSONDict] = manifest()["models"]
    return {**shipped, **_FAMILIES} if _FAMILIES else shipped


def families_loaded() -> int:
    """How many families built at run time this process has loaded (a cache of signatures follows it)."""
    return len(_FAMILIES)


def add_module(path: str) -> list[str]:
    """Load the shared module of a family built at run time and add its kernels to the compiled core.

    The kernels are reachable by name at once; their signatures only after :func:`publish` (a module
    that fails its check is removed with ``core.remove_kernels``). Returns the names of the kernels.
    """
    import ctypes  # only for families built at run time

    lib = ctypes.CDLL(path)  # RTLD_LOCAL: its symbols stay its own
    _MODULES.append(lib)
    entry = ctypes.cast(lib.scarapid_module, ctypes.c_void_p).value
    return list(core.add_module(entry or 0))


def publish(name: str, model: JSONDict) -> None:
    """Make the functions of a loaded family visible by their signatures (``model``: its manifest entry)."""
    _FAMILIES[name] = model


if TYPE_CHECKING:  # the same module, typed by its stub _core.pyi (a function cannot return a module's type)
    from scarapid import _core

    core = _core
else:
    core = load_core()
DIGEST: str = core.MANIFEST_DIGEST
