"""MountainCarContinuous-v0 with a Rust core, identical to Gymnasium's for the same seed and
actions, whatever the action's dtype."""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

from fastgym import _core
from fastgym.envs._base import CoreEnv, fixed_size, read_only

#: Gymnasium's bounds (those of MountainCar-v0) and the default start.
MIN_POSITION, MAX_POSITION, MAX_SPEED = -1.2, 0.6, 0.07
RESET_LOW, RESET_HIGH = -0.6, -0.4


class Continuous_MountainCarEnv(CoreEnv):
    """
    Continuous mountain car: drive an underpowered car up a hill with as little force as
    possible.

    ## Description
    The valley of `MountainCar-v0`, with a continuous force instead of three actions: the
    car starts at the bottom of a sinusoidal valley and must reach the flag on top of the
    right hill, which its engine is too weak to climb directly, so it has to build up
    momentum. Every step costs the square of the force applied. This MDP first appeared in
    Andrew Moore's PhD thesis, [Efficient Memory-based Learning for Robot Control](https://www.cl.cam.ac.uk/techreports/UCAM-CL-TR-209.pdf)
    (1990).

    The physics runs in fastgym's Rust core and the start comes from a NumPy-identical
    PCG64: a seeded episode is bit for bit the episode Gymnasium 1.4 plays. That includes
    the precision of each operation, which in Gymnasium follows NumPy 2's promotion rules:
    the state is float32 after every step, so a float32 action keeps the velocity update
    in float32, while a float64 or integer action makes it float64, and a clipped action
    (a Python float) takes the state's precision. fastgym reproduces each case.

    ## Action Space
    `Box(-1.0, 1.0, (1,), float32)`: the force applied to the car. It is clipped to
    `[-1, 1]` and multiplied by a power of 0.0015. Accepted: a NumPy array (or anything
    `np.asarray` reads) of shape `(1,)` and float32, float64 or integer dtype, with a
    finite value; anything else raises `fastgym.error.InvalidAction`.

    ## Transition Dynamics
    *velocity<sub>t+1</sub> = velocity<sub>t</sub> + force * power - 0.0025 * cos(3 * position<sub>t</sub>)*

    *position<sub>t+1</sub> = position<sub>t</sub> + velocity<sub>t+1</sub>*

    with force the action clipped to `[-1, 1]` and power 0.0015. The velocity is clipped to
    `[-0.07, 0.07]` and the position to `[-1.2, 0.6]`; hitting the left wall is inelastic
    (the velocity becomes 0).

    ## Observation Space
    A float32 `ndarray` of shape `(2,)` (a new array each step):

    | Num | Observation                          | Min   | Max  | Unit         |
    |-----|--------------------------------------|-------|------|--------------|
    | 0   | position of the car along the x-axis | -1.2  | 0.6  | position (m) |
    | 1   | velocity of the car                  | -0.07 | 0.07 | velocity (v) |

    ## Rewards
    `-0.1 * action²` every step (the action unclipped), plus 100 on the step that reaches
    the flag. An action whose square overflows float64 (|action| > ~1.3e154, where
    Gymnasium's `math.pow` raises `OverflowError`) raises `InvalidAction`.

    ## Starting State
    Position uniform in `[-0.6, -0.4)` (see the `low`/`high` reset options), velocity 0.

    ## Episode End
    1. Termination: the position reaches 0.45 (the flag) with a velocity of at least
       `goal_velocity`.
    2. Truncation: 999 steps (the `TimeLimit` of `make`).

    ## Information
    An empty dict.

    ## Arguments
    ```python
    import fastgym
    env = fastgym.make("MountainCarContinuous-v0", render_mode="rgb_array", goal_velocity=0.1)
    obs, info = env.reset(seed=123, options={"low": -0.7, "high": -0.5})
    ```
    - `goal_velocity=0`: the velocity the car must have at the flag for the episode to end
      (compared as Gymnasium compares it: a Python float is rounded to float32 against the
      float32 velocity).
    - `render_mode`: `"rgb_array"` (a 600x400 picture drawn by fastgym's core) or `"human"`
      (that picture in a pygame window at 30 frames per second).
    - reset `options`: `low` and `high`, the bounds of the uniform start position (defaults
      -0.6 and -0.4), read by Gymnasium's `maybe_parse_reset_bounds`.

    `state` is `(position, velocity)`: float64 after `reset`, float32 after a step, as in
    Gymnasium. A state assigned to it keeps the type of its values (a float32 array makes
    the next step float32 arithmetic, a float64 one float64).

    The physics are attributes, as in Gymnasium, used from the next step on: `power`,
    `min_action`, `max_action`, `max_speed`, `min_position`, `max_position` and
    `goal_position`. Each keeps the type it is given (a `np.float32` makes the arithmetic
    it enters float32, as in Gymnasium). The observation space keeps the bounds it was made
    with, as Gymnasium's does.

    ## Version History
    - v0: Initial version.
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 30}
    #: Gymnasium 1.4's id and spec.
    _ids = {"MountainCarContinuous-v0": {"batch": True, "max_episode_steps": 999, "reward_threshold": 90.0}}
    screen_width = fixed_size("screen_width")
    screen_height = fixed_size("screen_height")

    _params = {
        "min_action": "The smallest force (-1.0).",
        "max_action": "The largest force (1.0).",
        "min_position": "The left wall (-1.2).",
        "max_position": "The right end of the track (0.6).",
        "max_speed": "The speed limit (0.07).",
        "goal_position": "Where the flag is (0.45).",
        "power": "What a unit of force adds to the velocity (0.0015).",
    }
    _reset_bounds = (RESET_LOW, RESET_HIGH)
    _no_frame = "there is nothing to draw yet: call reset() before render()"

    def __init__(self, render_mode: str | None = None, goal_velocity=0):
        self._init_core(_core.ContinuousMountainCarCore(goal_velocity=goal_velocity), render_mode)
        self._goal_velocity = goal_velocity
        self.low_state = np.array([MIN_POSITION, -MAX_SPEED], dtype=np.float32)
        self.high_state = np.array([MAX_POSITION, MAX_SPEED], dtype=np.float32)
        self.action_space = spaces.Box(low=-1.0, high=1.0, shape=(1,), dtype=np.float32)
        self.observation_space = spaces.Box(low=self.low_state, high=self.high_state, dtype=np.float32)
        self.screen_width = 600
        self.screen_height = 400
        self.isopen = True
        self._bind_step()

    @property
    def goal_velocity(self):
        """The velocity the car must have at the flag for the episode to end."""
        return self._goal_velocity

    @goal_velocity.setter
    def goal_velocity(self, value) -> None:
        self._core.set_param("goal_velocity", value)
        self._goal_velocity = value

    @property
    def state(self):
        """``(position, velocity)``: a float64 array after reset, a float32 array after a
        step, as Gymnasium holds it (a read-only copy: assign a new state to change it).
        Absent before the first reset."""
        parts = self._core.get("state")
        if parts is None:
            raise AttributeError("'Continuous_MountainCarEnv' has no state before the first reset()")
        types = {type(v) for v in parts}
        if len(types) == 1 and types <= {np.float32, np.float64}:
            return read_only(np.array(parts, dtype=types.pop()))
        return parts

    @state.setter
    def state(self, value) -> None:
        position, velocity = value
        self._core.set("state", (position, velocity))


__all__ = ["Continuous_MountainCarEnv"]
