"""CarRacing-v3 with a Rust core (a port of Box2D 2.3 and of the env's pygame drawing),
identical to Gymnasium's (with pybox2d 2.3.10) for the same seed and actions, frames
included."""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces

from fastgym import _core
from fastgym.envs._base import CoreEnv, LegacyId
from fastgym.envs._shared import state_field

#: The observation's sides (Gymnasium's ``STATE_W``, ``STATE_H``).
STATE_W = STATE_H = 96


class CarRacing(CoreEnv):
    """
    Car racing: drive a car round a random track, seen from above, from its pixels.

    ## Description
    The easiest control task to learn from pixels: a top-down racing environment whose
    track is generated anew each episode (twelve checkpoints at random angles round a
    circle, joined by a road that turns towards each in turn, with red-white kerbs on the
    sharp bends). The car is a powerful rear-wheel drive: don't press the accelerator and
    turn at the same time. Some indicators are drawn at the bottom of the frame: the true
    speed, the four wheels' spins (ABS sensors), the steering wheel's position and the
    hull's turning (gyroscope).

    The physics is Box2D's: fastgym's core runs a Rust port of the part of Box2D 2.3.0 the
    env uses (the version pybox2d 2.3.10 bundles), in float32 and in Box2D's order of
    operations (the hull's four polygons and four wheels on motored revolute joints; the
    road's tiles as static sensors, their contacts made, updated and ended as Box2D's
    contact manager does, in its order), with the wheels' friction forces in float64 as
    Gymnasium computes them. The frames are drawn by the core as Gymnasium's pygame code
    draws them (antialiased road polygons, the car, the indicators, the score in pygame's
    font, ``smoothscale`` down). A seeded episode is bit for bit the episode Gymnasium
    plays: observations (every byte of every frame), rewards, flags, infos and the NumPy
    generator; so is every later episode of the same env, which keeps one world (and its
    broad phase's proxy numbering) for its life, as Gymnasium's does.

    ## Action Space
    With `continuous=True` (the default), `Box([-1, 0, 0], [1, 1, 1], (3,), float32)`:
    steering (-1 full left, +1 full right), gas and brake. As in Gymnasium, the action is
    read as float64 and not clipped to the space (the car clips the gas to `[0, 1]`); a NaN
    or infinite value, or an action of another shape, is refused
    (`fastgym.error.InvalidAction`).

    With `continuous=False`, `Discrete(5)`: 0 do nothing, 1 steer right, 2 steer left,
    3 gas, 4 brake. An action outside the space is refused (`InvalidAction`, as
    Gymnasium's env raises).

    ## Observation Space
    A top-down `96x96` RGB image of the car and the track: a uint8 `ndarray` of shape
    `(96, 96, 3)`, the frame turned with the car (which sits at the middle of the width and
    a quarter of the height) and zoomed in over the first second.

    ## Rewards
    -0.1 every frame and +1000/N for every track tile visited, where N is the number of
    tiles of the track: finished in 732 frames, the reward is 1000 - 0.1*732 = 926.8
    points. Leaving the playfield gives -100 (an int, as in Gymnasium) and ends the episode.

    ## Starting State
    At rest in the middle of the road, at the track's first tile.

    ## Episode End
    1. Termination: every tile visited, or tile 0 reached again after visiting more than
       `lap_complete_percent` of them (`info["lap_finished"]` is True).
    2. Termination: the car leaves the playfield (`info["lap_finished"]` is False, -100).
    3. Truncation: 1000 steps (the `TimeLimit` of `make`).

    ## Arguments
    ```python
    import fastgym
    env = fastgym.make("CarRacing-v3", lap_complete_percent=0.95, domain_randomize=False, continuous=True)
    ```
    - `lap_complete_percent=0.95`: the fraction of the tiles that must be visited before
      reaching the start again completes a lap.
    - `domain_randomize=False`: new colours (road, background, grass) drawn at each reset.
      With it, `reset(options={"randomize": False})` keeps the last episode's colours.
    - `continuous=True`: continuous (True) or discrete (False) actions.
    - `verbose`: taken, as Gymnasium takes it; fastgym prints nothing.

    `render_mode`: `"rgb_array"` (600x400 frames drawn by fastgym's core as Gymnasium draws
    them, the skid marks included), `"state_pixels"` (the 96x96 frame) or `"human"` (the
    1000x800 surface in a pygame window at 50 frames per second, as Gymnasium's shows it:
    `pip install "fastgym[human]"`); every frame is Gymnasium's, pixel for pixel.

    ## Version History
    - v3: the domain randomisation's colours drawn at reset from the seeded generator; the
      lap's end a termination.
    - v2: finishing the lap a termination instead of a truncation (1.0.0).
    - v1: track completion logic changed, domain randomisation added (0.24.0).
    - v0: original version.
    """

    metadata = {"render_modes": ["human", "rgb_array", "state_pixels"], "render_fps": 50}
    #: Gymnasium 1.4's id and spec.
    _ids = {"CarRacing-v3": {"batch": True, "max_episode_steps": 1000, "reward_threshold": 900}}
    #: Gym 0.21's id: the same time limit and threshold. (Its CarRacing-v0 ended a lap only
    #: when every tile was visited and had no domain randomisation; the legacy env plays
    #: Gymnasium's v3 episodes, as every fastgym.legacy id plays Gymnasium's.)
    _legacy_ids = {"CarRacing-v0": LegacyId("CarRacing-v3", max_episode_steps=1000, reward_threshold=900)}
    _params = {
        "domain_randomize": "Whether each reset draws new colours for the road, background and grass (False).",
        "lap_complete_percent": "The fraction of the tiles to visit before the start completes a lap (0.95).",
    }
    #: Gymnasium's Box2D objects (the car, the road's tiles), None before its first reset.
    _engine_attrs = ("car", "road")
    _screen_only_in_human_mode = True

    reward = state_field("reward", "The episode's reward so far (None before the first reset); read-only.")
    prev_reward = state_field("prev_reward", "The reward at the last step (None before the first reset); read-only.")
    tile_visited_count = state_field(
        "tile_visited_count", "How many of the track's tiles the car has visited (None before the first reset)."
    )
    t = state_field("t", "The episode's time in seconds, 1/50 a step (None before the first reset); read-only.")
    new_lap = state_field("new_lap", "Whether the car reached the start after a lap (None before the first reset).")
    track = state_field(
        "track", "The track's points, rows of (alpha, beta, x, y) (None before the first reset); read-only.", np.float64
    )

    def __init__(
        self,
        render_mode: str | None = None,
        verbose: bool = False,
        lap_complete_percent: float = 0.95,
        domain_randomize: bool = False,
        continuous: bool = True,
    ):
        core = _core.CarRacingCore if continuous else _core.CarRacingDiscreteCore
        self._init_core(
            core(lap_complete_percent=float(lap_complete_percent), domain_randomize=bool(domain_randomize)),
            render_mode,
        )
        self.continuous = bool(continuous)
        self.verbose = verbose
        self.isopen = True
        # Gymnasium's pygame surfaces, None until it draws (the core draws here).
        self.surf = None
        self.invisible_state_window = None
        self.invisible_video_window = None
        if self.continuous:
            self.action_space = spaces.Box(
                np.array([-1, 0, 0]).astype(np.float32), np.array([+1, +1, +1]).astype(np.float32)
            )
        else:
            self.action_space = spaces.Discrete(5)
        self.observation_space = spaces.Box(low=0, high=255, shape=(STATE_H, STATE_W, 3), dtype=np.uint8)
        self._bind_step()

    def _frame(self) -> np.ndarray | None:
        """The frame of ``render()``: in ``state_pixels`` mode the 96x96 one (showing the
        reward after the step, as Gymnasium's draws it), in ``human`` mode the 1000x800
        surface Gymnasium's window shows, else the 600x400 ``rgb_array`` one."""
        if self.render_mode in ("state_pixels", "human"):
            return self._core.render_mode(self.render_mode)
        return super()._frame()

    def _core_options(self, options: dict | None) -> Any:
        """Gymnasium's ``options["randomize"]``, read only with ``domain_randomize``: False
        (any false value) keeps the last episode's colours."""
        if self._core.param("domain_randomize") and isinstance(options, dict) and "randomize" in options:
            return bool(options["randomize"])
        return None


__all__ = ["CarRacing"]
