"""LunarLander-v3 and LunarLanderContinuous-v3 with a Rust core (a port of Box2D 2.3),
identical to Gymnasium's (with pybox2d 2.3.10) for the same seed and actions."""

from __future__ import annotations

import math

import numpy as np
from gymnasium import logger, spaces

from fastgym import _core
from fastgym.envs._base import CoreEnv, LegacyId
from fastgym.envs._shared import unbounded


class LunarLander(CoreEnv):
    """
    Lunar lander: fire the engines of a lander to bring it to rest on the landing pad.

    ## Description
    A rocket trajectory optimisation problem. The lander starts at the top of the screen,
    pushed by a random force, above a random terrain with a flat landing pad at `(0, 0)`
    between two flags. It has a main engine pointing down and two side engines; each
    firing throws the lander with a slightly random offset (the engines' dispersion).

    The physics is Box2D's: fastgym's core runs a Rust port of the part of Box2D 2.3.0 the
    env uses (the version pybox2d 2.3.10 bundles), in float32 and in Box2D's order of
    operations, with the Python around it (engines, wind, observation, reward) in float64
    as Gymnasium computes it. A seeded episode is bit for bit the episode Gymnasium plays:
    observations, rewards, flags and the NumPy generator.

    ## Action Space
    Discrete (`continuous=False`): `Discrete(4)`: 0 do nothing, 1 fire the left
    orientation engine, 2 fire the main engine, 3 fire the right orientation engine.

    Continuous (`continuous=True`): `Box(-1, +1, (2,), float32)`, clipped to `[-1, 1]`. The
    first value throttles the main engine: off below 0, from 50% to 100% power from 0 to 1.
    The second fires the side engines: below -0.5 the left one, above 0.5 the right one,
    from 50% to 100% power. A NaN or infinite value, or an action of another shape, is
    refused (`fastgym.error.InvalidAction`).

    ## Observation Space
    A float32 `ndarray` of shape `(8,)`: the lander's `x` and `y` (relative to the pad),
    its linear velocities `vx` and `vy`, its angle and angular velocity, and two booleans
    (1.0 or 0.0), whether each leg touches the ground.

    ## Rewards
    The change of a shaping term each step: closer to the pad and slower is better, tilted
    is worse, each leg on the ground is worth 10. Firing the main engine costs 0.3 per step
    (times its power), a side engine 0.03. An episode ends with -100 for a crash and +100
    for coming to rest (an int, as in Gymnasium).

    ## Starting State
    At the top centre, with a random initial force on its centre of mass.

    ## Episode End
    1. Termination: the lander's body touches the ground (a crash, -100).
    2. Termination: it leaves the screen sideways (`|x| >= 1`, -100).
    3. Termination: it comes to rest (Box2D puts its bodies to sleep, +100).
    4. Truncation: 1000 steps (the `TimeLimit` of `make`).

    ## Arguments
    ```python
    import fastgym
    env = fastgym.make("LunarLander-v3", continuous=False, gravity=-10.0,
                       enable_wind=False, wind_power=15.0, turbulence_power=1.5)
    ```
    - `continuous`: continuous actions (see Action Space); `LunarLanderContinuous-v3` is
      `LunarLander-v3` with `continuous=True`.
    - `gravity`: the gravitational acceleration, in `(-12, 0)`.
    - `enable_wind`: a wind and a turbulence (a torque), each
      `tanh(sin(2 k t) + sin(pi k t))` with `k = 0.01` from a random phase, applied while
      neither leg touches the ground.
    - `wind_power` (Gymnasium recommends 0 to 20) and `turbulence_power` (0 to 2): their
      magnitudes; values outside log Gymnasium's warning.

    `render_mode`: `"rgb_array"` (600x400 frames drawn by fastgym's core as Gymnasium draws
    them, pixel for pixel: the terrain, the engines' particles, the lander and its legs, the
    flags) or `"human"` (those frames in a pygame window at 50 frames per second:
    `pip install "fastgym[human]"`). With a render mode, as in Gymnasium, each engine firing
    throws a particle (a small Box2D body that falls and bounces on the terrain) which each
    `render()` ages, and removes after seven frames; they never touch the lander, so the
    observations, rewards and generator are those of the env without a render mode. An env
    holds at most 128 live particles (room for a frame every 9 steps): one stepped long
    without `render()` (Gymnasium ages them only there, and holds any number) makes none
    while it holds 128, warns at its next frame (once an episode), and its frames lack the
    particles it did not make for as long as Gymnasium's would have lived.

    ## Version History
    - v2 (Gym 0.21; `fastgym.legacy.make("LunarLander-v2")` and
      `LunarLanderContinuous-v2`): no wind, an unbounded observation space, and particles
      made at every engine firing whether or not the env renders (`env.render(mode=...)`
      draws them).
    - v3: Gymnasium 1.0's version (a fresh Box2D world every reset, the wind's determinism
      fixed).
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 50}
    #: Gymnasium 1.4's ids and specs (its LunarLanderContinuous-v3 is LunarLander-v3 with
    #: ``continuous=True``).
    _ids = {
        "LunarLander-v3": {"batch": True, "max_episode_steps": 1000, "reward_threshold": 200},
        "LunarLanderContinuous-v3": {
            "batch": True,
            "kwargs": {"continuous": True},
            "max_episode_steps": 1000,
            "reward_threshold": 200,
        },
    }
    #: Gym 0.21's ids: the same time limits and thresholds, its unbounded observation space.
    #: Its env had no wind and Gymnasium's defaults leave it off; the observation, reward
    #: and termination rules are the same. Gym 0.21 made its particles whether or not it
    #: rendered (and drew them, aged at each ``render()``): so does the legacy env. (Gym
    #: 0.21 kept one Box2D world across resets; the legacy env plays Gymnasium's episodes, a
    #: fresh world each reset, as every fastgym.legacy id plays Gymnasium's.)
    _legacy_ids = {
        id: LegacyId(
            target,
            max_episode_steps=1000,
            reward_threshold=200,
            observation_space=unbounded,
            core_params={"make_particles": True},
        )
        for id, target in [
            ("LunarLander-v2", "LunarLander-v3"),
            ("LunarLanderContinuous-v2", "LunarLanderContinuous-v3"),
        ]
    }
    _engine_attrs = ("moon", "lander")
    # (Gymnasium's render fails before reset too: it has no terrain yet)
    _no_frame = "there is nothing to draw yet: call reset() before render()"
    _screen_only_in_human_mode = True
    _params = {
        "gravity": "Gravitational acceleration, in (-12, 0) (-10.0).",
        "enable_wind": "Whether wind and turbulence blow while no leg touches the ground (False).",
        "wind_power": "The wind's magnitude (15.0).",
        "turbulence_power": "The turbulence's (torque's) magnitude (1.5).",
    }

    def __init__(
        self,
        render_mode: str | None = None,
        continuous: bool = False,
        gravity: float = -10.0,
        enable_wind: bool = False,
        wind_power: float = 15.0,
        turbulence_power: float = 1.5,
    ):
        assert -12.0 < gravity and gravity < 0.0, f"gravity (current value: {gravity}) must be between -12 and 0"
        if 0.0 > wind_power or wind_power > 20.0:
            logger.warn(f"wind_power value is recommended to be between 0.0 and 20.0, (current value: {wind_power})")
        if 0.0 > turbulence_power or turbulence_power > 2.0:
            logger.warn(
                f"turbulence_power value is recommended to be between 0.0 and 2.0, (current value: {turbulence_power})"
            )
        # With a render mode, Gymnasium's world also holds the engines' particles: the core
        # makes them then (the lander's physics is the same, see the core's docs).
        core = _core.LunarLanderContinuousCore if continuous else _core.LunarLanderCore
        self._init_core(
            core(
                gravity=float(gravity),
                enable_wind=bool(enable_wind),
                wind_power=float(wind_power),
                turbulence_power=float(turbulence_power),
                make_particles=render_mode is not None,
            ),
            render_mode,
        )
        self.continuous = bool(continuous)
        self.isopen = True
        self._warned_dropped = False
        self.prev_reward = None  # Gymnasium's attribute, which its env never changes either
        low = np.array([-2.5, -2.5, -10.0, -10.0, -2 * math.pi, -10.0, -0.0, -0.0]).astype(np.float32)
        high = np.array([2.5, 2.5, 10.0, 10.0, 2 * math.pi, 10.0, 1.0, 1.0]).astype(np.float32)
        self.observation_space = spaces.Box(low, high)
        if self.continuous:
            self.action_space = spaces.Box(-1, +1, (2,), dtype=np.float32)
        else:
            self.action_space = spaces.Discrete(4)
        self._bind_step()

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        self._warned_dropped = False  # (the warning is once per episode)
        return super().reset(seed=seed, options=options)

    def _frame(self) -> np.ndarray | None:
        frame = super()._frame()
        if frame is not None and not self._warned_dropped and self._core.get("particles_dropped"):
            self._warned_dropped = True
            logger.warn(
                "LunarLander holds at most 128 engine particles and made no more this episode "
                "(Gymnasium ages them only in render(): render after each step to keep them few); "
                "the frames lack the particles it did not make, as long as Gymnasium's would live"
            )
        return frame

    @property
    def game_over(self) -> bool:
        """Whether the lander's body has touched the ground this episode."""
        return bool(self._core.get("game_over"))


__all__ = ["LunarLander"]
