"""A classic-control state that keeps the float dtype assigned to it, as Gymnasium's does."""

from __future__ import annotations

from typing import Any

import numpy as np

from fastgym.envs._shared import read_only

#: The dtypes a state keeps (the core computes a step in them as NumPy does); any other
#: array is read as float64, which is what Gymnasium's arithmetic makes of it.
KEPT = (np.dtype(np.float32), np.dtype(np.float16))


def typed_state(doc: str, names: tuple[str, ...], *, typed_values: bool = False, absent: str | None = None) -> property:
    """The core's ``state`` (the numbers ``names``) as an attribute: a read-only array of the
    state's dtype (float64, or float32/float16 if such an array was assigned), None before
    the first reset (or AttributeError ``absent``, if given); an assigned array of
    ``len(names)`` numbers keeps a float32 or float16 dtype, any other shape is refused.

    The core holds the dtype in a ``state_dtype`` field, or with ``typed_values`` in the
    values themselves (NumPy scalars, or the Python ints Gymnasium's step can leave), and
    then after a step (its ``from_step`` field) the state is the tuple of them."""
    shape = (len(names),)

    def get(self: Any) -> Any:
        values = self._core.get("state")
        if values is None:
            if absent is not None:
                raise AttributeError(absent)
            return None
        if not typed_values:
            return read_only(np.array(values, dtype=np.float64).astype(self._core.get("state_dtype")))
        if self._core.get("from_step"):
            return values
        return read_only(np.array(values))

    def set(self: Any, value: Any) -> None:
        array = np.asarray(value)
        if array.shape != shape or array.dtype.kind not in "biuf":
            raise ValueError(
                f"state={value!r}: expected {shape[0]} numbers [{', '.join(names)}] (shape {shape}), "
                f"got {'shape ' + str(array.shape) if array.dtype.kind in 'biuf' else array.dtype}"
            )
        dtype = array.dtype if array.dtype in KEPT else np.dtype(np.float64)
        if typed_values:
            self._core.set("state", array.astype(dtype))
        else:
            self._core.set("state", array.astype(np.float64).tolist())
            self._core.set("state_dtype", dtype.name)

    return property(get, set, doc=doc)
