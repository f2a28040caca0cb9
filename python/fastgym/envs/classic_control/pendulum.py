"""Pendulum-v1 with a Rust core, identical to Gymnasium's for the same seed and actions."""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

from fastgym import _core
from fastgym.envs._base import CoreEnv
from fastgym.envs._shared import state_field
from fastgym.envs.classic_control._typed import typed_state
from fastgym.error import ResetNeeded

#: Gymnasium's defaults of ``max_speed`` and ``max_torque``, which the spaces are made from.
MAX_SPEED, MAX_TORQUE = 8, 2.0
#: Default half-widths of the starting angle's and velocity's uniform draws.
DEFAULT_X = np.pi
DEFAULT_Y = 1.0


class PendulumEnv(CoreEnv):
    """
    Pendulum: swing a pendulum up and keep it upright with a limited torque.

    ## Description
    The inverted pendulum swing-up problem, a classic of control theory: a pendulum hangs
    from a fixed axle, its other end free; it starts at a random angle, and torques at the
    axle must swing it up and hold it upright, its centre of gravity right above the axle.
    The torque is too weak to lift the pendulum directly from hanging down: it must be
    swung up.

    - `x-y`: cartesian coordinates of the pendulum's free end, in metres (x up, y left);
    - `theta`: the angle in radians, 0 upright;
    - `tau`: the torque in N m, positive counter-clockwise.

    The dynamics run in fastgym's Rust core, operation for operation as Gymnasium 1.4
    computes them with NumPy 2 (in float32 where a float32 action makes NumPy compute in
    float32), so a seeded episode gives Gymnasium's observations and rewards, bit for bit.

    ## Action Space
    `Box(-2.0, 2.0, (1,), float32)`: the torque on the pendulum, clipped to `[-2, 2]`.

    | Num | Action | Min  | Max |
    |-----|--------|------|-----|
    | 0   | Torque | -2.0 | 2.0 |

    Actions may be float32, float64 or integer arrays of shape `(1,)` (or sequences that
    `np.asarray` turns into one); the dtype decides the precision, as it does in Gymnasium.
    Other shapes and dtypes, and NaN or infinite values, raise `fastgym.error.InvalidAction`.

    ## Observation Space
    `Box(low, high, (3,), float32)`:

    | Num | Observation      | Min  | Max |
    |-----|------------------|------|-----|
    | 0   | x = cos(theta)   | -1.0 | 1.0 |
    | 1   | y = sin(theta)   | -1.0 | 1.0 |
    | 2   | Angular Velocity | -8.0 | 8.0 |

    The underlying state `[theta, theta_dot]` (float64) is `env.unwrapped.state` (a copy;
    set it by assignment), and the last clipped torque `env.unwrapped.last_u`. A float32 or
    float16 state assigned by hand keeps its dtype, and the steps from it compute in it as
    Gymnasium's do: with float32 actions a float32 state stays float32 for the whole
    episode and each reward is a `numpy.float32`; a float64 action makes the next state
    float64.

    ## Rewards
    `r = -(theta² + 0.1 * theta_dt² + 0.001 * torque²)`, a `numpy.float64` as in
    Gymnasium (a `numpy.float32` from a float32 state with a float32 action), where `theta` is the angle normalised to `[-pi, pi)` (0 upright). The least
    reward is `-(pi² + 0.1 * 8² + 0.001 * 2²) = -16.2736044`, the greatest 0 (upright, at
    rest, no torque).

    ## Starting State
    A random angle in `[-pi, pi]` and a random angular velocity in `[-1, 1]`, drawn as one
    `np_random.uniform(low=-high, high=high)` with `high = [pi, 1]`.

    ## Episode End
    There is no termination. The episode truncates after 200 steps (the `TimeLimit` of
    `make("Pendulum-v1")`). Stepping before `reset` raises `fastgym.error.ResetNeeded`.

    ## Information
    An empty dict, at reset and at each step.

    ## Arguments
    ```python
    import fastgym
    env = fastgym.make("Pendulum-v1", render_mode="rgb_array", g=9.81)  # default g=10.0
    env.reset(seed=123, options={"x_init": np.pi / 2, "y_init": 0.5})  # defaults pi and 1.0
    ```
    - `g=10.0`: the acceleration of gravity, in m/s², used in the dynamics.
    - `render_mode`: `"rgb_array"` (a 500x500 picture of the rod, its axle and an arrow
      for the last torque, drawn by fastgym's core) or `"human"` (that picture in a pygame
      window at 30 frames per second: `pip install "fastgym[human]"`).
    - reset `options`: `x_init` and `y_init`, the bounds of the starting angle's and
      velocity's uniform draws (symmetric: `[-x_init, x_init]`; custom bounds may start
      outside the observation space).

    As in Gymnasium, `max_speed` (8), `max_torque` (2.0), `dt` (0.05), `g`, `m` (1.0), `l`
    (1.0) and `screen_dim` (500) are attributes that can be changed on the env
    (`env.unwrapped.g = 9.81`); the spaces keep the bounds they were made with.

    ## Version History
    - v1: Simplify the math equations, no difference in behavior.
    - v0: Initial version.
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 30}
    #: Gymnasium 1.4's id and spec.
    _ids = {"Pendulum-v1": {"batch": True, "max_episode_steps": 200}}
    _no_frame = "Call reset before rendering PendulumEnv."
    _params = {
        "max_speed": "The largest angular speed, rad/s (8).",
        "max_torque": "The largest torque, N m (2.0): actions are clipped to it.",
        "dt": "Seconds between state updates (0.05).",
        "g": "The acceleration of gravity, m/s² (10.0).",
        "m": "The pendulum's mass, kg (1.0).",
        "l": "The pendulum's length, m (1.0).",
        "screen_dim": "The side of the picture, in pixels (500).",
    }
    #: The reset options ``x_init`` and ``y_init`` and their defaults.
    _reset_numbers = {"x_init": DEFAULT_X, "y_init": DEFAULT_Y}

    def __init__(self, render_mode: str | None = None, g: float = 10.0):
        self._init_core(_core.PendulumCore(g=g), render_mode)
        self.isopen = True
        high = np.array([1.0, 1.0, MAX_SPEED], dtype=np.float32)
        self.action_space = spaces.Box(low=-MAX_TORQUE, high=MAX_TORQUE, shape=(1,), dtype=np.float32)
        self.observation_space = spaces.Box(low=-high, high=high, dtype=np.float32)
        self._bind_step()

    state = typed_state(
        "``[theta, theta_dot]`` (a read-only copy: assign a new state to change it), None before the first "
        "reset: float64, or float32/float16 as assigned, kept by the steps that compute in that precision "
        "(float32 actions on a float32 state), as in Gymnasium.",
        ("theta", "theta_dot"),
    )
    last_u = state_field(
        "last_u",
        "The last clipped torque (``np.float32`` for a float32 action, else ``np.float64``); None after a "
        "reset, as in Gymnasium.",
    )

    def _get_obs(self) -> np.ndarray:
        obs = self._core.obs()
        if obs is None:
            raise ResetNeeded("Call reset before using PendulumEnv object.")
        return obs


def angle_normalize(x):
    """``((x + pi) % (2 pi)) - pi``: an angle in ``[-pi, pi)``."""
    return ((x + np.pi) % (2 * np.pi)) - np.pi


__all__ = ["PendulumEnv", "angle_normalize"]
