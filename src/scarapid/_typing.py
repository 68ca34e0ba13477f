"""Type aliases shared by the package's annotations (``mypy --strict``, ``make typecheck``).

The array aliases need numpy; they are made on first use, so that a module which needs only
:data:`JSONDict` (the loader, the output writer) does not load numpy at import.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, TypeAlias

#: a JSON-safe mapping (``to_dict``, ``metrics.json``, TOML tables)
JSONDict: TypeAlias = dict[str, Any]

if TYPE_CHECKING:
    import numpy as np
    import numpy.typing as npt

    #: an array of float64, the dtype of every state, parameter and result array
    FloatArray: TypeAlias = npt.NDArray[np.float64]
    #: an array of integers (status codes, step counts, indices)
    IntArray: TypeAlias = npt.NDArray[np.integer[Any]]
    #: an array of booleans (masks, flags)
    BoolArray: TypeAlias = npt.NDArray[np.bool_]
    #: what a public function accepts where it converts with ``np.asarray`` and checks the result
    ArrayLike: TypeAlias = npt.ArrayLike
else:

    def __getattr__(name: str) -> Any:
        """The numpy aliases, made when first asked for."""
        if name not in ("FloatArray", "IntArray", "BoolArray", "ArrayLike"):
            raise AttributeError(f"module 'scarapid._typing' has no attribute {name!r}")
        import numpy as np
        import numpy.typing as npt

        aliases = {"FloatArray": npt.NDArray[np.float64], "IntArray": npt.NDArray[np.integer[Any]],
                   "BoolArray": npt.NDArray[np.bool_], "ArrayLike": npt.ArrayLike}
        globals().update(aliases)
        return aliases[name]

