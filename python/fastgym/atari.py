"""Atari 2600 games: ale-py's emulator behind ``fastgym.make``, with Gymnasium's preprocessing.

Install the extra, whose ale-py wheel ships the ROMs::

    pip install "fastgym[atari]"

Then every id ale-py registers with Gymnasium, and the Gym-era ids it no longer registers, are
fastgym ids::

    >>> import fastgym
    >>> env = fastgym.make("ALE/Pong-v5", obs_type="grayscale", frameskip=1)
    >>> env = fastgym.atari.make_preprocessed("PongNoFrameskip-v4", seed=0)   # DQN's pipeline
    >>> import fastgym.legacy as gym; env = gym.make("Pong-v4")              # the Gym 0.21 API

The env is ale-py's own ``ale_py.env.AtariEnv`` (the real Stella emulator), subclassed only
to check the action: ale-py indexes its action list with the action, so ``-1`` silently
plays the last action and ``6`` raises ``IndexError: list index out of range``; here both
raise :class:`fastgym.error.InvalidAction` naming the valid range and the actions' meanings.
Frames, rewards and random streams are ale-py's: a seeded episode through ``fastgym.make``
is the one ``gymnasium.make`` with ale-py plays (``tests/test_atari.py`` checks it).
Every keyword ``AtariEnv`` takes passes through (``obs_type`` ``"rgb"``/``"grayscale"``/
``"ram"``, ``frameskip``, ``repeat_action_probability``, ``full_action_space``, ``mode``,
``difficulty``, ``max_num_frames_per_episode``, ``continuous``, ``sound_obs``,
``render_mode``), and a misspelt one is refused with the nearest suggested.

Nothing here imports ale-py until an Atari id is asked for (``fastgym.make``,
``fastgym.spec``, ``fastgym.legacy.make``) or the registry is printed, so ``import fastgym``
stays fast. Without the extra, an Atari id raises :class:`AtariNotInstalled`, saying what
to install.

The ids and their settings
--------------------------

ale-py 0.12 (``ale_py/registration.py``) registers, for each of its 104 single-player ROMs,
``ALE/{Game}-v5``, and for the 62 games of the Gym era ``{Game}-v0``, ``{Game}-v4``,
``{Game}NoFrameskip-v0`` and ``{Game}NoFrameskip-v4``, all with
``max_num_frames_per_episode=108_000`` (30 minutes of play; the emulator truncates) and no
``max_episode_steps``. fastgym registers the ``ALE/`` ids with ale-py's own settings, read
from Gymnasium's registry at registration. Every id of the Gym era, those ale-py still
registers and those it dropped (the ``Deterministic`` flavour and the ``-ram``
observations), gets the settings Gym 0.21 registered it with: a ``TimeLimit`` of
``max_episode_steps`` agent steps, and no frame limit in the emulator. So ``Pong-v0`` is the
``Pong-v0`` of the papers that used it; ``gymnasium.make("Pong-v0")`` with ale-py gives the
same game with ale-py's newer limits instead (the same frames and rewards until one of the
limits ends the episode).

==============================  =========  ===========  ==================  ===================
id                              frameskip  repeat prob  max_episode_steps   max frames/episode
==============================  =========  ===========  ==================  ===================
``ALE/Pong-v5`` (ale-py)        4          0.25         --                  108,000
``Pong-v0``                     (2, 5)     0.25         10,000              --
``Pong-v4``                     (2, 5)     0.0          100,000             --
``PongNoFrameskip-v0/v4``       1          0.25 / 0.0   400,000 (b)         --
``PongDeterministic-v0``        4 (a)      0.25         100,000             --
``PongDeterministic-v4``        4 (a)      0.0          100,000             --
``Pong-ram-v0``                 (2, 5)     0.25         10,000              --
``Pong-ram-v4``                 (2, 5)     0.0          100,000             --
``Pong-ramDeterministic-v0/v4`` 4 (a)      0.25 / 0.0   100,000             --
``Pong-ramNoFrameskip-v0/v4``   1          0.25 / 0.0   400,000 (b)         --
``ALE/Pong-ram-v5``             4          0.25         --                  108,000
==============================  =========  ===========  ==================  ===================

(a) 3 for SpaceInvaders (its lasers blink with period 4: a skip of 4 never shows them).
(b) ``100_000 * 4``, the Deterministic frameskip times 100k (300,000 for SpaceInvaders).

``(2, 5)`` is a stochastic frameskip: each step repeats the action 2, 3 or 4 times, drawn
from the env's ``np_random``. ``repeat prob`` is ``repeat_action_probability``, the sticky
actions of Machado et al. (2018). All use the minimal action set (``full_action_space=False``).
ale-py 0.9+ replaced Gym 0.21's time limits of the image ids (``Pong-v0``...) by the
108,000-frame limit; fastgym keeps Gym 0.21's, as for the ids ale-py dropped.
``ALE/{Game}-ram-v5`` (registered by ale-py up to 0.8) is
``ALE/{Game}-v5`` with ``obs_type="ram"``.

Preprocessing
-------------

:func:`make_preprocessed` composes Gymnasium's ``AtariPreprocessing`` (no-op starts, frame
skip with the max of the last two frames, resize, grayscale, life loss), ``ClipReward`` and
``FrameStackObservation`` in one call. The settings the DQN literature used:

- Mnih et al. (2015, Nature DQN), and OpenAI Baselines after it: ``{Game}NoFrameskip-v4``
  (no sticky actions), up to 30 no-ops at the start, frame skip 4 with the max over the
  last two frames, 84x84 grayscale, 4 stacked frames, rewards clipped to [-1, 1], and a
  lost life ending the training episode (``terminal_on_life_loss=True``; Baselines'
  ``EpisodicLifeEnv``, which only resets the game on a real game over; Gymnasium's
  ``terminal_on_life_loss`` ends the episode outright). Evaluation: 5 minutes of play
  (18,000 frames), an epsilon of 0.05.
- Machado et al. (2018), the protocol of ``ALE/*-v5``: sticky actions (0.25) instead of
  no-op starts, frame skip 4, no life-loss signal, the full action space recommended.

``make_preprocessed``'s defaults (30 no-ops, skip 4, 84x84 grayscale, 4 frames, clipped
rewards, no life-loss termination) are Nature DQN's except for the life loss; pass
``terminal_on_life_loss=True`` for the training setting.
"""

from __future__ import annotations

import operator
import re
from typing import Any

import gymnasium

from fastgym.error import FastgymError, InvalidAction

__all__ = [
    "AtariEnv",  # noqa: F822 (made on first use, by __getattr__)
    "AtariNotInstalled",
    "GYM_ERA_GAMES",
    "make_preprocessed",
    "make_vec",
    "register_envs",
    "is_atari_id",
]

#: The 62 games the Gym era registered v0/v4 ids for (ale-py 0.12's ``legacy_games``), snake_case.
GYM_ERA_GAMES = (
    "adventure", "air_raid", "alien", "amidar", "assault", "asterix", "asteroids", "atlantis",
    "bank_heist", "battle_zone", "beam_rider", "berzerk", "bowling", "boxing", "breakout",
    "carnival", "centipede", "chopper_command", "crazy_climber", "defender", "demon_attack",
    "double_dunk", "elevator_action", "enduro", "fishing_derby", "freeway", "frostbite",
    "gopher", "gravitar", "hero", "ice_hockey", "jamesbond", "journey_escape", "kangaroo",
    "krull", "kung_fu_master", "montezuma_revenge", "ms_pacman", "name_this_game", "phoenix",
    "pitfall", "pong", "pooyan", "private_eye", "qbert", "riverraid", "road_runner", "robotank",
    "seaquest", "skiing", "solaris", "space_invaders", "star_gunner", "tennis", "time_pilot",
    "tutankham", "up_n_down", "venture", "video_pinball", "wizard_of_wor", "yars_revenge", "zaxxon",
)  # fmt: skip

#: The Deterministic flavour's frameskip (Gym 0.21): 4, but 3 for SpaceInvaders.
DETERMINISTIC_FRAMESKIP = 4
SPACE_INVADERS_FRAMESKIP = 3
#: Gym 0.21's time limits, in agent steps.
V0_MAX_EPISODE_STEPS = 10_000
MAX_EPISODE_STEPS = 100_000
#: ale-py's frame limit for its ids: 108,000 frames, 30 minutes at 60 frames a second.
MAX_NUM_FRAMES_PER_EPISODE = 108_000
#: The versions' sticky-action probabilities.
REPEAT_ACTION_PROBABILITY = {"v0": 0.25, "v4": 0.0}
STOCHASTIC_FRAMESKIP = (2, 5)

#: The namespace fastgym.pprint_registry prints the games under.
SECTION = "atari"
_ALE_ENTRY_POINT = "ale_py.env:AtariEnv"
_ENTRY_POINT = "fastgym.atari:AtariEnv"
_INSTALL = 'pip install "fastgym[atari]"'


class AtariNotInstalled(FastgymError, gymnasium.error.DependencyNotInstalled):
    """An Atari id asked for without ale-py (the ``atari`` extra) installed."""


def _game_name(rom: str) -> str:
    """``space_invaders`` -> ``SpaceInvaders``, as ale-py names its ids."""
    return rom.title().replace("_", "")


_GYM_ERA_NAMES = frozenset(_game_name(g) for g in GYM_ERA_GAMES)
_OLD_ID = re.compile(r"^(?P<name>[A-Za-z]+?)(?P<ram>-ram)?(?P<flavour>Deterministic|NoFrameskip)?-v(?P<version>[04])$")


def is_atari_id(id: str) -> bool:
    """Whether ``id`` names an Atari env (``ALE/...``, or a Gym-era game's v0/v4 id), without
    importing ale-py."""
    if id.startswith("ALE/"):
        return True
    match = _OLD_ID.match(id)
    return match is not None and match["name"] in _GYM_ERA_NAMES


def _is_atari_spec(spec) -> bool:
    return spec.entry_point == _ENTRY_POINT


# ----------------------------------------------------------------------------- the env
_env_class = None


def _make_env_class():
    """``AtariEnv``: ale-py's env, with the action checked (created on first use, so that this
    module imports without ale-py)."""
    global _env_class
    if _env_class is not None:
        return _env_class
    ale_env = _import_ale().env

    class AtariEnv(ale_env.AtariEnv):
        __doc__ = (
            "ale-py's ``AtariEnv`` (see its docstring below), whose ``step`` refuses an action "
            "outside ``action_space`` with ``fastgym.error.InvalidAction``.\n\n"
            + (ale_env.AtariEnv.__init__.__doc__ or "")
        )

        def step(self, action):
            if not self.continuous:
                _check_action(self, action)
            return super().step(action)

    AtariEnv.__module__ = __name__
    AtariEnv.__qualname__ = "AtariEnv"
    _env_class = AtariEnv
    return AtariEnv


def _check_action(env, action) -> None:
    n = len(env._action_set)
    try:
        index = operator.index(action)
    except TypeError:
        index = None
    if index is None or not 0 <= index < n:
        meanings = ", ".join(f"{i} {m}" for i, m in enumerate(env.get_action_meanings()))
        raise InvalidAction(
            f"{_game_name(env._game)} takes an integer action in 0..{n - 1} ({meanings}), "
            f"got {action!r} ({type(action).__name__})."
        )


def __getattr__(name: str):
    if name == "AtariEnv":
        return _make_env_class()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


# ----------------------------------------------------------------------------- registration
_registered = False


def _import_ale(id: str | None = None):
    try:
        import ale_py
        import ale_py.env  # noqa: F401
    except ImportError as e:
        what = f"{id!r} is an Atari game, and Atari" if id else "Atari"
        raise AtariNotInstalled(
            f"{what} games are played by ale-py, which is not installed ({e}). "
            f"Install fastgym's atari extra: {_INSTALL} (ale-py's wheel ships the ROMs)."
        ) from e
    return ale_py


def register_envs(id: str | None = None) -> None:
    """Registers every Atari id with fastgym (once; imports ale-py).

    ``fastgym.make``/``spec`` call it for an Atari-looking ``id``, which only names the id in
    the error when ale-py is missing.

    Raises:
        AtariNotInstalled: ale-py cannot be imported.
    """
    global _registered
    if _registered:
        return
    _import_ale(id)  # registers ale-py's ids with Gymnasium
    from fastgym.registration import register

    ale_specs = {k: s for k, s in gymnasium.registry.items() if s.entry_point == _ALE_ENTRY_POINT}
    gym_era = _gym_era_ids()
    for key, s in ale_specs.items():
        if key in gym_era:
            continue  # registered once below, with Gym 0.21's settings
        register(
            id=key,
            entry_point=_ENTRY_POINT,
            kwargs=dict(s.kwargs),
            max_episode_steps=s.max_episode_steps,
            reward_threshold=s.reward_threshold,
            nondeterministic=s.nondeterministic,
            vector_entry_point=s.vector_entry_point,
        )
        if s.namespace == "ALE" and f"ALE/{s.name}-ram-v{s.version}" not in ale_specs:
            register(
                id=f"ALE/{s.name}-ram-v{s.version}",
                entry_point=_ENTRY_POINT,
                kwargs={**s.kwargs, "obs_type": "ram"},
                max_episode_steps=s.max_episode_steps,
                vector_entry_point=None,
            )
    # Gym 0.21's settings for every Gym-era id, including those ale-py re-registered with
    # its own newer limits.
    for key, (kwargs, max_steps) in gym_era.items():
        register(id=key, entry_point=_ENTRY_POINT, kwargs=kwargs, max_episode_steps=max_steps)
    _registered = True


def _gym_era_ids() -> dict[str, tuple[dict, int]]:
    """Gym 0.21's Atari ids: id -> (AtariEnv keywords, max_episode_steps)."""
    ids = {}
    for game in GYM_ERA_GAMES:
        skip = SPACE_INVADERS_FRAMESKIP if game == "space_invaders" else DETERMINISTIC_FRAMESKIP
        for obs_type, tag in (("rgb", ""), ("ram", "-ram")):
            name = _game_name(game) + tag
            for version, sticky in REPEAT_ACTION_PROBABILITY.items():
                base = {
                    "game": game,
                    "obs_type": obs_type,
                    "repeat_action_probability": sticky,
                    "full_action_space": False,
                }
                plain_steps = V0_MAX_EPISODE_STEPS if version == "v0" else MAX_EPISODE_STEPS
                ids[f"{name}-{version}"] = ({**base, "frameskip": STOCHASTIC_FRAMESKIP}, plain_steps)
                ids[f"{name}Deterministic-{version}"] = ({**base, "frameskip": skip}, MAX_EPISODE_STEPS)
                ids[f"{name}NoFrameskip-{version}"] = ({**base, "frameskip": 1}, MAX_EPISODE_STEPS * skip)
    return ids


def pprint_section(num_cols: int = 3) -> str:
    """fastgym.pprint_registry's Atari section: the games, and the id patterns each has."""
    header = f"{'=' * 5} {SECTION} {'=' * 5}\n"
    try:
        register_envs()
    except AtariNotInstalled:
        return header + f"(not installed: {_INSTALL})"
    from fastgym.registration import registry

    v5 = sorted(s.name for s in registry.values() if s.namespace == "ALE" and not s.name.endswith("-ram"))
    old = sorted(_GYM_ERA_NAMES)
    width = max(map(len, v5)) + 1
    cols = max(num_cols, 1) * 2
    rows = [" ".join(n.ljust(width) for n in v5[i : i + cols]).rstrip() for i in range(0, len(v5), cols)]
    legend = (
        f"{len(v5)} games, each as ALE/{{Game}}-v5 and ALE/{{Game}}-ram-v5; the {len(old)} of the Gym era\n"
        "(Pong, Breakout, SpaceInvaders, ...) also as {Game}[-ram][Deterministic|NoFrameskip]-v0/-v4,\n"
        "e.g. Pong-v4, PongNoFrameskip-v4, Pong-ramDeterministic-v0. Settings: help(fastgym.atari)."
    )
    return header + legend + "\n" + "\n".join(rows)


# ----------------------------------------------------------------------------- preprocessing
def make_preprocessed(
    id: str,
    *,
    noop_max: int = 30,
    frame_skip: int = 4,
    screen_size: int | tuple[int, int] = 84,
    grayscale: bool = True,
    terminal_on_life_loss: bool = False,
    frame_stack: int = 4,
    clip_rewards: bool = True,
    scale_obs: bool = False,
    seed: int | None = None,
    **make_kwargs: Any,
) -> gymnasium.Env:
    """An Atari env with the DQN preprocessing, in one call: Gymnasium's wrappers composed.

    ``fastgym.make(id, frameskip=1, **make_kwargs)``, then ``AtariPreprocessing(noop_max,
    frame_skip, screen_size, terminal_on_life_loss, grayscale_obs=grayscale, scale_obs)``,
    then ``ClipReward(-1, 1)`` if ``clip_rewards``, then ``FrameStackObservation(frame_stack)``
    if ``frame_stack > 1``. The skipping is ``AtariPreprocessing``'s (the max of the last two
    frames), so the emulator's own frameskip is set to 1 for ``frame_skip > 1`` (ids such as
    ``ALE/Pong-v5`` default to 4; ``PongNoFrameskip-v4`` is 1 already).

    Args:
        id: an Atari id, ``"PongNoFrameskip-v4"`` (Nature DQN's) or ``"ALE/Pong-v5"``.
        seed: if given, the first ``reset()`` plays the episode ``reset(seed=seed)`` plays, and
            ``action_space`` is seeded with it: the results are those of composing the
            wrappers by hand and calling ``env.reset(seed=seed)``, ``env.action_space.seed(seed)``.
        make_kwargs: ``AtariEnv``'s keywords (``repeat_action_probability``, ``mode``, ...).

    See the module docstring for the settings the DQN literature used.
    """
    from gymnasium.wrappers import AtariPreprocessing, ClipReward, FrameStackObservation

    from fastgym.registration import make, spec

    if frame_skip > 1:
        emulator_skip = make_kwargs.get("frameskip", spec(id).kwargs.get("frameskip", 4))
        if "frameskip" in make_kwargs and emulator_skip != 1:
            raise ValueError(
                f"frameskip={emulator_skip!r} with frame_skip={frame_skip}: AtariPreprocessing skips "
                "frames itself, so the emulator's frameskip must be 1 (leave it out)."
            )
        make_kwargs["frameskip"] = 1
    env = make(id, **make_kwargs)
    env = AtariPreprocessing(
        env,
        noop_max=noop_max,
        frame_skip=frame_skip,
        screen_size=screen_size,
        terminal_on_life_loss=terminal_on_life_loss,
        grayscale_obs=grayscale,
        scale_obs=scale_obs,
    )
    if clip_rewards:
        env = ClipReward(env, -1.0, 1.0)
    if frame_stack > 1:
        env = FrameStackObservation(env, frame_stack)
    if seed is not None:
        base = env.unwrapped
        base.seed_game(seed)  # type: ignore[attr-defined]  # what reset(seed=seed) does before resetting the game
        base.load_game()  # type: ignore[attr-defined]
        env.action_space.seed(seed)
    return env


# ----------------------------------------------------------------------------- batches (sketch)
def make_vec(id: str, num_envs: int, **kwargs: Any):
    """A sketch, for the vector issue: ``num_envs`` copies of an ``ALE/*-v5`` game in ale-py's
    own batched C++ ``AtariVectorEnv`` (threads, and its preprocessing built in: 84x84
    grayscale, 4 stacked frames, no-op starts and reward clipping by default).

    The spec's ``game``, ``repeat_action_probability``, ``full_action_space``, ``frameskip`` and
    ``max_num_frames_per_episode`` are passed on, then ``kwargs`` (``AtariVectorEnv``'s own:
    ``num_threads``, ``img_height``, ``stack_num``, ``reward_clipping``, ``autoreset_mode``...).
    ``fastgym.make_vec(id, num_envs)`` calls this for Atari ids. ale-py's engine autoresets
    in the ``NEXT_STEP`` (default) and ``SAME_STEP`` modes; it has no ``DISABLED`` mode, so
    that one is refused with a pointer to ``vectorization_mode="sync"``.
    """
    mode = kwargs.get("autoreset_mode")
    if mode is not None and str(getattr(mode, "value", mode)).lower() == "disabled":
        raise ValueError(
            "ale-py's vector engine has no DISABLED autoreset mode; use "
            f'fastgym.make_vec({id!r}, {num_envs}, vectorization_mode="sync", '
            'vector_kwargs={"autoreset_mode": AutoresetMode.DISABLED}) for Gymnasium\'s sync vector env'
        )
    from fastgym.registration import spec

    env_spec = spec(id)
    if not env_spec.vector_entry_point:
        raise ValueError(f"{id} has no batched form; ale-py batches the ALE/{{Game}}-v5 ids.")
    ale_py = _import_ale(id)
    base = {
        k: v
        for k, v in env_spec.kwargs.items()
        if k in {"game", "repeat_action_probability", "full_action_space", "frameskip", "max_num_frames_per_episode"}
    }
    if isinstance(base.get("frameskip"), tuple):
        raise ValueError("AtariVectorEnv takes a fixed frameskip")
    return ale_py.vector_env.AtariVectorEnv(num_envs=num_envs, **{**base, **kwargs})
