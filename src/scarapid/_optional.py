"""Optional packages, imported where a feature needs them, with a clear error when absent."""

from __future__ import annotations

import importlib
from types import ModuleType

from scarapid.errors import MissingDependencyError

#: module -> (what needs it, how to install it)
PACKAGES = {
    "control": ("the transfer functions, step metrics, root locus and python-control interop (python-control)",
                "pip install control"),
    "matplotlib": ("figures", "pip install matplotlib"),
    "cvxpy": ("the LMI certificate", "pip install 'scarapid[lmi]'"),
    "clarabel": ("the LMI certificate (its default solver)", "pip install 'scarapid[lmi]'"),
    "pandas": ("to_pandas() tables", "pip install 'scarapid[pandas]'"),
    "tqdm": ("the progress display", "pip install tqdm"),
    "pinocchio": ("comparing an arm with Pinocchio (scarapid arm check)", "pip install pin"),
    "yourdfpy": ("reading URDF files (scarapid.arms.from_urdf)", "pip install 'scarapid[urdf]'"),
    "casadi": ("regenerating the C code (make generate, make check) and building a family the wheel does not "
               "ship (the codegen extra)", "pip install 'scarapid[codegen]'"),
}


def require(module: str) -> ModuleType:
    """The module ``module``, or MissingDependencyError saying what needs it and how to install it.

    Parameters
    ----------
    module : str
        Name of the module to import.
    """
    try:
        return importlib.import_module(module)
    except ImportError as exc:
        raise missing_dependency(ModuleNotFoundError(str(exc), name=module)) from exc


def missing_dependency(exc: ModuleNotFoundError) -> MissingDependencyError:
    """The MissingDependencyError for a failed import: the package, what needs it and how to install it.

    Parameters
    ----------
    exc : ModuleNotFoundError
        The error of an import that failed.
    """
    module = (exc.name or "").split(".")[0] or "an optional package"
    what, how = PACKAGES.get(module, ("this command", f"pip install {module}"))
    return MissingDependencyError(f"the package {module!r} is not installed; it is needed for {what}: {how}")
