"""Helpers the env files share: the render-mode check, properties that read and write
the core's parameters and state fields by name, and the reading of a one-key reset option."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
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


def unbounded(space: gym.spaces.Box) -> gym.spaces.Box:
    """Gym 0.21's observation space for a Gymnasium ``Box`` that has bounds (its Box2D envs):
    the same shape and dtype, every element within ``±inf``."""
    high = np.full(space.shape, np.inf, dtype=space.dtype)
    return gym.spaces.Box(-high, high, dtype=space.dtype)


def read_only(array: np.ndarray) -> np.ndarray:
    """``array``, flagged read-only (a fresh copy of the core's state)."""
    array.flags.writeable = False
    return array


def param(name: str, doc: str) -> property:
    """The core's parameter ``name`` as an attribute (Gymnasium's name for it), set as a float
    (as a bool, if the parameter is one: Blackjack's ``natural``, as Python tests truth), or as
    given for a core that keeps the types of numbers (``typed``)."""

    def get(self: Any) -> Any:
        return self._core.param(name)

    def set(self: Any, value: Any) -> None:
        if getattr(self._core, "typed", False):
            self._core.set_param(name, value)
        else:
            flag = isinstance(self._core.param(name), bool)
            self._core.set_param(name, bool(value) if flag else float(value))

    return property(get, set, doc=doc)


def state_field(name: str, doc: str, dtype: Any = None, needs_reset: bool = False) -> property:
    """The core's state field ``name`` as an attribute: None before the first reset (with
    ``needs_reset``, ``ResetNeeded`` instead); with a ``dtype``, a read-only array of it
    (assign a new value to change the state)."""

    def get(self: Any) -> Any:
        value = self._core.get(name)
        if value is None and needs_reset:
            from fastgym.error import ResetNeeded

            raise ResetNeeded(f"there is no {name} yet: call reset() first")
        if value is None or dtype is None:
            return value
        return read_only(np.array(value, dtype=dtype))

    def set(self: Any, value: Any) -> None:
        if dtype is not None:
            value = np.asarray(value, dtype=dtype).reshape(-1).tolist()
        self._core.set(name, value)

    return property(get, set, doc=doc)


@dataclass(frozen=True)
class StateOption:
    """A reset that takes one option, ``options={key: value}`` (Blackjack's and
    InfiniteVariance's ``state``), whose value the core reads and checks (``Described::options``).

    ``example`` is an options dict as the messages show it, ``form`` the value's form."""

    key: str
    example: str
    form: str

    def read(self, env: gym.Env, options: Any) -> Any:
        """The value of the option in Gymnasium's ``options`` (None without it), refusing
        options that are not a dict or name another key."""
        if options is None:
            return None
        if not isinstance(options, Mapping):
            raise TypeError(f"options must be a dict such as {self.example}, got {type(options).__name__}")
        unknown = sorted(str(k) for k in options if k != self.key)
        if unknown:
            name = type(env).__name__.removesuffix("Env")
            raise ValueError(
                f"{name}'s reset takes options={{{self.key!r}: {self.form}}}; "
                f"unknown option(s): {', '.join(map(repr, unknown))}"
            )
        return options.get(self.key)
