"""fastgym's registry: ``make``, ``register``, ``spec`` and ``pprint_registry``, working as
Gymnasium's do, over fastgym's own envs.

Each fastgym env is registered twice: here under its plain id (``"Blackjack-v1"``), and with
Gymnasium under the namespace ``fastgym`` (``gymnasium.make("fastgym/Blackjack-v1")``).
``fastgym.make`` checks the id and the keywords first, suggesting the nearest valid ones,
then makes the env with ``gymnasium.make`` and wraps it as ``gymnasium.make`` does (env
checker, order enforcing, time limit, under Gymnasium's rules), with ``fastgym.wrappers``'
subclasses of those three, whose step is one call into the extension.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable
from typing import Any, cast

import gymnasium
from gymnasium.envs.registration import EnvSpec, load_env_creator

from fastgym.error import BadKeyword, UnknownEnv, suggestion

NAMESPACE = "fastgym"

#: Every fastgym env spec, by id.
registry: dict[str, EnvSpec] = {}

#: Ids of the Gym era (or retired by Gymnasium 1.4) and where they live now (filled from
#: each env's ``_renamed`` when ``fastgym`` registers its envs).
_OLD_IDS: dict[str, str] = {}

#: Old ids that ``fastgym.legacy`` still makes (each env's ``_legacy_ids``).
_LEGACY_IDS: dict[str, Any] = {}

#: The keywords ``gymnasium.make`` itself takes, beside the env's own.
_MAKE_KEYWORDS = ("max_episode_steps", "disable_env_checker")


def register(id: str, entry_point: Any, **kwargs: Any) -> None:
    """Registers an env with fastgym and, under ``fastgym/``, with Gymnasium.

    Takes the arguments of ``gymnasium.register``.
    """
    spec = EnvSpec(id=id, entry_point=entry_point, **kwargs)
    registry[id] = spec
    if spec.namespace is None:
        gymnasium.register(id=f"{NAMESPACE}/{id}", entry_point=entry_point, **kwargs)


def spec(id: str) -> EnvSpec:
    """The spec registered under ``id`` (with or without the ``fastgym/`` prefix)."""
    if not isinstance(id, str):
        raise TypeError(f"an env id is a string such as 'Blackjack-v1', got {type(id).__name__}")
    key = id[len(NAMESPACE) + 1 :] if id.startswith(NAMESPACE + "/") else id
    found = registry.get(key)
    if found is None and lazy_register(key):
        found = registry.get(key)
    if found is not None:
        return found
    message = f"fastgym has no environment {id!r}."
    if key in _OLD_IDS:
        message += f" {key} is an old id: use fastgym.make({_OLD_IDS[key]!r}) for the current version"
        message += f", or fastgym.legacy.make({key!r}) for the Gym 0.21 API." if key in _LEGACY_IDS else "."
    else:
        message += suggestion(key, registry)
        if key in gymnasium.registry:
            message += f" Gymnasium has it: gymnasium.make({key!r})."
    message += " fastgym.pprint_registry() lists them all."
    raise UnknownEnv(message)


def _accepted_keywords(env_spec: EnvSpec) -> tuple[list[str], bool]:
    creator: Callable[..., Any] | str | None = env_spec.entry_point
    if creator is None:
        raise gymnasium.error.Error(f"{env_spec.id} registered but entry_point is not specified")
    if isinstance(creator, str):
        creator = load_env_creator(creator)
    target = creator.__init__ if inspect.isclass(creator) else creator
    params = inspect.signature(target).parameters
    takes_any = any(p.kind is inspect.Parameter.VAR_KEYWORD for p in params.values())
    names = [n for n, p in params.items() if n != "self" and p.kind is not inspect.Parameter.VAR_KEYWORD]
    return names, takes_any


def check_keywords(env_spec: EnvSpec, kwargs: dict[str, Any]) -> None:
    """Refuses a keyword the env (or ``gymnasium.make``) does not take, suggesting the nearest.

    Raises:
        fastgym.error.BadKeyword: naming the keyword, the nearest one and all it takes.
    """
    names, takes_any = _accepted_keywords(env_spec)
    if takes_any:
        return
    allowed = list(names) + list(_MAKE_KEYWORDS)
    for key in kwargs:
        if key not in allowed:
            raise BadKeyword(
                f"{env_spec.id} takes no keyword {key!r}.{suggestion(key, allowed)} It takes: {', '.join(allowed)}."
            )


def make(id: str | EnvSpec, **kwargs: Any) -> gymnasium.Env:
    """Makes a registered env, wrapped as ``gymnasium.make`` wraps it (with the wrapper
    classes of ``fastgym.wrappers``, Gymnasium's own with a faster step).

    Args:
        id: an id such as ``"Blackjack-v1"`` (see ``fastgym.pprint_registry()``), or an EnvSpec.
        kwargs: the env's keyword arguments, ``render_mode``, and ``gymnasium.make``'s own
            (``max_episode_steps``, ``disable_env_checker``).

    Raises:
        fastgym.error.UnknownEnv: for an unregistered id, suggesting the nearest.
        fastgym.error.BadKeyword: for a keyword the env does not take, suggesting the nearest.
        TypeError: for a ``render_mode`` that is not a string. (A string the env does not
            list is taken, with Gymnasium's warning, as ``gymnasium.make`` takes it.)
    """
    env_spec = id if isinstance(id, EnvSpec) else spec(id)
    check_keywords(env_spec, kwargs)
    render_mode = kwargs.get("render_mode")
    if render_mode is not None and not isinstance(render_mode, str):
        # (gymnasium.make fails on it with an AttributeError of its own code.)
        raise TypeError(f"render_mode must be None or a string such as 'rgb_array', got {render_mode!r}")
    from fastgym import wrappers

    return wrappers.make(env_spec, **kwargs)


def lazy_register(id: str) -> bool:
    """Registers the family of envs ``id`` belongs to if it is one registered on demand (the
    Atari games: their registration imports ale-py). Returns whether it did.

    Raises:
        fastgym.atari.AtariNotInstalled: an Atari id without the ``atari`` extra.
    """
    from fastgym import atari

    if not atari.is_atari_id(id):
        return False
    atari.register_envs(id)
    return True


def pprint_registry(*, num_cols: int = 3, disable_print: bool = False) -> str | None:
    """Prints fastgym's env ids grouped by family, as ``gymnasium.pprint_registry`` does, and
    then the Atari games (a summary: there are hundreds of ids)."""
    from fastgym import atari

    own = {key: s for key, s in registry.items() if not atari._is_atari_spec(s)}
    text = cast(str, gymnasium.pprint_registry(own, num_cols=num_cols, disable_print=True))
    text += "\n" + atari.pprint_section(num_cols)
    if disable_print:
        return text
    print(text)
    return None
