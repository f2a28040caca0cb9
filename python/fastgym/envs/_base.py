"""What every fastgym env shares: a Rust core that owns the state and the random stream,
seeding exactly as Gymnasium seeds, ``np_random`` as a real NumPy Generator, pickling, the
parameters as attributes, reset, rendering and the human window.

An env on the generic core classes (``fastgym._core.<Name>Core``, one per env in the
extension's registry) is a declaration: its docstring, ``metadata``, spaces, a ``_params``
table of the core's parameters (attribute name: docstring; a parameter the class body gives a
value is a Gymnasium-style class attribute, see ``CoreEnv.__init_subclass__``), the
``_reset_bounds`` its reset options ``low``/``high`` default to (or the ``_reset_numbers`` or
``_state_option`` it takes instead), the state fields it shows (``_shared.state_field``),
and its ids (``_ids``, ``_renamed``, ``_legacy_ids``), which ``import fastgym`` registers.
Everything else is here."""

from __future__ import annotations

import copy
import dataclasses
from collections.abc import Callable
from typing import Any, cast

import gymnasium as gym
import numpy as np
from gymnasium.error import DependencyNotInstalled

from fastgym.envs._shared import StateOption, check_render_mode, param
from fastgym.envs._shared import read_only as read_only
from fastgym.error import NoDisplay, ResetNeeded


def seed_bytes(seed: Any) -> bytes:
    """Checks a seed as ``gymnasium.utils.seeding.np_random`` does and returns its
    little-endian bytes for the core's ``SeedSequence``."""
    if not isinstance(seed, int) or seed < 0:  # a bool is an int: True is seed 1, as in Gymnasium
        if not isinstance(seed, int):
            raise gym.error.Error(f"Seed must be a python integer, actual type: {type(seed)}")
        raise gym.error.Error(f"Seed must be greater or equal to zero, actual value: {seed}")
    return seed.to_bytes(max(1, (seed.bit_length() + 7) // 8), "little")


_MISSING = object()


# -- read-only views of the core's state -------------------------------------------------
# The core owns an env's state, so what an attribute hands out is a copy. The copies are
# read-only: changing one in place (``env.unwrapped.state[2] = 0.1``,
# ``env.unwrapped.P[5][0] = ...``) would change nothing the env does, so it raises instead.
# Assigning a whole new value works where the env supports it (``env.unwrapped.state = s``).
# Copies made with ``copy``, ``deepcopy`` or ``pickle`` are ordinary, writable lists and dicts.


def _refuse(self: Any, *args: Any, **kwargs: Any):
    raise TypeError(
        f"this {type(self).__mro__[1].__name__} is a read-only copy of the env's state, which the Rust core "
        "owns: changing it would change nothing the env does (copy.deepcopy gives a writable copy)"
    )


def fixed_size(name: str) -> property:
    """A picture-size attribute (``screen_width``, ``window_size``, ...) that keeps its first
    value: the core draws frames at Gymnasium's default sizes, so a new value, which
    Gymnasium's env would draw at, raises instead of being ignored."""
    key = "_fixed_" + name

    def get(self: Any) -> Any:
        return self.__dict__[key]

    def set(self: Any, value: Any) -> None:
        old = self.__dict__.get(key, _MISSING)
        if old is not _MISSING and value != old:
            raise AttributeError(
                f"{type(self).__name__}.{name} is {old!r}: fastgym's core draws the picture at this size, "
                f"which cannot be changed (Gymnasium's env would draw at {value!r})"
            )
        self.__dict__[key] = value

    return property(get, set, doc=f"``{name}`` of the picture (fixed: the core draws at it).")


class ReadOnlyList(list):
    """A list that refuses to change (equal to, and copied or pickled as, a plain list)."""

    __setitem__ = __delitem__ = __iadd__ = __imul__ = _refuse
    append = extend = insert = pop = remove = clear = sort = reverse = _refuse

    def __reduce__(self):
        return (list, (list(self),))


class ReadOnlyDict(dict):
    """A dict that refuses to change (equal to, and copied or pickled as, a plain dict)."""

    __setitem__ = __delitem__ = __ior__ = _refuse
    pop = popitem = setdefault = update = clear = _refuse

    def __reduce__(self):
        return (dict, (dict(self),))


@dataclasses.dataclass(frozen=True)
class LegacyId:
    """How a Gym 0.21 id (an env's ``_legacy_ids``, made by ``fastgym.legacy.make``) is built
    from a fastgym one."""

    target: str
    """The fastgym id that plays the game."""
    kwargs: dict = dataclasses.field(default_factory=dict)
    """Keywords Gym 0.21 registered (overridable by the caller)."""
    max_episode_steps: int | None = None
    reward_threshold: float | None = None
    observation: Callable[[Any], Any] | None = None
    """Converts a Gymnasium observation to the Gym 0.21 one."""
    observation_space: Callable[[Any], gym.spaces.Space] | None = None
    """Gym 0.21's observation space, from Gymnasium's."""
    core_params: dict = dataclasses.field(default_factory=dict)
    """Core parameters set where Gym 0.21's env behaved otherwise than the target's made
    without a render mode (the legacy env renders only for one call at a time)."""


class CoreEnv(gym.Env):
    """A ``gymnasium.Env`` whose state and randomness live in ``self._core``.

    ``np_random`` is a NumPy ``Generator(PCG64)`` whose state is always the state Gymnasium's
    env would have: the core links it and keeps both in step until the next seeded reset,
    which, as in Gymnasium, replaces it with a new Generator.
    """

    _core: Any
    _window: Any = None
    #: The ids ``import fastgym`` registers this env under, each with the keywords of its
    #: spec (``max_episode_steps``, ``reward_threshold``, ``kwargs``, ...) and ``batch``: whether
    #: ``make_vec`` steps it in the core's batch (``fastgym.vector.FastVectorEnv``).
    _ids: dict[str, dict[str, Any]] = {}
    #: Ids retired by Gymnasium, and the id that replaced each (``make`` names it).
    _renamed: dict[str, str] = {}
    #: Gym 0.21's ids of this env, with that version's settings (``fastgym.legacy``).
    _legacy_ids: dict[str, LegacyId] = {}
    #: The name of Gymnasium's pygame display surface for the env (``screen``,
    #: ``window_surface``, Taxi's ``window``), which is None, and ``clock`` too, until a
    #: human window opens, then that window's surface and ``pygame.time.Clock``, as in
    #: Gymnasium. None: the env has no such attributes until then (Blackjack's way).
    _screen_attr: str | None = "screen"
    #: Gymnasium's sprite images (pygame surfaces it loads at its first render), None here:
    #: the core draws the frames.
    _sprite_attrs: tuple[str, ...] = ()
    #: Gymnasium's attributes that hold its physics engine's Python objects (LunarLander's
    #: Box2D bodies ``moon`` and ``lander``, None until its first reset), which this env does
    #: not have: fastgym's core keeps them inside its own world.
    _engine_attrs: tuple[str, ...] = ()
    #: The core's parameters shown as attributes: Gymnasium's name and a docstring.
    _params: dict[str, str] = {}
    #: The defaults of the reset options ``low`` and ``high`` (None: the reset takes none).
    _reset_bounds: tuple[float, float] | None = None
    #: Reset options that are numbers, by name, with their defaults (``{"x_init": ...}``),
    #: read by Gymnasium's ``verify_number_and_cast`` (None: none).
    _reset_numbers: dict[str, float] | None = None
    #: The one reset option whose value the core reads (Blackjack's ``state``), if any.
    _state_option: StateOption | None = None
    #: The message of the ``ResetNeeded`` a render before the first reset raises (None: it
    #: returns None, as Gymnasium's CartPole does).
    _no_frame: str | None = None
    #: Whether ``render`` has drawn (or tried to) in ``rgb_array`` or ``human`` mode.
    _drawn = False
    #: Whether Gymnasium's env makes its pygame screen only for a human window (its Box2D
    #: envs), so that ``close`` turns ``isopen`` False only when a window was open.
    _screen_only_in_human_mode = False

    #: The parameters of ``_params`` that are plain class attributes (see ``__init_subclass__``).
    _class_params: tuple[str, ...] = ()

    def __init_subclass__(cls, **kwargs: Any) -> None:
        """Makes each parameter of ``_params`` an attribute. One the class body leaves out
        becomes a property that reads and writes the core. One the class body gives a value
        (``dt = 0.2``) stays a plain class attribute, as in Gymnasium: the core is given its
        value (the instance's or the class's) when the env is made, when it is set on the
        instance (a value the core refuses is rolled back with the error), and at each reset
        if it changed (on the class, say)."""
        super().__init_subclass__(**kwargs)
        for name, doc in cls.__dict__.get("_params", {}).items():
            if name not in cls.__dict__:
                setattr(cls, name, param(name, doc))
            elif not isinstance(cls.__dict__[name], property):
                cls._class_params = (*cls._class_params, name)
        if cls._class_params and "__setattr__" not in cls.__dict__:
            cls.__setattr__ = _set_pushing  # type: ignore[method-assign,assignment]
        if "metadata" not in cls.__dict__:
            return  # not an env of its own (a base class such as ModelEnv)
        handles = (cls._screen_attr, "clock") if cls._screen_attr is not None else ()
        for name in (*handles, *cls._sprite_attrs):
            if not hasattr(cls, name):
                setattr(cls, name, None)

    def _init_core(self, core: Any, render_mode: str | None) -> None:
        """Checks ``render_mode`` and takes ``core`` (the env's core, with its parameters,
        given the values of the class-attribute parameters)."""
        check_render_mode(self, render_mode)
        self._core = core
        self.render_mode = render_mode
        if self._class_params:
            self._push_class_params()

    # -- parameters that are class attributes --------------------------------------------
    def _class_param_values(self) -> list:
        """The class-attribute parameters as they are now (instance or class), lists copied
        so that a change in place is seen."""
        return [copy.copy(getattr(self, n)) for n in self._class_params]

    def _core_value(self, name: str, value: Any) -> Any:
        """``value`` of the class-attribute parameter ``name`` as the core reads it: a float
        (or floats) where the core's parameter is one (as Python's ``float()`` reads it), a
        string where it is one."""
        current = self._core.param(name)
        try:
            if isinstance(current, str):
                return value if isinstance(value, str) else repr(value)
            if isinstance(current, (list, tuple)):
                return [float(v) for v in value]
            return float(value)
        except (TypeError, ValueError) as e:
            what = f"{len(current)} numbers" if isinstance(current, (list, tuple)) else "a number"
            raise ValueError(f"{type(self).__name__}.{name}={value!r}: expected {what}") from e

    def _push_class_params(self) -> None:
        """Gives the core the current values of the class-attribute parameters."""
        values = self._class_param_values()
        for name, value in zip(self._class_params, values):
            self._core.set_param(name, self._core_value(name, value))
        self.__dict__["_pushed"] = values

    def _class_params_changed(self) -> bool:
        try:
            return bool(self._class_param_values() != self.__dict__.get("_pushed"))
        except ValueError:  # an array among them, which does not compare as one bool
            return True

    # -- reset -------------------------------------------------------------------------
    def _core_options(self, options: dict | None) -> Any:
        """The core's reset options of Gymnasium's ``options``: ``(low, high)`` as
        ``maybe_parse_reset_bounds`` reads them, for an env with ``_reset_bounds``; the
        values of ``_reset_numbers`` (each option's or its default) as
        ``verify_number_and_cast`` reads them, for an env with those, when there are options;
        the value of the ``_state_option``, for an env with one."""
        if self._state_option is not None:
            return self._state_option.read(self, options)
        if self._reset_numbers is not None:
            if options is None:
                return None
            from gymnasium.envs.classic_control.utils import verify_number_and_cast

            return tuple(verify_number_and_cast(options.get(k, v)) for k, v in self._reset_numbers.items())
        if self._reset_bounds is None or options is None or ("low" not in options and "high" not in options):
            return None  # the core's defaults, which are Gymnasium's
        from gymnasium.envs.classic_control.utils import maybe_parse_reset_bounds

        low, high = maybe_parse_reset_bounds(options, *self._reset_bounds)
        return (float(low), float(high))

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Starts an episode; ``seed`` seeds ``np_random`` first as Gymnasium does, and
        ``options`` are the env's reset options (for example ``low`` and ``high``)."""
        if self._class_params and self._class_params_changed():
            self._push_class_params()
        self._seed(seed)
        obs, info = self._core.reset(self._core_options(options))
        if self.render_mode == "human":
            self.render()
        return obs, info

    # -- seeding -----------------------------------------------------------------------
    def _seed(self, seed: int | None) -> None:
        """Seeds as ``super().reset(seed=seed)`` would, without touching the game."""
        if seed is not None:
            self._core.seed(seed_bytes(seed))
            self._np_random_seed = seed
        elif not self._core.seeded:
            self._np_random_seed = self._core.seed_from_entropy()

    @property
    def _np_random(self) -> np.random.Generator | None:
        if not self._core.seeded:
            return None
        gen = self._core.linked_generator()
        if gen is None:
            gen = np.random.Generator(np.random.PCG64(0))
            self._core.link_generator(gen)
        return gen

    @_np_random.setter
    def _np_random(self, value: np.random.Generator | None) -> None:
        if value is not None:
            self._core.adopt_generator(value)

    @property
    def np_random(self) -> np.random.Generator:
        """The env's random number generator, seeded from OS entropy if never seeded."""
        self._seed(None)
        return cast(np.random.Generator, self._np_random)  # seeded just above

    @np_random.setter
    def np_random(self, value: np.random.Generator) -> None:
        if not isinstance(value, np.random.Generator):
            raise TypeError(f"np_random must be a numpy.random.Generator, got {type(value).__name__}")
        self._core.adopt_generator(value)
        self._np_random_seed = -1

    @property
    def np_random_seed(self) -> int:
        """The seed of ``np_random``: the reset seed, the OS entropy, or -1 if set directly."""
        self._seed(None)
        return cast(int, self._np_random_seed)  # set by the seeding just above

    # -- pickling ----------------------------------------------------------------------
    _UNPICKLED: tuple[str, ...] = ("_window",)

    def __getstate__(self) -> dict:
        handles = (self._screen_attr or "screen", "clock")  # pygame objects, of the open window
        state = {k: v for k, v in self.__dict__.items() if k not in self._UNPICKLED and k not in handles}
        if self._steps_in_core():
            del state["step"]  # the core's own, bound again on loading; a step assigned stays
        return state

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        if "step" not in state:
            self._bind_step()

    # -- stepping ----------------------------------------------------------------------
    def step(self, action):
        """Takes ``action``; returns ``(observation, reward, terminated, truncated, info)``."""
        result = self._core.step(action)
        if self.render_mode == "human":
            self.render()
        return result

    def _steps_in_core(self) -> bool:
        """Whether ``env.step`` is the core's own method (bound by ``_bind_step``), not a
        Python step around it or one assigned by a user."""
        return getattr(self.__dict__.get("step"), "__self__", None) is self._core

    def _bind_step(self) -> None:
        """Lets ``env.step`` be the core's own method when nothing needs to run around it
        (no human window, no override in a subclass): one call across the boundary."""
        if self.render_mode != "human" and type(self).step is CoreEnv.step:
            self.__dict__["step"] = self._core.step

    # -- rendering ---------------------------------------------------------------------
    def render(self):
        """Draws the env as ``render_mode`` asks: ``"rgb_array"`` returns a frame (an
        ``(height, width, 3)`` uint8 array drawn by the core), ``"human"`` shows it in a
        window, ``"ansi"`` returns text where the env has it. With no render mode it warns
        and returns None, as Gymnasium's envs do."""
        if self.render_mode is None:
            env_id = self.spec.id if self.spec is not None else type(self).__name__
            gym.logger.warn(
                "You are calling render method without specifying any render mode. "
                "You can specify the render_mode at initialization, "
                f'e.g. fastgym.make("{env_id}", render_mode="rgb_array")'
            )
            return None
        if self.render_mode == "ansi":
            return self._ansi()
        self._drawn = True  # (Gymnasium's envs make their screen here, which close then closes)
        frame = self._frame()
        if frame is None or self.render_mode != "human":
            return frame
        self._show(frame)
        return None

    def _frame(self) -> np.ndarray | None:
        """The ``rgb_array`` frame of the current state (each env's core draws it)."""
        frame = self._core.render()
        if frame is None and self._no_frame is not None:
            raise ResetNeeded(self._no_frame)
        return frame

    def _ansi(self) -> str:
        """The ``ansi`` text of the current state, for envs that have one."""
        raise NotImplementedError(f"{type(self).__name__} has no ansi rendering")

    # -- the human window --------------------------------------------------------------
    def _show(self, frame: np.ndarray) -> None:
        if self._window is None:
            self._window = HumanWindow(frame.shape[1], frame.shape[0], self.metadata.get("render_fps", 30))
            setattr(self, self._screen_attr or "screen", self._window.screen)
            self.clock = self._window.clock
        self._window.show(frame)

    def close(self) -> None:
        had_window = self._window is not None
        if self._window is not None:
            self._window.close()
            self._window = None
            for name in (self._screen_attr or "screen", "clock"):
                self.__dict__.pop(name, None)
        made_screen = had_window if self._screen_only_in_human_mode else self._drawn
        if "isopen" in self.__dict__ and made_screen:  # as Gymnasium's: once it has a screen
            self.isopen = False


def _set_pushing(self: CoreEnv, name: str, value: Any) -> None:
    """``__setattr__`` of an env with class-attribute parameters: setting one on the instance
    gives it to the core, and a value the core refuses is rolled back with the error."""
    if name not in self._class_params or "_core" not in self.__dict__:
        object.__setattr__(self, name, value)
        return
    old = self.__dict__.get(name, _MISSING)
    object.__setattr__(self, name, value)
    try:
        self._push_class_params()
    except Exception:
        if old is _MISSING:
            del self.__dict__[name]
        else:
            self.__dict__[name] = old
        raise


class HumanWindow:
    """A pygame window that shows RGB frames at a frame rate (the ``human`` render mode)."""

    def __init__(self, width: int, height: int, fps: float, title: str = "fastgym"):
        try:
            import pygame
        except ImportError as e:
            raise DependencyNotInstalled('render_mode="human" needs pygame: pip install "fastgym[human]"') from e
        self.pygame = pygame
        advice = (
            "It needs a display: run it where DISPLAY (or WAYLAND_DISPLAY) is set, set "
            'SDL_VIDEODRIVER=dummy for an invisible window, or use render_mode="rgb_array".'
        )
        try:
            pygame.display.init()
            self.screen = pygame.display.set_mode((width, height))
        except pygame.error as e:
            pygame.display.quit()
            raise NoDisplay(f'render_mode="human" could not open a window ({e}). {advice}') from e
        # Without a display, pygame falls back to an invisible (offscreen) window, as it does
        # for Gymnasium's envs: the env runs as there, and nothing is seen.
        pygame.display.set_caption(title)
        self.clock = pygame.time.Clock()
        self.fps = fps

    def show(self, frame: np.ndarray) -> None:
        pg = self.pygame
        surface = pg.surfarray.make_surface(np.ascontiguousarray(frame.transpose(1, 0, 2)))
        self.screen.blit(surface, (0, 0))
        pg.event.pump()
        pg.display.update()
        self.clock.tick(self.fps)

    def close(self) -> None:
        self.pygame.display.quit()
