"""CartPole-v0/v1 with a Rust core, identical to Gymnasium's for the same seed and actions."""

from __future__ import annotations

import math

import numpy as np
from gymnasium import spaces

from fastgym import _core
from fastgym.envs._base import CoreEnv, LegacyId, fixed_size
from fastgym.envs._shared import state_field
from fastgym.envs.classic_control._typed import typed_state

#: Gymnasium's defaults, which the core starts from.
X_THRESHOLD = 2.4
THETA_THRESHOLD_RADIANS = 12 * 2 * math.pi / 360
RESET_LOW, RESET_HIGH = -0.05, 0.05


def _finite_bounds(space: spaces.Box) -> spaces.Box:
    """Gym 0.21 bounded CartPole's velocities by ``np.finfo(np.float32).max``, not ``inf``."""
    top = float(np.finfo(np.float32).max)
    low = np.where(np.isneginf(space.low), -top, space.low).astype(space.dtype)
    high = np.where(np.isposinf(space.high), top, space.high).astype(space.dtype)
    return spaces.Box(low, high, dtype=space.dtype)


class CartPoleEnv(CoreEnv):
    """
    Cart-pole: balance a pole on a cart by pushing the cart left or right.

    ## Description
    The cart-pole problem of Barto, Sutton and Anderson, ["Neuronlike Adaptive Elements That
    Can Solve Difficult Learning Control Problems"](https://ieeexplore.ieee.org/document/6313077)
    (1983). A pole is attached by an un-actuated joint to a cart that moves along a
    frictionless track. The pole starts upright; the goal is to keep it balanced by pushing
    the cart left and right. The dynamics are those of Florian, ["Correct equations for the
    dynamics of the cart-pole system"](https://coneural.org/florian/papers/05_cart_pole.pdf)
    (2007), integrated with Euler steps of 0.02 s.

    The physics runs in fastgym's Rust core, in float64 and in exactly the order of
    operations Gymnasium 1.4 uses, and the start states come from a NumPy-identical PCG64:
    a seeded episode is bit for bit the episode Gymnasium plays.

    ## Action Space
    `Discrete(2)`: the direction of the fixed force (10 N) the cart is pushed with.

    | Num | Action                 |
    |-----|------------------------|
    | 0   | Push cart to the left  |
    | 1   | Push cart to the right |

    The velocity change a push causes is not fixed: it depends on the pole's angle, since
    the pole's centre of gravity changes the energy needed to move the cart underneath it.

    ## Observation Space
    A float32 `ndarray` of shape `(4,)` (a new array each step):

    | Num | Observation           | Min                 | Max               |
    |-----|-----------------------|---------------------|-------------------|
    | 0   | Cart Position         | -4.8                | 4.8               |
    | 1   | Cart Velocity         | -Inf                | Inf               |
    | 2   | Pole Angle            | ~ -0.418 rad (-24°) | ~ 0.418 rad (24°) |
    | 3   | Pole Angular Velocity | -Inf                | Inf               |

    The bounds are twice the termination thresholds, so the terminating observation is
    still inside: the episode terminates as soon as the cart leaves `(-2.4, 2.4)` or the
    pole leaves `(-0.2095, 0.2095)` rad (±12°).

    ## Rewards
    +1 for every step taken, the terminating step included (so an episode of CartPole-v1
    earns at most 500). With `sutton_barto_reward=True`: 0 for every step and -1 for the
    terminating one.

    ## Starting State
    All four observations uniform in `(-0.05, 0.05)` (see the `low`/`high` reset options).

    ## Episode End
    1. Termination: the pole angle leaves ±12°.
    2. Termination: the cart position leaves ±2.4 (the cart's centre reaches the edge of
       the picture).
    3. Truncation: 500 steps for v1, 200 for v0 (the `TimeLimit` of `make`).

    Stepping on after termination works as in Gymnasium: the physics goes on, the reward
    is 0 (-1 with `sutton_barto_reward`), and the first such step logs Gymnasium's warning
    that `reset()` should have been called.

    ## Information
    An empty dict.

    ## Arguments
    ```python
    import fastgym
    env = fastgym.make("CartPole-v1", sutton_barto_reward=False, render_mode="rgb_array")
    obs, info = env.reset(seed=123, options={"low": -0.1, "high": 0.1})
    ```
    - `sutton_barto_reward=False`: Sutton & Barto's rewards (see Rewards).
    - `render_mode`: `"rgb_array"` (a 600x400 picture drawn by fastgym's core) or `"human"`
      (that picture in a pygame window at 50 frames per second: `pip install "fastgym[human]"`).
    - reset `options`: `low` and `high`, the bounds of the uniform start state (defaults
      -0.05 and 0.05), read by Gymnasium's `maybe_parse_reset_bounds`.

    The physical constants are attributes, as in Gymnasium, and may be changed:
    `gravity`, `masscart`, `masspole`, `total_mass`, `length` (half the pole's length),
    `polemass_length`, `force_mag`, `tau`, `kinematics_integrator` (`"euler"`, or anything
    else for semi-implicit Euler), `theta_threshold_radians` and `x_threshold`. As in
    Gymnasium, derived ones are not recomputed: setting `masspole` leaves `total_mass` and
    `polemass_length` as they were. `state` is the float64 state `(x, x_dot, theta,
    theta_dot)`. A float32 or float16 array assigned to it (an observation, say) keeps its
    dtype, and the next step computes in that precision, as Gymnasium's does under NumPy 2
    (NumPy's own float32 `np.cos`/`np.sin`, which are not the C library's, included), then
    stores float64 again; any other array is stored in float64.

    ## Version History
    - v1: `max_episode_steps` raised to 500; Gymnasium 1.0.0a2 added `sutton_barto_reward`.
    - v0: Initial version.
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 50}
    #: Gymnasium 1.4's ids and specs.
    _ids = {
        "CartPole-v0": {"batch": True, "max_episode_steps": 200, "reward_threshold": 195.0},
        "CartPole-v1": {"batch": True, "max_episode_steps": 500, "reward_threshold": 475.0},
    }
    #: Gym 0.21's CartPole-v0 kept its time limit, and finite bounds on the velocities.
    _legacy_ids = {
        "CartPole-v0": LegacyId(
            "CartPole-v0", max_episode_steps=200, reward_threshold=195.0, observation_space=_finite_bounds
        )
    }
    screen_width = fixed_size("screen_width")
    screen_height = fixed_size("screen_height")
    _params = {
        "gravity": "Gravitational acceleration, m/s² (9.8).",
        "masscart": "Mass of the cart, kg (1.0).",
        "masspole": "Mass of the pole, kg (0.1).",
        "total_mass": "masspole + masscart, as computed at construction.",
        "length": "Half the pole's length, m (0.5).",
        "polemass_length": "masspole * length, as computed at construction.",
        "force_mag": "The force of a push, N (10.0).",
        "tau": "Seconds between state updates (0.02).",
        "theta_threshold_radians": "The pole angle that terminates (12°).",
        "x_threshold": "The cart position that terminates (2.4).",
    }
    _reset_bounds = (RESET_LOW, RESET_HIGH)

    def __init__(self, sutton_barto_reward: bool = False, render_mode: str | None = None):
        self._init_core(_core.CartPoleCore(sutton_barto_reward=bool(sutton_barto_reward)), render_mode)
        self._kinematics_integrator = "euler"
        high = np.array([X_THRESHOLD * 2, np.inf, THETA_THRESHOLD_RADIANS * 2, np.inf], dtype=np.float32)
        self.action_space = spaces.Discrete(2)
        self.observation_space = spaces.Box(-high, high, dtype=np.float32)
        self.screen_width = 600
        self.screen_height = 400
        self.isopen = True
        self._bind_step()

    @property
    def _sutton_barto_reward(self) -> bool:
        return self._core.param("sutton_barto_reward")

    @property
    def kinematics_integrator(self) -> str:
        """``"euler"`` (the default), or any other string for semi-implicit Euler."""
        return self._kinematics_integrator

    @kinematics_integrator.setter
    def kinematics_integrator(self, value: str) -> None:
        self._kinematics_integrator = value
        self._core.set_param("semi_implicit", value != "euler")

    state = typed_state(
        "The state ``(x, x_dot, theta, theta_dot)`` (a read-only copy: assign a new state to change "
        "it), None before reset: float64, or the float32 or float16 array assigned until the next step.",
        ("x", "x_dot", "theta", "theta_dot"),
    )
    steps_beyond_terminated = state_field(
        "steps_beyond_terminated", "Steps taken since the episode terminated (0 on the terminating step), or None."
    )


__all__ = ["CartPoleEnv"]
