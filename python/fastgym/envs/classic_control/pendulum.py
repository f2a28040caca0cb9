"""Pendulum-v1 with a Rust core, identical to Gymnasium's for the same seed and actions."""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces
from gymnasium.envs.classic_control.utils import verify_number_and_cast

from fastgym import _core
from fastgym.envs._base import TunableEnv, read_only
from fastgym.error import ResetNeeded

#: Default half-widths of the starting angle's and velocity's uniform draws.
DEFAULT_X = np.pi
DEFAULT_Y = 1.0


class PendulumEnv(TunableEnv):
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
    set it by assignment), and the last clipped torque `env.unwrapped.last_u`.

    ## Rewards
    `r = -(theta² + 0.1 * theta_dt² + 0.001 * torque²)`, a `numpy.float64` as in
    Gymnasium, where `theta` is the angle normalised to `[-pi, pi)` (0 upright). The least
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

    #: The attributes the core's dynamics depend on.
    _PARAMS = frozenset({"max_speed", "max_torque", "dt", "g", "m", "l"})

    def __init__(self, render_mode: str | None = None, g: float = 10.0):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode={render_mode!r} is not one of {self.metadata['render_modes']} or None")
        self.max_speed = 8
        self.max_torque = 2.0
        self.dt = 0.05
        self.g = g
        self.m = 1.0
        self.l = 1.0
        self.render_mode = render_mode
        self.screen_dim = 500
        self.isopen = True
        high = np.array([1.0, 1.0, self.max_speed], dtype=np.float32)
        self.action_space = spaces.Box(low=-self.max_torque, high=self.max_torque, shape=(1,), dtype=np.float32)
        self.observation_space = spaces.Box(low=-high, high=high, dtype=np.float32)
        self._core = _core.PendulumCore()
        self._push_params()
        self._bind_step()

    # -- the dynamics' attributes --------------------------------------------------------
    def _push_params(self) -> None:
        self._core.set_params(**{name: self._float(name) for name in self._PARAMS})

    # -- the episode ---------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Starts an episode; ``seed`` seeds ``np_random`` first as Gymnasium does, and
        ``options`` may give ``x_init`` and ``y_init``, the bounds of the starting draw."""
        self._seed(seed)
        if options is None:
            x, y = DEFAULT_X, DEFAULT_Y
        else:
            x = verify_number_and_cast(options.get("x_init", DEFAULT_X))
            y = verify_number_and_cast(options.get("y_init", DEFAULT_Y))
        obs = self._core.reset(x, y)
        if self.render_mode == "human":
            self.render()
        return obs, {}

    @property
    def state(self) -> np.ndarray | None:
        """``[theta, theta_dot]`` as a float64 array (a read-only copy: assign a new state to
        change it), None before the first reset."""
        got = self._core.get_state()
        return None if got is None else read_only(np.array(got, dtype=np.float64))

    @state.setter
    def state(self, value: Any) -> None:
        if value is None:
            self._core.set_state(None)
            return
        array = np.asarray(value)
        if array.shape != (2,) or array.dtype.kind not in "fiu":
            raise ValueError(f"state={value!r}: expected 2 numbers [theta, theta_dot]")
        th, thdot = (float(v) for v in array.astype(np.float64))
        self._core.set_state((th, thdot))

    @property
    def last_u(self) -> np.floating | None:
        """The last clipped torque (``np.float32`` for a float32 action, else
        ``np.float64``); None after a reset, as in Gymnasium."""
        return self._core.last_u()

    @last_u.setter
    def last_u(self, value: Any) -> None:
        if value is None:
            self._core.set_last_u(None)
            return
        self._core.set_last_u(float(value), isinstance(value, np.float32))

    def _get_obs(self) -> np.ndarray:
        obs = self._core.obs()
        if obs is None:
            raise ResetNeeded("Call reset before using PendulumEnv object.")
        return obs

    # -- the picture ---------------------------------------------------------------------
    def _frame(self):
        frame = self._core.render(int(self.screen_dim))
        if frame is None:
            raise ResetNeeded("Call reset before rendering PendulumEnv.")
        return frame

    def close(self) -> None:
        if self._window is not None:
            self.isopen = False
        super().close()


def angle_normalize(x):
    """``((x + pi) % (2 pi)) - pi``: an angle in ``[-pi, pi)``."""
    return ((x + np.pi) % (2 * np.pi)) - np.pi


__all__ = ["PendulumEnv", "angle_normalize"]
