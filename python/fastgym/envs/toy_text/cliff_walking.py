"""CliffWalking-v1 with a Rust core, identical to Gymnasium's for the same seed and actions."""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces

from fastgym import _core
from fastgym.envs._base import fixed_size
from fastgym.envs.toy_text._model import ModelEnv, model_param

UP, RIGHT, DOWN, LEFT = 0, 1, 2, 3


class CliffWalkingEnv(ModelEnv):
    """
    Cliff walking: cross a grid world from start to goal without falling off the cliff.

    ## Description
    The agent starts at location `[3, 0]` of a 4 x 12 grid and walks to the goal at
    `[3, 11]`; reaching it ends the episode. A cliff runs along `[3, 1..10]`: stepping onto
    it sends the agent back to the start. This is Example 6.6 of Sutton & Barto,
    *Reinforcement Learning: An Introduction* (2nd ed., 2018).

    The grid can be slippery (`is_slippery=True`, `CliffWalkingSlippery-v1`): a move then
    goes the intended way or to either side of it, a third each.

    The grid runs in fastgym's Rust core, which holds Gymnasium's transition model `P` and
    draws each step from it with Gymnasium's `categorical_sample` on a NumPy-identical
    PCG64, so a seeded episode is the episode Gymnasium 1.4 plays.

    ## Action Space
    `Discrete(4)`:

    | Num | Action     |
    |-----|------------|
    | 0   | Move up    |
    | 1   | Move right |
    | 2   | Move down  |
    | 3   | Move left  |

    ## Observation Space
    `Discrete(48)`, returned as a Python int: the agent's tile as
    `current_row * 12 + current_col` (rows and columns from 0). The agent is never on the
    cliff, and the episode ends on the goal, so the states it is seen in are the 36 of the
    top three rows and the start, `3 * 12 + 0 = 36`.

    | Observation | Meaning            | Min | Max |
    |-------------|--------------------|-----|-----|
    | state       | row * 12 + column  | 0   | 47  |

    ## Starting State
    State 36 (location `[3, 0]`).

    ## Rewards
    -1 a step, or -100 for a step onto the cliff (ints, as in Gymnasium).

    ## Episode End
    - Termination: the agent reaches the goal, state 47 (location `[3, 11]`).
    - Truncation: none (Gymnasium registers no time limit).
    Stepping on after termination works as in Gymnasium: the goal is a tile like any other.

    ## Information
    `reset` and `step` return `{"prob": p}`, the probability of the transition taken: 1
    at reset, 1.0 on a step (1/3 when slippery).

    ## Arguments
    ```python
    import fastgym
    fastgym.make("CliffWalking-v1", is_slippery=False, render_mode=None)
    ```
    - `is_slippery=False`: moves go to either side of the intended way, a third each, as
      `CliffWalkingSlippery-v1` is registered.
    - `render_mode`: `"ansi"` (the grid as text, as Gymnasium prints it: `x` the agent,
      `C` the cliff, `T` the goal), `"rgb_array"` (a 768 x 256 picture drawn by fastgym's
      core) or `"human"` (that picture in a pygame window).

    `env.unwrapped.P` is Gymnasium's transition model:
    `P[s][a] = [(prob, next_state, reward, terminated), ...]` with next states as
    `numpy.int64`, as Gymnasium's. It is a copy: changing it does not change the grid.
    `env.unwrapped.s` is the agent's state, and may be set.

    ## Version History
    - v1: Gymnasium's CliffWalking-v1 (adds the slippery version).
    - v0: Initial version release.
    """

    metadata = {"render_modes": ["human", "rgb_array", "ansi"], "render_fps": 4}
    #: Gymnasium 1.4's ids and specs.
    _ids = {
        "CliffWalking-v1": {"batch": True},
        "CliffWalkingSlippery-v1": {"batch": True, "kwargs": {"is_slippery": True}},
    }
    _screen_attr = "window_surface"
    _sprite_attrs = ("agent_img", "start_img", "goal_img", "goal_flag_img", "cliff_imgs", "ground_img")
    window_size = fixed_size("window_size")
    cell_size = fixed_size("cell_size")
    is_slippery = model_param("is_slippery", "Whether moves slip (setting it rebuilds ``P``).")
    _s_always_numpy = True

    def __init__(self, render_mode: str | None = None, is_slippery: bool = False):
        self._init_core(_core.CliffWalkingCore(is_slippery=bool(is_slippery)), render_mode)
        self.shape = (4, 12)
        self.start_state_index = np.int64(36)
        self.nS = np.int64(48)
        self.nA = 4
        self._cliff = np.zeros(self.shape, dtype=bool)
        self._cliff[3, 1:-1] = True
        self.observation_space = spaces.Discrete(self.nS)
        self.action_space = spaces.Discrete(self.nA)
        self.cell_size = (64, 64)
        self.window_size = (self.shape[1] * self.cell_size[1], self.shape[0] * self.cell_size[0])
        self._bind_step()

    def _model_entry(self, prob: Any, next_state: int, reward: Any, terminated: bool) -> tuple:
        return (prob, np.int64(next_state), reward, terminated)  # Gymnasium's next states are NumPy ints

    def _initial_state_distribution(self) -> np.ndarray:
        isd = np.zeros(48)
        isd[36] = 1.0
        return isd


__all__ = ["CliffWalkingEnv", "UP", "RIGHT", "DOWN", "LEFT"]
