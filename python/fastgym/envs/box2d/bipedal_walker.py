"""BipedalWalker-v3 and BipedalWalkerHardcore-v3 with a Rust core (a port of Box2D 2.3),
identical to Gymnasium's (with pybox2d 2.3.10) for the same seed and actions."""

from __future__ import annotations

import math

import numpy as np
from gymnasium import spaces

from fastgym import _core
from fastgym.envs._base import CoreEnv, LegacyId
from fastgym.envs._shared import state_field, unbounded


class BipedalWalker(CoreEnv):
    """
    Bipedal walker: drive the four joints of a two-legged robot to walk across a terrain.

    ## Description
    A 4-joint walker robot on a terrain 200 steps long: slightly uneven grass, or, with
    `hardcore=True`, grass with stumps, stairs and pits. To solve the normal version, get
    300 points in 1600 time steps; the hardcore one, 300 points in 2000 time steps.

    The physics is Box2D's: fastgym's core runs a Rust port of the part of Box2D 2.3.0 the
    env uses (the version pybox2d 2.3.10 bundles), in float32 and in Box2D's order of
    operations (contacts of polygons with edges and with polygons, motored revolute joints
    with limits, the lidar's ray casts), with the Python around it (terrain, motors,
    observation, reward) in float64 as Gymnasium computes it. A seeded episode of a new
    env is bit for bit the episode Gymnasium plays: observations, rewards, flags and the
    NumPy generator. So is every later episode of the same env: as Gymnasium does, it keeps
    one Box2D world for the env's life, emptied at each reset, whose broad phase numbers a
    new episode's bodies from the tree nodes the last one freed.

    ## Action Space
    `Box(-1, +1, (4,), float32)`: the motor commands of the hips and knees (left hip, left
    knee, right hip, right knee). Each joint's motor turns at its top speed (4 rad/s for a
    hip, 6 for a knee) in the direction of the command's sign, with a torque of
    `80 * clip(|a|, 0, 1)`. A NaN or infinite value, or an action of another shape, is
    refused (`fastgym.error.InvalidAction`).

    ## Observation Space
    A float32 `ndarray` of shape `(24,)`: the hull's angle, angular velocity and horizontal
    and vertical speeds; for each leg the hip's angle and speed, the knee's angle and speed,
    and whether the lower leg touches the ground (1.0 or 0.0); and ten lidar fractions (the
    distance to the terrain along ten rays from the hull, over 160/30 metres). There are no
    coordinates.

    ## Rewards
    Moving forward earns about 300 points in all up to the far end; keeping the hull level
    is rewarded (5 times the angle is subtracted from the shaping); each step's motor use
    costs `0.028 * clip(|a|, 0, 1)` per joint. Falling (the hull touching the ground) ends
    the episode with -100 (an int, as in Gymnasium). As in Gymnasium, a float32 action gives
    a `np.float32` reward (NumPy computes the motor costs in float32); other actions a
    `np.float64` one (fastgym's core computes the float32 way for an action given as a
    float32 array).

    ## Starting State
    Standing at the left end of the terrain, hull level, pushed by a random horizontal
    force of up to 5.

    ## Episode End
    1. Termination: the hull touches the ground (-100), or the walker goes off the left end.
    2. Termination: the walker reaches the far end of the terrain.
    3. Truncation: 1600 steps (2000 hardcore) (the `TimeLimit` of `make`).

    ## Arguments
    ```python
    import fastgym
    env = fastgym.make("BipedalWalker-v3", hardcore=False)
    ```
    - `hardcore`: the terrain with stumps, stairs and pits; `BipedalWalkerHardcore-v3` is
      `BipedalWalker-v3` with `hardcore=True`.

    `render_mode`: `"rgb_array"` (600x400 frames drawn by fastgym's core as Gymnasium draws
    them, pixel for pixel: the sky and clouds, the terrain scrolling with the walker, the
    walker, one lidar ray of the sweep, the flag) or `"human"` (those frames in a pygame
    window at 50 frames per second: `pip install "fastgym[human]"`).

    ## Version History
    - v3: returns the closest lidar trace instead of the furthest; faster video recording.
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 50}
    #: Gymnasium 1.4's ids and specs (its BipedalWalkerHardcore-v3 is BipedalWalker-v3 with
    #: ``hardcore=True``).
    _ids = {
        "BipedalWalker-v3": {"batch": True, "max_episode_steps": 1600, "reward_threshold": 300},
        "BipedalWalkerHardcore-v3": {
            "batch": True,
            "kwargs": {"hardcore": True},
            "max_episode_steps": 2000,
            "reward_threshold": 300,
        },
    }
    #: Gym 0.21's ids: the same time limits and thresholds, its unbounded observation space.
    _legacy_ids = {
        "BipedalWalker-v3": LegacyId(
            "BipedalWalker-v3", max_episode_steps=1600, reward_threshold=300, observation_space=unbounded
        ),
        "BipedalWalkerHardcore-v3": LegacyId(
            "BipedalWalkerHardcore-v3", max_episode_steps=2000, reward_threshold=300, observation_space=unbounded
        ),
    }
    _params = {"hardcore": "Whether the terrain has stumps, stairs and pits (False)."}
    _engine_attrs = ("hull",)
    # Gymnasium's render fails before reset too (it has no terrain yet).
    _no_frame = "there is nothing to draw yet: call reset() before render()"
    _screen_only_in_human_mode = True

    prev_shaping = state_field(
        "prev_shaping", "The shaping part of the last step's reward (None before the first reset's step); read-only."
    )

    def __init__(self, render_mode: str | None = None, hardcore: bool = False):
        self._init_core(_core.BipedalWalkerCore(hardcore=bool(hardcore)), render_mode)
        low = np.array(
            [-math.pi, -5.0, -5.0, -5.0, -math.pi, -5.0, -math.pi, -5.0, -0.0, -math.pi, -5.0, -math.pi, -5.0, -0.0]
            + [-1.0] * 10
        ).astype(np.float32)
        high = np.array(
            [math.pi, 5.0, 5.0, 5.0, math.pi, 5.0, math.pi, 5.0, 5.0, math.pi, 5.0, math.pi, 5.0, 5.0] + [1.0] * 10
        ).astype(np.float32)
        self.action_space = spaces.Box(
            np.array([-1, -1, -1, -1]).astype(np.float32), np.array([1, 1, 1, 1]).astype(np.float32)
        )
        self.observation_space = spaces.Box(low, high)
        self.isopen = True
        self._bind_step()

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        result = super().reset(seed=seed, options=options)
        if self.render_mode == "human":
            # Gymnasium's human reset shows two frames, one before its closing step and one
            # after; both count in the lidar's sweep, so the next frames draw the same ray.
            self.render()
        return result

    @property
    def game_over(self) -> bool:
        """Whether the hull has touched the ground this episode."""
        return bool(self._core.get("game_over"))


__all__ = ["BipedalWalker"]
