"""The Gym 0.21 interface over fastgym's envs, for code written before Gymnasium.

Old lectures and books call ``import gym`` and use the API Gym had until 2022. Change that one
line and their code runs unchanged on fastgym::

    import fastgym.legacy as gym

    env = gym.make("Blackjack-v0")
    env.seed(0)                                   # returns [0]
    state = env.reset()                           # the observation alone
    state, reward, done, info = env.step(1)       # four values
    frame = env.render(mode="rgb_array")          # the mode is chosen at each call
    env.close()

How each call maps onto the modern (Gymnasium 1.x) API of the env underneath, ``env.env``:

===================================  =====================================================
Gym 0.21 (``fastgym.legacy``)        Gymnasium / ``fastgym.make``
===================================  =====================================================
``gym.make(id, **kwargs)``           ``fastgym.make(id, **kwargs)``, ``render_mode=None``
``env.seed(n)`` -> ``[n]``           the seeding half of ``env.reset(seed=n)``: the next
                                     ``reset()`` deals what ``reset(seed=n)`` deals
``obs = env.reset()``                ``obs, info = env.reset()``
``obs, r, done, info = env.step(a)`` ``obs, r, terminated, truncated, info = env.step(a)``;
                                     ``done = terminated or truncated``, and when the time
                                     limit ends the episode ``info["TimeLimit.truncated"]``
                                     is ``not terminated`` (as Gym 0.21's ``TimeLimit``)
``env.render(mode="human")``         ``render_mode`` fixed at ``make``; here ``"human"``
                                     (a window; for FrozenLake, Taxi and CliffWalking the
                                     text picture printed to stdout, as Gym 0.21 did),
                                     ``"rgb_array"`` (a frame) or ``"ansi"`` (text, where
                                     the env has it) at each call
``env._max_episode_steps``           the ``TimeLimit``'s, as Gym 0.21's ``TimeLimit`` had
``gym.spaces``, ``from gym import``  ``fastgym.legacy.spaces``: Gymnasium's spaces (their
``spaces``                           subclasses) that print as Gym 0.21's did
===================================  =====================================================

Old ids are Gym 0.21's envs as that version registered them:

- ``Blackjack-v0``: the rules of Gymnasium's ``Blackjack-v1`` with ``natural=False,
  sab=False`` (Gym 0.21's defaults) and the usable ace observed as a Python ``bool``,
  ``(12, 1, False)``, as Gym 0.21 returned it.
- ``CartPole-v0`` (200 steps) and ``MountainCar-v0`` (200 steps) keep their time limits;
  CartPole's observation space keeps Gym 0.21's finite bounds (``np.finfo(np.float32).max``
  where Gymnasium now writes ``inf``).

Every other fastgym id (``CartPole-v1``, ``MountainCarContinuous-v0``, ``Acrobot-v1``,
``Pendulum-v1``, ``Blackjack-v1``, ...) is the current env behind the old calls.

What stays modern:

- The random streams are Gymnasium's (``numpy.random.Generator``), not Gym 0.21's
  ``RandomState``: a seeded episode is the one ``gymnasium.make(id).reset(seed=n)`` plays,
  not the one Gym 0.21 played with the same seed.
- The spaces are Gymnasium's, seen through :mod:`fastgym.legacy.spaces`: every env's
  ``action_space`` and ``observation_space`` is an instance of a subclass of the Gymnasium
  space (``isinstance``, ``==``, ``seed``, ``contains`` and the random stream of ``sample``
  are Gymnasium's) that prints as Gym 0.21 printed it, ``Box(-1.0, 1.0, (3,), float32)``
  (the lowest and highest bound) where Gymnasium prints ``Box([ 0.  0. -1.], 1.0, (3,),
  float32)``, and whose ``Discrete.sample()`` is a Python ``int``, as in Gym 0.21. The
  space shares its generator with the Gymnasium env's own (``env.env.action_space``).
- ``render(mode="human")`` returns None (Gym 0.21's classic-control viewer returned True),
  and its window keeps the env's ``render_fps``, as Gymnasium's human mode does.
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from collections.abc import Callable
from typing import TYPE_CHECKING, Any, Literal, SupportsFloat, cast

import gymnasium
import numpy as np
from gymnasium.envs.registration import EnvSpec

from fastgym import registration
from fastgym.envs._base import LegacyId
from fastgym.error import UnknownEnv, suggestion
from fastgym.legacy import spaces

if TYPE_CHECKING:
    from fastgym.envs._base import HumanWindow

__all__ = ["make", "LegacyEnv", "spaces", "env_ids"]

# ----------------------------------------------------------------------------- old ids
#: Gym 0.21's own ids, with that version's settings (gym/envs/__init__.py of gym 0.21.0), as
#: each env declares them (its ``_legacy_ids``, gathered when ``fastgym`` registers its envs).
_OLD_IDS: dict[str, LegacyId] = registration._LEGACY_IDS


def env_ids() -> list[str]:
    """Every id ``fastgym.legacy.make`` accepts: Gym 0.21's old ids and fastgym's own."""
    return sorted(set(_OLD_IDS) | set(registration.registry))


# ----------------------------------------------------------------------------- the env
class LegacyEnv:
    """A Gymnasium env behind Gym 0.21's calls (see the module docstring for the mapping).

    Attributes:
        env: the wrapped Gymnasium env, as ``fastgym.make`` returns it (with its time limit
            and checks); use it for anything modern.
        unwrapped: the fastgym env at the bottom.
        action_space, observation_space: the spaces (Gym 0.21's bounds for old ids), as
            :mod:`fastgym.legacy.spaces` classes: they print as Gym 0.21's did.
        spec: the spec, under the id it was made with (``Blackjack-v0``).
        metadata: the env's metadata, plus Gym 0.21's ``render.modes`` and
            ``video.frames_per_second`` keys.

    Other public attributes are read from the wrapped env, as Gym 0.21's wrappers did.
    """

    #: ``fastgym.mc`` calls ``env.seed(seed)`` on envs that set this.
    _legacy_api = True
    #: Gym 0.21's default; Gymnasium 1.x no longer has the attribute.
    reward_range = (-math.inf, math.inf)

    def __init__(
        self,
        env: gymnasium.Env,
        spec: EnvSpec | None = None,
        observation: Callable[[Any], Any] | None = None,
        observation_space: spaces.Space | None = None,
    ):
        self.env = env
        self.spec = spec if spec is not None else env.spec
        self._observation = observation
        self.action_space = spaces.from_gymnasium(env.action_space)
        self.observation_space = spaces.from_gymnasium(
            observation_space if observation_space is not None else env.observation_space
        )
        self._window: HumanWindow | None = None
        base_metadata = dict(getattr(env.unwrapped, "metadata", {}) or {})
        self.metadata = {
            **base_metadata,
            "render.modes": self._render_modes(base_metadata),
            "video.frames_per_second": base_metadata.get("render_fps", 30),
        }

    # -- the Gym 0.21 calls ------------------------------------------------------------
    def seed(self, seed: int | None = None) -> list[int]:
        """Seeds the env's generator as ``reset(seed=seed)`` would, without dealing an
        episode: the next ``reset()`` starts the episode ``reset(seed=seed)`` starts.

        Returns ``[seed]`` as Gym 0.21 did (with ``seed=None``, the entropy-drawn seed).
        """
        if seed is None:  # a fresh seed from OS entropy, as seeding.np_random(None) draws
            seed = cast(int, np.random.SeedSequence().entropy)  # drawn, so an int
        base = self.env.unwrapped
        if hasattr(base, "_seed"):  # a fastgym env: its core owns the generator
            base._seed(seed)
        elif hasattr(base, "seed_game"):  # ale-py's AtariEnv: seeds its emulator and generator
            base.seed_game(seed)
            base.load_game()  # type: ignore[attr-defined]
        else:
            from gymnasium.utils import seeding

            base._np_random, base._np_random_seed = seeding.np_random(seed)
        return [seed]

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Starts an episode and returns its first observation (Gymnasium's ``info`` is
        dropped). ``seed`` and ``options`` are the modern keywords, for convenience."""
        obs, _info = self.env.reset(seed=seed, options=options)
        return self._convert(obs)

    def step(self, action) -> tuple[Any, SupportsFloat, bool, dict]:
        """Takes ``action``; returns ``(observation, reward, done, info)``.

        ``done`` is ``terminated or truncated``. When the time limit ended the episode,
        ``info["TimeLimit.truncated"]`` is set to ``not terminated`` (Gym 0.21's rule: True
        when the limit alone ended it, False when the env terminated on that last step).
        """
        obs, reward, terminated, truncated, info = self.env.step(action)
        if truncated:
            info = dict(info)
            info["TimeLimit.truncated"] = not terminated
        return self._convert(obs), reward, bool(terminated or truncated), info

    def render(self, mode: str = "human", **kwargs):
        """Draws the env's current state in ``mode``, chosen at this call as in Gym 0.21.

        - ``"human"``: shows the frame in a pygame window (ticking at the env's
          ``render_fps``) and returns None. Headless, set ``SDL_VIDEODRIVER=dummy``. The
          grid worlds (FrozenLake, Taxi, CliffWalking) print their text picture to stdout
          instead, as they did in Gym 0.21.
        - ``"rgb_array"``: returns the frame, an ``(height, width, 3)`` uint8 array.
        - ``"ansi"``: returns the text picture, for envs that draw one (Blackjack).

        The env underneath was made with ``render_mode=None``; the frame is asked of it for
        this one call, so rendering never changes the episode or its random stream.
        """
        if kwargs:
            raise TypeError(f"render() takes only mode=, got {sorted(kwargs)}")
        modes = self.metadata["render.modes"]
        if mode not in modes:
            raise ValueError(f"{self._id} renders in modes {modes}, not {mode!r}")
        if mode == "human":
            if self._prints_text():
                print(self._ask("ansi"), end="")
                return None
            frame = self._ask("rgb_array")
            self._show(frame)
            return None
        return self._ask(mode)

    def close(self) -> None:
        """Closes the window, if one was opened, and the env."""
        if self._window is not None:
            self._window.close()
            self._window = None
        self.env.close()

    # -- Gym 0.21's other members ------------------------------------------------------
    @property
    def unwrapped(self):
        """The fastgym env at the bottom of the wrappers."""
        return self.env.unwrapped

    @property
    def np_random(self) -> np.random.Generator:
        return self.env.unwrapped.np_random

    @property
    def _max_episode_steps(self) -> int:
        """The time limit, as Gym 0.21's ``TimeLimit`` kept it (AttributeError without one);
        assigning it changes the limit, as it did there."""
        return self._time_limit()._max_episode_steps

    @_max_episode_steps.setter
    def _max_episode_steps(self, value: int) -> None:
        self._time_limit()._max_episode_steps = value

    @property
    def _elapsed_steps(self) -> int | None:
        """The steps of this episode so far, as Gym 0.21's ``TimeLimit`` kept them."""
        return self._time_limit()._elapsed_steps

    def _time_limit(self) -> Any:
        layer = self.env
        while isinstance(layer, gymnasium.Wrapper):
            if isinstance(layer, gymnasium.wrappers.TimeLimit):
                return layer
            layer = layer.env
        raise AttributeError(f"{self._id} has no time limit, so no _max_episode_steps or _elapsed_steps")

    def __getattr__(self, name: str):
        if name in ("_max_episode_steps", "_elapsed_steps"):
            self._time_limit()  # the property found no time limit: say so
        if name.startswith("_") or name == "env":
            raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")
        try:
            return getattr(self.env, name)
        except AttributeError:
            return self.env.get_wrapper_attr(name)  # down to the env, as Gym 0.21's wrappers did

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> Literal[False]:
        self.close()
        return False

    def __str__(self) -> str:
        return f"<{type(self).__name__}<{self._id}>>"

    __repr__ = __str__

    def __getstate__(self) -> dict:
        state = dict(self.__dict__)
        state["_window"] = None
        return state

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)

    # -- internals ---------------------------------------------------------------------
    @property
    def _id(self) -> str:
        return self.spec.id if self.spec is not None else type(self.env.unwrapped).__name__

    def _convert(self, obs):
        return obs if self._observation is None else self._observation(obs)

    @staticmethod
    def _render_modes(metadata: dict) -> list[str]:
        own = list(metadata.get("render_modes", []))
        modes = []
        if "rgb_array" in own:
            modes += ["human", "rgb_array"]
        if "ansi" in own:
            modes.append("ansi")
        return modes

    def _prints_text(self) -> bool:
        """Whether Gym 0.21's human mode of this env printed text (the toy-text grid worlds)."""
        from fastgym.envs.toy_text._model import ModelEnv

        return isinstance(self.env.unwrapped, ModelEnv)

    def _ask(self, mode: str):
        """The env's ``render()`` in ``mode``, for this call only."""
        base = self.env.unwrapped
        previous = base.render_mode
        base.render_mode = mode
        try:
            return base.render()
        finally:
            base.render_mode = previous

    def _show(self, frame: np.ndarray) -> None:
        if self._window is None:
            from fastgym.envs._base import HumanWindow

            fps = self.metadata.get("render_fps", 30)
            self._window = HumanWindow(frame.shape[1], frame.shape[0], fps, title=self._id)
        self._window.show(frame)


# ----------------------------------------------------------------------------- make
def make(id: str, **kwargs: Any) -> LegacyEnv:
    """Makes an env with Gym 0.21's interface: ``gym.make("Blackjack-v0")``.

    Args:
        id: a Gym 0.21 id (``Blackjack-v0``, ``CartPole-v0``, ``MountainCar-v0``) or any
            fastgym id (``CartPole-v1``, ``Pendulum-v1``, ...; see ``env_ids()``).
        kwargs: the env's keywords (``natural=True``), and ``max_episode_steps``. There is
            no ``render_mode``: choose it at each call, ``env.render(mode=...)``.

    Raises:
        fastgym.error.UnknownEnv: for an id neither Gym 0.21 nor fastgym has, suggesting
            the nearest.
    """
    if not isinstance(id, str):
        raise TypeError(f"an env id is a string such as 'Blackjack-v0', got {type(id).__name__}")
    if "render_mode" in kwargs:
        raise TypeError(
            "fastgym.legacy.make takes no render_mode: the Gym 0.21 API chooses it at each "
            'call, env.render(mode="rgb_array"). For a fixed render_mode use fastgym.make.'
        )
    old = _OLD_IDS.get(id)
    if old is None:
        if id not in registration.registry and not registration.lazy_register(id):  # Atari: on demand
            message = f"fastgym.legacy has no environment {id!r}.{suggestion(id, env_ids())}"
            raise UnknownEnv(message + " fastgym.legacy.env_ids() lists them all.")
        old = LegacyId(id)
    env_kwargs = {**old.kwargs, **kwargs}
    if old.max_episode_steps is not None:
        env_kwargs.setdefault("max_episode_steps", old.max_episode_steps)
    with warnings.catch_warnings():
        # Asking for an old version is the point here: no "out of date" warning.
        warnings.filterwarnings("ignore", message=".*is out of date.*")
        env = registration.make(old.target, **env_kwargs)
    for name, value in old.core_params.items():
        env.unwrapped._core.set_param(name, value)  # type: ignore[attr-defined]
    spec = env.spec
    if spec is not None and (spec.id != id or old.reward_threshold is not None):
        spec = dataclasses.replace(
            spec,
            id=id,
            reward_threshold=old.reward_threshold if old.reward_threshold is not None else spec.reward_threshold,
        )
    space = env.observation_space
    if old.observation_space is not None:
        space = old.observation_space(space)
    return LegacyEnv(env, spec=spec, observation=old.observation, observation_space=space)
