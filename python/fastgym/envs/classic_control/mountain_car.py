"""MountainCar-v0 with a Rust core, identical to Gymnasium's for the same seed and actions."""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

from fastgym import _core
from fastgym.envs._base import CoreEnv, LegacyId, fixed_size
from fastgym.envs.classic_control._typed import typed_state

#: The valley and the car, as Gymnasium 1.4 sets them.
MIN_POSITION = -1.2
MAX_POSITION = 0.6
MAX_SPEED = 0.07
RESET_LOW, RESET_HIGH = -0.6, -0.4


class MountainCarEnv(CoreEnv):
    """
    Mountain car: drive an underpowered car up a hill by rocking it back and forth.

    ## Description
    A car starts at the bottom of a sinusoidal valley; the only actions are accelerations
    left or right, and the engine is too weak to climb the right hill directly. The goal is
    to reach the flag on top of the right hill as fast as possible, which takes building up
    momentum by driving up the left hill first. This MDP first appeared in Andrew Moore's
    PhD thesis, [Efficient Memory-based Learning for Robot Control](https://www.cl.cam.ac.uk/techreports/UCAM-CL-TR-209.pdf)
    (1990). This is the version with discrete actions; `MountainCarContinuous-v0` has a
    continuous force.

    The physics runs in fastgym's Rust core in float64, in Gymnasium 1.4's order of
    operations, and the start comes from a NumPy-identical PCG64: a seeded episode is bit
    for bit the episode Gymnasium plays.

    ## Action Space
    `Discrete(3)`:

    | Num | Action                  |
    |-----|-------------------------|
    | 0   | Accelerate to the left  |
    | 1   | Don't accelerate        |
    | 2   | Accelerate to the right |

    ## Transition Dynamics
    *velocity<sub>t+1</sub> = velocity<sub>t</sub> + (action - 1) * force - cos(3 * position<sub>t</sub>) * gravity*

    *position<sub>t+1</sub> = position<sub>t</sub> + velocity<sub>t+1</sub>*

    with force = 0.001 and gravity = 0.0025. The velocity is clipped to `[-0.07, 0.07]` and
    the position to `[-1.2, 0.6]`; hitting the left wall is inelastic (the velocity becomes
    0). As in Gymnasium, `action - 1` is computed in the action's own type: a NumPy unsigned
    zero (`np.uint8(0)`) wraps round to a large push to the right, with NumPy's overflow
    warning.

    ## Observation Space
    A float32 `ndarray` of shape `(2,)` (a new array each step):

    | Num | Observation                          | Min   | Max  | Unit         |
    |-----|--------------------------------------|-------|------|--------------|
    | 0   | position of the car along the x-axis | -1.2  | 0.6  | position (m) |
    | 1   | velocity of the car                  | -0.07 | 0.07 | velocity (v) |

    ## Rewards
    -1 for every step: the agent is penalised until it reaches the flag.

    ## Starting State
    Position uniform in `[-0.6, -0.4)` (see the `low`/`high` reset options), velocity 0.

    ## Episode End
    1. Termination: the position reaches 0.5 (the flag) with a velocity of at least
       `goal_velocity`.
    2. Truncation: 200 steps (the `TimeLimit` of `make`).

    ## Information
    An empty dict.

    ## Arguments
    ```python
    import fastgym
    env = fastgym.make("MountainCar-v0", render_mode="rgb_array", goal_velocity=0.05)
    obs, info = env.reset(seed=123, options={"low": -0.7, "high": -0.5})
    ```
    - `goal_velocity=0`: the velocity the car must have at the flag for the episode to end.
    - `render_mode`: `"rgb_array"` (a 600x400 picture drawn by fastgym's core) or `"human"`
      (that picture in a pygame window at 30 frames per second).
    - reset `options`: `low` and `high`, the bounds of the uniform start position (defaults
      -0.6 and -0.4), read by Gymnasium's `maybe_parse_reset_bounds`. Bounds beyond
      ±5.99e307 raise `ValueError`: from a start that far out `cos(3 * position)` is
      undefined, and Gymnasium's first step raises instead (`math domain error`).

    `state` is `(position, velocity)` in float64 (an array after `reset`, a tuple after a
    step, as in Gymnasium). A float32 or float16 state assigned to it keeps its dtype, and
    the next steps compute as Gymnasium's do under NumPy 2: with Python int actions the
    velocity update stays float32 (the Python numbers are weak) and so does the state; a
    NumPy integer action (`np.int64(2)`) makes the update, and the state, float64.

    The physics are attributes, as in Gymnasium, used from the next step on: `force`,
    `gravity`, `max_speed`, `min_position`, `max_position` and `goal_position` (stored as
    Python floats). The observation space keeps the bounds it was made with, as Gymnasium's
    does, and the picture keeps the default track.

    ## Version History
    - v0: Initial version.
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 30}
    #: Gymnasium 1.4's id and spec.
    _ids = {"MountainCar-v0": {"batch": True, "max_episode_steps": 200, "reward_threshold": -110.0}}
    #: Gym 0.21's MountainCar-v0, with its time limit.
    _legacy_ids = {"MountainCar-v0": LegacyId("MountainCar-v0", max_episode_steps=200, reward_threshold=-110.0)}
    screen_width = fixed_size("screen_width")
    screen_height = fixed_size("screen_height")
    _params = {
        "min_position": "The left wall (-1.2).",
        "max_position": "The right end of the track (0.6).",
        "max_speed": "The speed limit (0.07).",
        "goal_position": "Where the flag is (0.5).",
        "force": "What one unit of push adds to the velocity (0.001).",
        "gravity": "Gravity's pull along the slope, per unit of slope (0.0025).",
    }
    _reset_bounds = (RESET_LOW, RESET_HIGH)
    _no_frame = "there is nothing to draw yet: call reset() before render()"

    def __init__(self, render_mode: str | None = None, goal_velocity=0):
        self._init_core(_core.MountainCarCore(goal_velocity=float(goal_velocity)), render_mode)
        self._goal_velocity = goal_velocity
        self.low = np.array([MIN_POSITION, -MAX_SPEED], dtype=np.float32)
        self.high = np.array([MAX_POSITION, MAX_SPEED], dtype=np.float32)
        self.action_space = spaces.Discrete(3)
        self.observation_space = spaces.Box(self.low, self.high, dtype=np.float32)
        self.screen_width = 600
        self.screen_height = 400
        self.isopen = True
        self._bind_step()

    @property
    def goal_velocity(self):
        """The velocity the car must have at the flag for the episode to end (as given)."""
        return self._goal_velocity

    @goal_velocity.setter
    def goal_velocity(self, value) -> None:
        self._core.set_param("goal_velocity", float(value))
        self._goal_velocity = value

    state = typed_state(
        "``(position, velocity)``: a float64 array after reset, a tuple of NumPy float64 after a step (the "
        "velocity the int 0 at the left wall), as Gymnasium holds it (a read-only copy: assign a new state to "
        "change it). A float32 or float16 array assigned keeps its dtype, and the steps from it the types "
        "NumPy 2 gives them. Absent before the first reset.",
        ("position", "velocity"),
        typed_values=True,
        absent="'MountainCarEnv' has no state before the first reset()",
    )

    def get_keys_to_action(self):
        """Left and right arrow keys (pygame key codes 276 and 275), as in Gymnasium."""
        return {(): 1, (276,): 0, (275,): 2, (275, 276): 1}


__all__ = ["MountainCarEnv"]
