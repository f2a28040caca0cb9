"""Taxi-v4 with a Rust core, identical to Gymnasium's for the same seed and actions."""

from __future__ import annotations

import numbers
from typing import Any

import numpy as np
from gymnasium import spaces

from fastgym import _core
from fastgym.envs._base import fixed_size
from fastgym.envs._shared import check_render_mode, state_field
from fastgym.envs.toy_text._model import ModelEnv, model_param
from fastgym.error import ResetNeeded

MAP = [
    "+---------+",
    "|R: | : :G|",
    "| : | : : |",
    "| : : : : |",
    "| | : | : |",
    "|Y| : |B: |",
    "+---------+",
]
#: The actions.
SOUTH, NORTH, EAST, WEST, PICKUP, DROPOFF = range(6)
#: The picture's size, ``(width, height)``: Gymnasium's ``WINDOW_SIZE``.
WINDOW_SIZE = (536, 456)
#: The size of one square of the grid in the picture, ``(width, height)``.
CELL_SIZE = (88, 56)
#: Where the grid's top-left square is drawn in the picture, ``(x, y)``: Gymnasium's ``GRID_ORIGIN``.
GRID_ORIGIN = (48, 128)


def _flag(value: Any, name: str) -> bool:
    if isinstance(value, (bool, np.bool_)) or (isinstance(value, numbers.Integral) and value in (0, 1)):
        return bool(value)
    raise TypeError(f"{name} must be True or False, got {value!r}")


def _probability(value: Any, name: str) -> float:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} must be a number in [0, 1], got {value!r}")
    return float(value)


def _state_field(name: str, before_reset: Any, doc: str) -> property:
    """The core's state field ``name``, ``before_reset`` until the first reset (as Gymnasium's
    constructor sets it)."""
    field = state_field(name, doc)

    def get(self: Any) -> Any:
        value = field.__get__(self)
        return before_reset if value is None else value

    return property(get, field.fset, doc=doc)


class TaxiEnv(ModelEnv):
    """
    The Taxi Problem: navigate a 5x5 grid to the passenger, pick them up, drive them to
    their destination and drop them off.

    ## Description
    There are four designated pick-up and drop-off locations in the grid world, Red, Green,
    Yellow and Blue. The taxi starts on a random square and the passenger at one of the
    four locations, wanting to go to one of the other three. Once the passenger is dropped
    off at their destination the episode ends. Walls (`|` on the map) block moves east or
    west; moves north and south are only stopped by the edge of the grid.

    Map:

        +---------+
        |R: | : :G|
        | : | : : |
        | : : : : |
        | | : | : |
        |Y| : |B: |
        +---------+

    From Dietterich, ["Hierarchical Reinforcement Learning with the MAXQ Value Function
    Decomposition"](https://doi.org/10.1613/jair.639), JAIR 13 (2000).

    The dynamics run in fastgym's Rust core, which holds Gymnasium 1.4's transition model
    `P` and draws from a NumPy-identical PCG64 in Gymnasium's order: a seeded episode is bit
    for bit the episode Gymnasium plays, `info` included.

    ## Action Space
    `Discrete(6)`:

    | Num | Action                   |
    |-----|--------------------------|
    | 0   | Move south (down)        |
    | 1   | Move north (up)          |
    | 2   | Move east (right)        |
    | 3   | Move west (left)         |
    | 4   | Pick the passenger up    |
    | 5   | Drop the passenger off   |

    ## Observation Space
    `Discrete(500)`, an `int` encoding `((taxi_row * 5 + taxi_col) * 5 + passenger) * 4 +
    destination` (see `encode` and `decode`):

    | Part          | Meaning                                               | Min | Max |
    |---------------|-------------------------------------------------------|-----|-----|
    | `taxi_row`    | the taxi's row, top first                             | 0   | 4   |
    | `taxi_col`    | the taxi's column, left first                         | 0   | 4   |
    | `passenger`   | 0 Red, 1 Green, 2 Yellow, 3 Blue, 4 in the taxi       | 0   | 4   |
    | `destination` | 0 Red, 1 Green, 2 Yellow, 3 Blue                      | 0   | 3   |

    404 states can be reached in an episode: those where the passenger is not at their
    destination, and the four just after a delivery.

    ## Rewards
    - -1 per step, unless another reward is triggered;
    - +20 for delivering the passenger;
    - -10 for a pickup or drop-off where there is none to make.

    A move into a wall costs the step's -1 and changes nothing; `info["action_mask"]` tells
    which actions change the state.

    ## Starting State
    Uniform over the 300 states where the passenger waits at a pad for one of the three
    other pads, with the taxi on any of the 25 squares.

    ## Episode End
    1. Termination: the passenger is dropped off at their destination.
    2. Truncation: after 200 steps (the `TimeLimit` of `make`).

    As in Gymnasium, the env itself may be stepped on after termination: `P` says what
    happens.

    ## Information
    `reset` and `step` return `{"prob": p, "action_mask": mask}`: `p` the probability of the
    transition taken (1.0 after a reset), `mask` an `int8` array of 6 that is 1 for the
    actions that change the state (sample with `env.action_space.sample(mask)`).

    ## Arguments
    ```python
    import fastgym
    fastgym.make("Taxi-v4", is_rainy=False, fickle_passenger=False, render_mode=None)
    ```
    - `is_rainy=False`: moves go the intended way with probability `rainy_probability`, and
      each way to the side with `(1 - rainy_probability) / 2` (a move into a wall or the
      edge stays put, with no drift). Pickup and drop-off stay deterministic.
    - `rainy_probability=0.8`: see `is_rainy` (taken as a float in [0, 1]).
    - `fickle_passenger=False`: with probability `fickle_probability` (drawn at reset) the
      passenger changes destination, to one of the other three, on the first move the taxi
      makes with them aboard; only once an episode. This is not part of `P`.
    - `fickle_probability=0.3`: see `fickle_passenger`.
    - `render_mode`: `"ansi"` (Gymnasium's coloured text map, the same string), `"rgb_array"`
      (a 536x456 picture, drawn by fastgym's core in Gymnasium's layout) or `"human"` (that
      picture in a pygame window: `pip install "fastgym[human]"`).

    `env.unwrapped.P` is Gymnasium's transition model `P[s][a] = [(prob, next_state, reward,
    terminated), ...]`, entry for entry; it is a copy, so changing it does not change the
    env. `s`, `lastaction` and `fickle_step` are the episode's state, as in Gymnasium, and
    may be set. `fastgym.dp.optimal(env)` solves the model exactly.

    ## Version History
    - v4: Gymnasium 1.3's fixes to `is_rainy` and `fickle_passenger`, with
      `rainy_probability` and `fickle_probability`. This is the only Taxi Gymnasium 1.4
      registers: like `gymnasium.make`, `fastgym.make("Taxi-v3")` is refused.
    - v3: map correction, action masks in `info` (Gymnasium 0.25), `is_rainy` and
      `fickle_passenger` (Gymnasium 1.2, since fixed in v4).
    """

    metadata = {"render_modes": ["human", "ansi", "rgb_array"], "render_fps": 4}
    #: Gymnasium 1.4 registers only Taxi-v4 (its Taxi-v3 is deprecated).
    _ids = {"Taxi-v4": {"batch": True, "reward_threshold": 8, "max_episode_steps": 200}}
    _renamed = {"Taxi-v3": "Taxi-v4"}
    _screen_attr = "window"
    _sprite_attrs = ("taxi_imgs", "taxi_full_imgs", "passenger_img", "destination_img", "house_img", "background_img")
    cell_size = fixed_size("cell_size")
    _state_name = "Taxi state"
    is_rainy = model_param("is_rainy", "Whether moves may drift sideways (setting it rebuilds ``P``).")
    fickle_passenger = model_param(
        "fickle_passenger", "Whether the passenger may change destination once (setting it rebuilds ``P``)."
    )
    rainy_probability = model_param(
        "rainy_probability", "How often a rainy move goes the intended way (setting it rebuilds ``P``)."
    )
    fickle_probability = model_param("fickle_probability", "How often a fickle passenger changes their mind.")
    fickle_step = _state_field(
        "fickle_step", False, "Whether the passenger will change destination on the next move with them aboard."
    )
    taxi_orientation = _state_field(
        "taxi_orientation", 0, "Which way the taxi is drawn facing (0 south, 1 north, 2 east, 3 west)."
    )

    def __init__(
        self,
        render_mode: str | None = None,
        is_rainy: bool = False,
        fickle_passenger: bool = False,
        rainy_probability: float = 0.8,
        fickle_probability: float = 0.3,
    ):
        check_render_mode(self, render_mode)
        core = _core.TaxiCore(
            is_rainy=_flag(is_rainy, "is_rainy"),
            fickle_passenger=_flag(fickle_passenger, "fickle_passenger"),
            rainy_probability=_probability(rainy_probability, "rainy_probability"),
            fickle_probability=_probability(fickle_probability, "fickle_probability"),
        )
        self._init_core(core, render_mode)
        self._rainy_lateral_probability = (1.0 - self.rainy_probability) / 2.0
        self.desc = np.asarray(MAP, dtype="c")
        self.locs = [(0, 0), (0, 4), (4, 0), (4, 3)]
        self.locs_colors = [(255, 0, 0), (0, 255, 0), (255, 255, 0), (0, 0, 255)]
        self.max_row = self.max_col = 4
        self.action_space = spaces.Discrete(6)
        self.observation_space = spaces.Discrete(500)
        self.cell_size = CELL_SIZE
        self._bind_step()

    @property
    def s(self) -> int:
        """The current state number (it may be set once an episode has begun)."""
        return ModelEnv.s.fget(self)  # type: ignore[attr-defined]  # ModelEnv.s is a property

    @s.setter
    def s(self, value: int) -> None:
        if self._core.get("s") is None:
            raise ResetNeeded("cannot set the state before reset()")
        ModelEnv.s.fset(self, value)  # type: ignore[attr-defined]  # ModelEnv.s is a property

    def _initial_state_distribution(self) -> np.ndarray:
        isd = np.zeros(500)
        for s in range(500):
            _, _, pass_loc, dest_idx = self.decode(s)
            if pass_loc < 4 and pass_loc != dest_idx:
                isd[s] += 1
        return isd / isd.sum()

    def get_surf_loc(self, map_loc: tuple[int, int]) -> tuple[int, int]:
        """The picture's ``(x, y)`` of the top-left corner of square ``(row, col)``, as Gymnasium's."""
        return (GRID_ORIGIN[0] + map_loc[1] * self.cell_size[0], GRID_ORIGIN[1] + map_loc[0] * self.cell_size[1])

    def encode(self, taxi_row, taxi_col, pass_loc, dest_idx):
        """The state number of ``(taxi_row, taxi_col, pass_loc, dest_idx)``."""
        return ((taxi_row * 5 + taxi_col) * 5 + pass_loc) * 4 + dest_idx

    def decode(self, i) -> tuple[int, int, int, int]:
        """``(taxi_row, taxi_col, pass_loc, dest_idx)`` of state number ``i``."""
        state = i
        dest_idx = i % 4
        i = i // 4
        pass_loc = i % 5
        i = i // 5
        taxi_col = i % 5
        taxi_row = i // 5
        if not 0 <= taxi_row < 5:
            raise ValueError(f"{state!r} is not a Taxi state: expected 0 to 499")
        return taxi_row, taxi_col, pass_loc, dest_idx

    def action_mask(self, state: int) -> np.ndarray:
        """An ``int8`` array of 6: 1 for each action that changes ``state``."""
        taxi_row, taxi_col, pass_loc, dest_idx = self.decode(state)
        mask = np.zeros(6, dtype=np.int8)
        mask[SOUTH] = taxi_row < 4
        mask[NORTH] = taxi_row > 0
        mask[EAST] = taxi_col < 4 and self.desc[taxi_row + 1, 2 * taxi_col + 2] == b":"
        mask[WEST] = taxi_col > 0 and self.desc[taxi_row + 1, 2 * taxi_col] == b":"
        mask[PICKUP] = pass_loc < 4 and (taxi_row, taxi_col) == self.locs[pass_loc]
        mask[DROPOFF] = pass_loc == 4 and (
            (taxi_row, taxi_col) == self.locs[dest_idx] or (taxi_row, taxi_col) in self.locs
        )
        return mask


__all__ = ["TaxiEnv", "MAP", "SOUTH", "NORTH", "EAST", "WEST", "PICKUP", "DROPOFF"]
