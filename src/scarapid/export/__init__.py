"""Embedded export: a scenario's digital controller as a standalone C99 package.

``export_controller(scenario)`` returns a :class:`ControllerPackage` (its files, parameters and
the record its test replays); ``scarapid export`` writes one into a directory. See the package's
README.md and the project README's "Embedded export".
"""

from scarapid.export.package import (
    DOUBLE_TOLERANCE,
    FLOAT_TOLERANCE,
    ControllerPackage,
    ExportError,
    export_controller,
)

__all__ = ["DOUBLE_TOLERANCE", "FLOAT_TOLERANCE", "ControllerPackage", "ExportError", "export_controller"]
