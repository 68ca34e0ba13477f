"""The generated closed loops of the scenarios, found through the manifest."""

from __future__ import annotations

from functools import lru_cache

from scarapid._build import manifest
from scarapid._typing import JSONDict
from scarapid.kernels import signature


@lru_cache(maxsize=1)
def closed_loops() -> dict[tuple[str, str, str, str | None, bool], str]:
    """(model, generated reference, controller, formulation, digital) -> rhs name, from the manifest."""
    out: dict[tuple[str, str, str, str | None, bool], str] = {}
    for name, sig_entry in ((n, f) for m in manifest()["models"].values() for n, f in m["functions"].items()):
        cl = sig_entry.get("closed_loop")
        if cl:
            digital = cl.get("digital", False)
            key = (signature(name).model, cl["reference"], cl["controller"], cl["formulation"], digital)
            out[key] = name
    return out


def closed_loop_entry(rhs: str) -> JSONDict:
    """The manifest's description of a closed loop (state layout, companion functions).

    Parameters
    ----------
    rhs : str
        Name of a generated closed loop.
    """
    model = signature(rhs).model
    entry: JSONDict = manifest()["models"][model]["functions"][rhs]["closed_loop"]
    return entry
