"""The wrappers ``fastgym.make`` puts on an env: Gymnasium's, with their step in one call.

``gymnasium.make`` puts ``PassiveEnvChecker``, ``OrderEnforcing`` and ``TimeLimit`` around an
env; each costs a Python call per step, several times the cost of a fastgym env's own step.
:func:`make` builds the same chain out of the classes below, each a subclass of Gymnasium's
wrapper of the same name, made as such (nothing is changed after construction). Gymnasium's
own code runs their ``__init__``, ``reset``, ``render``, ``close``, ``spec`` and the steps the
fast path leaves to it. Each class's base in the extension (``fastgym._core.TimeLimitStep``,
...) holds the attributes that the wrapper's step uses (``env``, ``_elapsed_steps`` and
``_max_episode_steps``, ``_has_reset``, ``checked_step`` and ``checked_data_reuse``), read
and written by name as on Gymnasium's wrappers, and gives the class a ``step`` that does, in
one call, what Gymnasium's steps of that wrapper and of the fastgym wrappers right below it
do, then calls the ``step`` of what lies below them as Python would (the env's core step, a
Python ``step`` of a subclass or of the human render mode, or one a user assigned).

Each call looks at the chain as it is: a wrapper that is not one of these classes, a class
that overrides ``step``, or a ``step`` assigned to a wrapper is called through Python, and a
wrapper whose state the fast path does not cover (before ``reset``, the env checker's first
and second steps, a time-limit counter that is not an int) runs Gymnasium's own ``step``.
So a user's wrappers, an assigned ``step`` and any change to the wrappers' attributes behave
exactly as they do on Gymnasium's wrappers. (Replacing a method of Gymnasium's wrapper
classes themselves, ``gymnasium.wrappers.TimeLimit.step = ...``, is not followed.)
"""

from __future__ import annotations

import dataclasses
from typing import Any

import gymnasium
from gymnasium.envs.registration import EnvSpec, load_env_creator

from fastgym import _core


class TimeLimit(_core.TimeLimitStep, gymnasium.wrappers.TimeLimit):
    """Gymnasium's ``TimeLimit``, whose step, with the fastgym wrappers below it, is one call."""


class OrderEnforcing(_core.OrderEnforcingStep, gymnasium.wrappers.OrderEnforcing):
    """Gymnasium's ``OrderEnforcing``, whose step, with the fastgym wrappers below it, is one call."""


class PassiveEnvChecker(_core.PassiveEnvCheckerStep, gymnasium.wrappers.PassiveEnvChecker):
    """Gymnasium's ``PassiveEnvChecker``, whose step, with the env below it, is one call."""


def _after_time_limit(limit: TimeLimit, result: Any) -> tuple:
    """What ``TimeLimit.step`` does once its env has stepped, for the values the extension
    leaves to Python (a counter that is no int, a result that is no 5-tuple)."""
    obs, reward, terminated, truncated, info = result
    limit._elapsed_steps += 1  # type: ignore[operator]  # None before a reset: Gymnasium's TypeError
    if limit._elapsed_steps >= limit._max_episode_steps:
        truncated = True
    return obs, reward, terminated, truncated, info


def _needs_gymnasium_render_handling(env_spec: EnvSpec, kwargs: dict[str, Any]) -> bool:
    """Whether ``gymnasium.make`` would do something about the render mode (a mode the env
    does not list: it adds ``HumanRendering`` or ``RenderCollection``, or warns)."""
    render_mode = kwargs.get("render_mode", env_spec.kwargs.get("render_mode"))
    if render_mode is None:
        return False
    entry_point = env_spec.entry_point
    if entry_point is None:
        return True  # gymnasium.make says what is wrong
    creator: Any = entry_point if callable(entry_point) else load_env_creator(entry_point)
    metadata = getattr(creator, "metadata", None)
    if not isinstance(metadata, dict):
        return False
    render_modes = metadata.get("render_modes")
    return render_modes is not None and render_mode not in render_modes


def make(
    env_spec: EnvSpec, max_episode_steps: int | None = None, disable_env_checker: bool | None = None, **kwargs: Any
) -> gymnasium.Env:
    """``gymnasium.make(env_spec, max_episode_steps, disable_env_checker, **kwargs)``, with the
    classes above in place of Gymnasium's three wrappers.

    ``gymnasium.make`` makes the env itself (its keywords, render mode and spec); the three
    wrappers go on in Gymnasium's order, under Gymnasium's rules. A spec with additional
    wrappers, or a render mode that ``gymnasium.make`` handles with a wrapper of its own, is
    made by ``gymnasium.make`` whole, Gymnasium's classes and all.
    """
    if env_spec.additional_wrappers or _needs_gymnasium_render_handling(env_spec, kwargs):
        return gymnasium.make(
            env_spec, max_episode_steps=max_episode_steps, disable_env_checker=disable_env_checker, **kwargs
        )
    bare = dataclasses.replace(env_spec, max_episode_steps=None, order_enforce=False, disable_env_checker=True)
    env = gymnasium.make(bare, **kwargs)
    if disable_env_checker is False or (disable_env_checker is None and env_spec.disable_env_checker is False):
        env = PassiveEnvChecker(env)
    if env_spec.order_enforce:
        env = OrderEnforcing(env)
    if max_episode_steps != -1:
        limit = max_episode_steps if max_episode_steps is not None else env_spec.max_episode_steps
        if limit is not None:
            env = TimeLimit(env, limit)
    return env
