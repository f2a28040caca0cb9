"""The wrappers ``fastgym.make`` leaves on an env, with their step fused into one call.

``gymnasium.make`` puts ``PassiveEnvChecker``, ``OrderEnforcing`` and ``TimeLimit`` around an
env; each costs a Python call per step, several times the cost of a fastgym env's own step.
:func:`fuse` gives the outermost of them a ``step`` that does what the three do in one call
into the extension, reading and writing the wrappers' own attributes (``checked_step``,
``_has_reset``, ``_elapsed_steps``, ``_max_episode_steps``), so they remain Gymnasium's
wrappers with Gymnasium's state and ``isinstance`` checks, and the first step (which runs
the env checker) or a step before ``reset`` still goes through their Python code.

The outermost wrapper's class becomes the subclass of the same name defined here, which
only adds pickling that drops and restores the fused step.
"""

from __future__ import annotations

import gymnasium
from gymnasium.wrappers import OrderEnforcing as _OrderEnforcing
from gymnasium.wrappers import PassiveEnvChecker as _PassiveEnvChecker
from gymnasium.wrappers import TimeLimit as _TimeLimit

from fastgym import _core


def _getstate(self) -> dict:
    state = self.__dict__.copy()
    state.pop("step", None)
    return state


def _setstate(self, state: dict) -> None:
    self.__dict__.update(state)
    fuse(self)


class TimeLimit(_TimeLimit):
    """Gymnasium's ``TimeLimit`` whose step, with the wrappers below it, is one call."""

    __getstate__, __setstate__ = _getstate, _setstate


class OrderEnforcing(_OrderEnforcing):
    """Gymnasium's ``OrderEnforcing`` whose step, with the wrappers below it, is one call."""

    __getstate__, __setstate__ = _getstate, _setstate


class PassiveEnvChecker(_PassiveEnvChecker):
    """Gymnasium's ``PassiveEnvChecker`` whose step, with the env below it, is one call."""

    __getstate__, __setstate__ = _getstate, _setstate


_ROLES = {
    _PassiveEnvChecker: "checker",
    PassiveEnvChecker: "checker",
    _OrderEnforcing: "order",
    OrderEnforcing: "order",
    _TimeLimit: "limit",
    TimeLimit: "limit",
}
_FUSED_CLASS = {_TimeLimit: TimeLimit, _OrderEnforcing: OrderEnforcing, _PassiveEnvChecker: PassiveEnvChecker}


def fuse(env: gymnasium.Env) -> gymnasium.Env:
    """Fuses the step of ``make``'s wrappers over a fastgym env; leaves anything else as it is.

    Only a chain of those three wrappers (each at most once) over a fastgym env whose own
    step is its core's (no human window) is fused. Returns ``env``.
    """
    from fastgym.envs._base import CoreEnv

    roles: dict[str, gymnasium.Env] = {}
    layer = env
    while isinstance(layer, gymnasium.Wrapper):
        role = _ROLES.get(type(layer))
        if role is None or role in roles:
            return env
        roles[role] = layer
        layer = layer.env
    if not roles or not isinstance(layer, CoreEnv) or "step" not in layer.__dict__:
        return env
    outer_class = _FUSED_CLASS.get(type(env), type(env))
    env.__class__ = outer_class
    env.__dict__["step"] = _core.FusedStep(
        env, outer_class.step, layer.__dict__["step"], roles.get("checker"), roles.get("order"), roles.get("limit")
    )
    return env
