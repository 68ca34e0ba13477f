"""Optional packages, imported where a feature needs them, with a clear error when absent."""

from __future__ import annotations

import importlib

from scarapid.errors import MissingDependencyError

#: module -> (what needs it, how to install it)
PACKAGES = {
    "control": ("the transfer functions, step metrics and root locus (python-control)", "pip install control"),
    "matplotlib": ("figures", "pip install matplotlib"),
    "cvxpy": ("the LMI certificate", "pip install 'scarapid[lmi]'"),
}


def require(module: str):
    """The module ``module``, or MissingDependencyError saying what needs it and how to install it."""
    try:
        return importlib.import_module(module)
    except ImportError as exc:
        what, how = PACKAGES.get(module, ("this feature", f"pip install {module}"))
        msg = f"the package {module!r} is not installed; it is needed for {what}: {how}"
        raise MissingDependencyError(msg) from exc
