"""What the grid-world toy-text envs share with Gymnasium's: integer states with the
transition model ``P``, the current state ``s`` and ``lastaction``, and ``ansi``/``rgb_array``
renders that the core draws."""

from __future__ import annotations

from fastgym.envs._base import CoreEnv
from fastgym.error import ResetNeeded


class ModelEnv(CoreEnv):
    """A toy-text env over a core exposing ``transition_model()``, ``s``, its last action,
    ``ansi()`` and ``rgb()``."""

    _P = None
    _UNPICKLED = CoreEnv._UNPICKLED + ("_P",)  # rebuilt from the core on demand
    #: The core's attribute holding the last action (Taxi's core names it as Gymnasium does).
    _last_action_attr = "last_action"

    @property
    def P(self) -> dict[int, dict[int, list[tuple]]]:
        """Gymnasium's transition model: ``P[s][a] = [(prob, next_state, reward, terminated), ...]``."""
        if self._P is None:
            self._P = self._core.transition_model()
        return self._P

    @property
    def s(self) -> int:
        """The current state number."""
        s = self._core.s
        if s is None:
            raise ResetNeeded("there is no state yet: call reset() first")
        return s

    @s.setter
    def s(self, value: int) -> None:
        self._core.s = int(value)

    @property
    def lastaction(self) -> int | None:
        """The last action taken since the last reset, or None."""
        return getattr(self._core, self._last_action_attr)

    @lastaction.setter
    def lastaction(self, value: int | None) -> None:
        setattr(self._core, self._last_action_attr, None if value is None else int(value))

    def _frame(self):
        return self._core.rgb()

    def _ansi(self) -> str:
        return self._core.ansi()
