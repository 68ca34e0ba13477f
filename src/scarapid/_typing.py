"""Type aliases shared by the package's annotations (``mypy --strict``, ``make typecheck``)."""

from __future__ import annotations

from typing import Any, TypeAlias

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
#: a JSON-safe mapping (``to_dict``, ``metrics.json``, TOML tables)
JSONDict: TypeAlias = dict[str, Any]
