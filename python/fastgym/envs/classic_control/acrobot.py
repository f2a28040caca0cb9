"""Acrobot-v1 with a Rust core, identical to Gymnasium's for the same seed and actions."""

from __future__ import annotations

import numpy as np
from gymnasium import spaces
from numpy import pi

from fastgym import _core
from fastgym.envs._base import CoreEnv
from fastgym.envs.classic_control._typed import typed_state
from fastgym.error import ResetNeeded


class AcrobotEnv(CoreEnv):
    """
    Acrobot: swing the free end of a two-link chain above a line by torquing its middle joint.

    ## Description
    Two links are joined end to end; the top of the first hangs from a fixed pivot, and the
    joint between them is actuated. Starting from hanging (almost) straight down, apply
    torques at that joint to swing the free end of the second link above the target height,
    one link length above the pivot. The system is from Sutton, *Generalization in
    Reinforcement Learning: Successful Examples Using Sparse Coarse Coding* (NeurIPS 1995),
    and Sutton & Barto, *Reinforcement Learning: An Introduction* (2nd ed., 2018).

    The dynamics run in fastgym's Rust core, operation for operation as Gymnasium 1.4
    computes them with NumPy (fourth-order Runge-Kutta over `dt = 0.2` s), so a seeded
    episode gives the observations, rewards and flags Gymnasium's gives, bit for bit.

    ## Action Space
    `Discrete(3)`: the torque on the joint between the links.

    | Num | Action                                | Unit         |
    |-----|---------------------------------------|--------------|
    | 0   | apply -1 torque to the actuated joint | torque (N m) |
    | 1   | apply 0 torque to the actuated joint  | torque (N m) |
    | 2   | apply 1 torque to the actuated joint  | torque (N m) |

    ## Observation Space
    `Box(low, high, (6,), float32)`:

    | Num | Observation                  | Min                 | Max               |
    |-----|------------------------------|---------------------|-------------------|
    | 0   | Cosine of `theta1`           | -1                  | 1                 |
    | 1   | Sine of `theta1`             | -1                  | 1                 |
    | 2   | Cosine of `theta2`           | -1                  | 1                 |
    | 3   | Sine of `theta2`             | -1                  | 1                 |
    | 4   | Angular velocity of `theta1` | ~ -12.567 (-4 * pi) | ~ 12.567 (4 * pi) |
    | 5   | Angular velocity of `theta2` | ~ -28.274 (-9 * pi) | ~ 28.274 (9 * pi) |

    `theta1` is the angle of the first link, 0 pointing straight down; `theta2` is the angle
    of the second link *relative to the first* (0: the links in line). Both are wrapped to
    `[-pi, pi]`; the velocities are bounded at `±4 pi` and `±9 pi` rad/s. `[1, 0, 1, 0, 0,
    0]` is hanging straight down at rest. The underlying state `[theta1, theta2, dtheta1,
    dtheta2]` is `env.unwrapped.state` (a float32 array straight after `reset`, float64
    after a step, as in Gymnasium; here it is a copy, set it by assignment).

    ## Rewards
    -1 for every step that does not reach the target, 0 for the one that does (a Python
    float). The reward threshold is -100.

    ## Starting State
    Each of `theta1`, `theta2` and the two angular velocities uniform in `[-0.1, 0.1]`
    (hanging down, slightly perturbed), drawn as one `np_random.uniform(low, high, size=4)`
    and cast to float32.

    ## Episode End
    1. Termination: the free end is above the target, `-cos(theta1) - cos(theta2 + theta1)
       > 1.0`.
    2. Truncation: 500 steps (the `TimeLimit` of `make("Acrobot-v1")`).

    Stepping after termination goes on (as in Gymnasium). Stepping before `reset` raises
    `fastgym.error.ResetNeeded`. As in Gymnasium, which indexes `AVAIL_TORQUE` with the
    action, -1, -2 and -3 are taken too (the torques of actions 2, 1 and 0); any other
    action outside `Discrete(3)` raises `fastgym.error.InvalidAction`.

    ## Information
    An empty dict, at reset and at each step.

    ## Arguments
    ```python
    import fastgym
    env = fastgym.make("Acrobot-v1", render_mode="rgb_array")
    env.reset(seed=123, options={"low": -0.2, "high": 0.2})  # default low=-0.1, high=0.1
    ```
    - `render_mode`: `"rgb_array"` (a 500x500 picture of the links, their joints and the
      target line, drawn by fastgym's core) or `"human"` (that picture in a pygame window at
      15 frames per second: `pip install "fastgym[human]"`).
    - reset `options`: `low` and `high`, the bounds of the starting state's uniform draw
      (`low <= high`; custom bounds may start outside the observation space).

    As in Gymnasium, the dynamics are class attributes that can be changed on the env
    (`env.unwrapped.dt = 0.05`) or on the class (seen from the next `reset`):
    - `book_or_nips = "book"`: `"nips"` uses the equations of the NeurIPS paper, which lack
      a term of the book's (Sutton confirmed the paper's results used the book's).
    - `dt = 0.2`: the integration time step, in seconds.
    - `torque_noise_max = 0.0`: if positive, each step adds a torque drawn uniformly from
      `[-torque_noise_max, torque_noise_max]` (one `np_random.uniform` per step).
    - `AVAIL_TORQUE = [-1.0, 0.0, +1]`: the torque of each action.
    - `LINK_LENGTH_1`, `LINK_LENGTH_2`, `LINK_MASS_1`, `LINK_MASS_2`, `LINK_COM_POS_1`,
      `LINK_COM_POS_2`, `LINK_MOI` (1, 1, 1, 1, 0.5, 0.5, 1), `MAX_VEL_1 = 4 pi`,
      `MAX_VEL_2 = 9 pi`, and `SCREEN_DIM = 500` for the picture (1 to 8192, checked when
      a frame is drawn).

    An infinite `torque_noise_max` is refused when it is set (or, set on the class, at the
    next reset) with a `ValueError`: Gymnasium's steps would raise NumPy's `OverflowError`.

    ## Version History
    - v1: Maximum number of steps increased from 200 to 500. The observation gives the
      sine and cosine of each angle instead of the angles (`[-pi, pi]`) of v0.
    - v0: Initial version.
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 15}
    #: Gymnasium 1.4's id and spec.
    _ids = {"Acrobot-v1": {"batch": True, "reward_threshold": -100.0, "max_episode_steps": 500}}

    dt = 0.2  #: integration time step [s]

    LINK_LENGTH_1 = 1.0  #: [m]
    LINK_LENGTH_2 = 1.0  #: [m]
    LINK_MASS_1 = 1.0  #: [kg] mass of link 1
    LINK_MASS_2 = 1.0  #: [kg] mass of link 2
    LINK_COM_POS_1 = 0.5  #: [m] position of the centre of mass of link 1
    LINK_COM_POS_2 = 0.5  #: [m] position of the centre of mass of link 2
    LINK_MOI = 1.0  #: moment of inertia of each link

    MAX_VEL_1 = 4 * pi
    MAX_VEL_2 = 9 * pi

    AVAIL_TORQUE = [-1.0, 0.0, +1]

    torque_noise_max = 0.0

    SCREEN_DIM = 500

    #: use the dynamics equations of the NeurIPS paper ("nips") or of the book ("book")
    book_or_nips = "book"
    action_arrow = None
    domain_fig = None
    actions_num = 3

    #: The dynamics: class attributes, as in Gymnasium (set on the class or on the env), whose
    #: values the core is given (see ``CoreEnv.__init_subclass__``).
    _params = {
        "dt": "integration time step [s]",
        "LINK_LENGTH_1": "length of link 1 [m]",
        "LINK_LENGTH_2": "length of link 2 [m]",
        "LINK_MASS_1": "mass of link 1 [kg]",
        "LINK_MASS_2": "mass of link 2 [kg]",
        "LINK_COM_POS_1": "position of the centre of mass of link 1 [m]",
        "LINK_COM_POS_2": "position of the centre of mass of link 2 [m]",
        "LINK_MOI": "moment of inertia of each link",
        "MAX_VEL_1": "bound on the angular velocity of link 1",
        "MAX_VEL_2": "bound on the angular velocity of link 2",
        "torque_noise_max": "bound of the uniform noise added to each torque",
        "AVAIL_TORQUE": "the torque of each action",
        "book_or_nips": '"book" or "nips": whose equations of motion',
    }
    _reset_bounds = (-0.1, 0.1)

    def __init__(self, render_mode: str | None = None):
        self._init_core(_core.AcrobotCore(), render_mode)
        self.isopen = True
        high = np.array([1.0, 1.0, 1.0, 1.0, self.MAX_VEL_1, self.MAX_VEL_2], dtype=np.float32)
        self.observation_space = spaces.Box(low=-high, high=high, dtype=np.float32)
        self.action_space = spaces.Discrete(3)
        self._bind_step()

    state = typed_state(
        "``[theta1, theta2, dtheta1, dtheta2]`` (a read-only copy: assign a new state to change it): "
        "float32 straight after ``reset``, float64 after a step, None before the first reset. A float32 or "
        "float16 array assigned keeps its dtype until the next step (which, as Gymnasium's ``np.append`` "
        "of the torque, computes in float64).",
        ("theta1", "theta2", "dtheta1", "dtheta2"),
    )

    def _get_ob(self) -> np.ndarray:
        obs = self._core.obs()
        if obs is None:
            raise ResetNeeded("Call reset before using AcrobotEnv object.")
        return obs

    def _terminal(self) -> bool:
        """Whether the free end is above the target line, as Gymnasium's ``_terminal``
        computes it in the state's own precision."""
        s = self.state
        if s is None:
            raise ResetNeeded("Call reset before using AcrobotEnv object.")
        return bool(-np.cos(s[0]) - np.cos(s[1] + s[0]) > 1.0)

    # -- the picture ---------------------------------------------------------------------
    def _frame(self):
        self._core.set_param("SCREEN_DIM", int(self.SCREEN_DIM))
        return self._core.render()


__all__ = ["AcrobotEnv"]
