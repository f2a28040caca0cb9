"""A classic-control state that keeps the float dtype assigned to it, as Gymnasium's does."""

from __future__ import annotations

from typing import Any

import numpy as np

from fastgym.envs._shared import read_only

#: The dtypes a state keeps (the core computes a step in them as NumPy does); any other
#: array is read as float64, which is what Gymnasium's arithmetic makes of it.
KEPT = (np.dtype(np.float32), np.dtype(np.float16))


def typed_state(doc: str, size: int) -> property:
    """The core's ``state`` (``size`` numbers) as an attribute: a read-only array of the
    state's dtype (float64, or float32/float16 if such an array was assigned), None before
    the first reset; an assigned array keeps a float32 or float16 dtype."""

    def get(self: Any) -> Any:
        values = self._core.get("state")
        if values is None:
            return None
        return read_only(np.array(values, dtype=np.float64).astype(self._core.get("state_dtype")))

    def set(self: Any, value: Any) -> None:
        array = np.asarray(value)
        dtype = array.dtype if array.dtype in KEPT else np.dtype(np.float64)
        self._core.set("state", np.asarray(array, dtype=np.float64).reshape(-1).tolist())
        self._core.set("state_dtype", dtype.name)

    return property(get, set, doc=doc)
