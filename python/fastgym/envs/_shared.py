"""Helpers the env files share: the render-mode check, and properties that read and write
the core's parameters and state fields by name."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np


def check_render_mode(env: gym.Env, render_mode: str | None) -> None:
    """Refuses a ``render_mode`` that is not a string. A string the env's ``metadata`` does
    not list is taken, as Gymnasium's envs take it (``gymnasium.make`` warns about it, and
    the env checker's first ``render`` refuses it)."""
    if render_mode is not None and not isinstance(render_mode, str):
        raise TypeError(
            f"render_mode must be None or a string, one of {env.metadata['render_modes']}; got {render_mode!r}"
        )


def read_only(array: np.ndarray) -> np.ndarray:
    """``array``, flagged read-only (a fresh copy of the core's state)."""
    array.flags.writeable = False
    return array


def param(name: str, doc: str) -> property:
    """The core's parameter ``name`` as an attribute (Gymnasium's name for it), set as a float."""

    def get(self: Any) -> Any:
        return self._core.param(name)

    def set(self: Any, value: Any) -> None:
        self._core.set_param(name, float(value))

    return property(get, set, doc=doc)


def state_field(name: str, doc: str, dtype: Any = None) -> property:
    """The core's state field ``name`` as an attribute: None before the first reset; with a
    ``dtype``, a read-only array of it (assign a new value to change the state)."""

    def get(self: Any) -> Any:
        value = self._core.get(name)
        if value is None or dtype is None:
            return value
        return read_only(np.array(value, dtype=dtype))

    def set(self: Any, value: Any) -> None:
        if dtype is not None:
            value = np.asarray(value, dtype=dtype).reshape(-1).tolist()
        self._core.set(name, value)

    return property(get, set, doc=doc)
