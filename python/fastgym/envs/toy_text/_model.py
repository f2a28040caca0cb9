"""What the grid-world toy-text envs share with Gymnasium's: integer states with the
transition model ``P``, the current state ``s`` and ``lastaction``, and ``ansi``/``rgb_array``
renders that the core draws. The envs are declarations on :class:`ModelEnv`; their cores are
the generic core classes (``fastgym._core.<Name>Core``)."""

from __future__ import annotations

import numbers
from typing import Any

import numpy as np

from fastgym.envs._base import CoreEnv, ReadOnlyDict, ReadOnlyList, read_only
from fastgym.error import ResetNeeded


def model_param(name: str, doc: str) -> property:
    """The core's parameter ``name`` as an attribute: setting it rebuilds the transition
    model (so ``P`` is read again from the core)."""

    def get(self: Any) -> Any:
        return self._core.param(name)

    def set(self: Any, value: Any) -> None:
        self._core.set_param(name, value)
        self._P = None

    return property(get, set, doc=doc)


class InvalidState(KeyError, ValueError):
    """A state ``s`` that is not one of the env's: the ``KeyError`` Gymnasium's env raises
    when it looks the state up in ``P`` (and a ``ValueError``, as fastgym raised before)."""

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else ""


class InvalidStateType(TypeError, ValueError):
    """A state ``s`` that cannot be a key of ``P`` (a NumPy array, say): the ``TypeError``
    Gymnasium's env raises when it looks the unhashable state up (and a ``ValueError``)."""


def state_number(value: Any, n: int, what: str = "state") -> int:
    """``value`` as a state of an env of ``n`` states: an integer, or a number with an
    integral value (Gymnasium's ``P`` finds ``P[3.0]``), else :class:`InvalidState`
    (:class:`InvalidStateType` for an unhashable value, which ``P`` cannot look up)."""
    if getattr(type(value), "__hash__", None) is None:
        raise InvalidStateType(
            f"s={value!r} is not a {what}: expected an integer in 0..{n - 1}, not an unhashable "
            f"{type(value).__name__} (for a NumPy array, give int(a) or a.item())"
        )
    if isinstance(value, (numbers.Real, np.bool_)) and not isinstance(value, str):
        number = float(value)
        if number.is_integer() and 0 <= number < n:
            return int(number)
    raise InvalidState(f"s={value!r} is not a {what}: expected an integer in 0..{n - 1}")


class ModelEnv(CoreEnv):
    """A toy-text env over a generic core with the state fields ``s`` and ``lastaction``,
    a transition model and an ``ansi`` text."""

    _P = None
    _UNPICKLED = CoreEnv._UNPICKLED + ("_P",)  # rebuilt from the core on demand
    _no_frame = "cannot render before reset()"  # (Gymnasium's env reads a state it has not got)

    def _model_entry(self, prob: Any, next_state: int, reward: Any, terminated: bool) -> tuple:
        """An entry of ``P`` with Gymnasium's types (each env may change them)."""
        return (prob, next_state, reward, terminated)

    @property
    def P(self) -> dict[int, dict[int, list[tuple]]]:
        """Gymnasium's transition model: ``P[s][a] = [(prob, next_state, reward, terminated), ...]``.

        Read-only: the core steps by its own rules, so an edited model would change nothing
        it does. ``copy.deepcopy(env.P)`` is a plain, writable copy (for DP on a changed model).
        """
        if self._P is None:
            entry = self._model_entry
            self._P = ReadOnlyDict(
                (s, ReadOnlyDict((a, ReadOnlyList(entry(*t) for t in branches)) for a, branches in enumerate(row)))
                for s, row in enumerate(self._core.transition_model())
            )
        return self._P

    def _initial_state_distribution(self) -> np.ndarray:
        """The start-state distribution, as Gymnasium computes it (each env's)."""
        raise NotImplementedError

    @property
    def initial_state_distrib(self) -> np.ndarray:
        """The distribution of the start state (a read-only copy: the core draws the start
        from its own)."""
        return read_only(self._initial_state_distribution())

    @initial_state_distrib.setter
    def initial_state_distrib(self, value: Any) -> None:
        raise AttributeError(
            f"{type(self).__name__}'s initial_state_distrib is fixed when the env is made (the Rust core draws "
            "the start state); make the env with the map or arguments that give the start you want"
        )

    #: Whether Gymnasium's ``s`` is always a NumPy int (its ``P`` holds NumPy ints); else it
    #: is one after a reset (``categorical_sample`` gives one) and an int after a step.
    _s_always_numpy = False
    #: What a state is called in the error for one that is not.
    _state_name = "state"

    @property
    def s(self) -> int:
        """The current state number, of the type Gymnasium's is."""
        s = self._core.get("s")
        if s is None:
            raise ResetNeeded("there is no state yet: call reset() first")
        if self._s_always_numpy or self._core.get("lastaction") is None:
            return np.int64(s)  # type: ignore[return-value]  # Gymnasium's type
        return s

    @s.setter
    def s(self, value: int) -> None:
        self._core.set("s", state_number(value, int(self.observation_space.n), self._state_name))  # type: ignore[attr-defined]

    @property
    def lastaction(self) -> int | None:
        """The last action taken since the last reset, or None."""
        return self._core.get("lastaction")

    @lastaction.setter
    def lastaction(self, value: int | None) -> None:
        if self._core.get("s") is None and value is None:
            return
        self._core.set("lastaction", None if value is None else int(value))

    def _ansi(self) -> str:
        return self._core.ansi()
