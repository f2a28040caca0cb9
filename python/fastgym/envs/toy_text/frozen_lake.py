"""FrozenLake-v1 with a Rust core, identical to Gymnasium's for the same seed and actions."""

from __future__ import annotations

import numbers
from typing import Any

import numpy as np
from gymnasium import spaces

from fastgym import _core
from fastgym.envs._base import fixed_size, seed_bytes
from fastgym.envs._shared import check_render_mode
from fastgym.envs.toy_text._model import ModelEnv, model_param

LEFT, DOWN, RIGHT, UP = 0, 1, 2, 3

#: Gymnasium's predefined maps, by ``map_name``.
MAPS: dict[str, list[str]] = {name: list(rows) for name, rows in _core.frozen_lake_maps()}


def generate_random_map(size: int = 8, p: float = 0.8, seed: int | None = None) -> list[str]:
    """Generates a random valid map (one with a path from start to goal), exactly as
    Gymnasium's ``generate_random_map`` does: for the same ``seed`` the same map.

    Args:
        size: size of each side of the grid (at least 2).
        p: probability that a tile is frozen (above 0; values above 1 count as 1).
        seed: optional seed (a non-negative int) to make the map reproducible; None draws
            one from the OS.

    Returns:
        A random valid map, as a list of ``size`` strings of ``S``, ``F``, ``H`` and ``G``.

    Raises:
        ValueError: for a size below 2 or a p of 0 or less (no valid map could ever be
            drawn; Gymnasium would search forever) or not a number.
    """
    if isinstance(size, bool) or not isinstance(size, numbers.Integral):
        raise ValueError(f"size must be an int (the side of the map), got {size!r}")
    if size < 2:
        raise ValueError(f"size={size} is too small: a random map needs at least 2 x 2 tiles for a path from S to G")
    if isinstance(p, (str, bytes)) or not isinstance(p, numbers.Real):
        raise ValueError(f"p must be a number (the chance a tile is frozen), got {p!r}")
    p = min(1, p)  # as Gymnasium: a NaN is kept out by this too
    return _core.frozen_lake_random_map(int(size), float(p), None if seed is None else seed_bytes(seed))


def _rows(desc: Any) -> list[str]:
    """A map given as Gymnasium takes it (rows as strings or bytes, a list of lists of
    letters, or a NumPy array of them) as a list of row strings."""
    bad = ValueError(
        f"desc must be a map: a list of equal-length strings of S, F, H and G such as "
        f"['SFFF', 'FHFH', 'FFFH', 'HFFG'], got {desc!r}"
    )
    if isinstance(desc, np.ndarray):
        desc = desc.tolist()
    if isinstance(desc, (str, bytes)) or not hasattr(desc, "__iter__"):
        raise bad
    rows = []
    for row in desc:
        if isinstance(row, bytes):
            row = row.decode("latin-1")
        elif not isinstance(row, str):
            if not hasattr(row, "__iter__"):
                raise bad
            letters = [c.decode("latin-1") if isinstance(c, bytes) else c for c in row]
            if not all(isinstance(c, str) and len(c) == 1 for c in letters):
                raise bad
            row = "".join(letters)
        rows.append(row)
    return rows


class FrozenLakeEnv(ModelEnv):
    """
    Frozen lake: cross a frozen lake from start to goal without falling into a hole.

    ## Description
    The agent starts on the start tile `S` (location `[0, 0]` on Gymnasium's maps) and walks
    to the goal `G` at the far corner (`[3, 3]` on the 4x4 map) over frozen tiles `F`,
    avoiding the holes `H`. The lake is slippery unless `is_slippery=False`: a move may go
    to either side of the intended direction. Holes sit where the map puts them; a random
    map ([`generate_random_map`]) always has a path to the goal.

    The lake runs in fastgym's Rust core, which holds Gymnasium's transition model `P` and
    draws each step from it with Gymnasium's `categorical_sample` on a NumPy-identical
    PCG64, so a seeded episode is the episode Gymnasium 1.4 plays.

    ## Action Space
    `Discrete(4)`:

    | Num | Action     |
    |-----|------------|
    | 0   | Move left  |
    | 1   | Move down  |
    | 2   | Move right |
    | 3   | Move up    |

    ## Observation Space
    `Discrete(nrow * ncol)`, returned as a Python int: the agent's tile as
    `current_row * ncol + current_col` (rows and columns from 0). The goal of the 4x4 map is
    `3 * 4 + 3 = 15`.

    | Observation | Meaning               | Min | Max               |
    |-------------|-----------------------|-----|-------------------|
    | state       | row * ncol + column   | 0   | nrow * ncol - 1   |

    ## Starting State
    A start tile (state 0 on Gymnasium's maps); with several `S` tiles, each equally likely.

    ## Rewards
    By `reward_schedule`, default `(1, 0, 0)`: reaching the goal +1, a hole 0, a frozen (or
    start) tile 0. Rewards are the schedule's own objects (ints by default), as in Gymnasium.

    ## Episode End
    - Termination: the agent moves into a hole or reaches the goal.
    - Truncation (the `TimeLimit` of `make`): 100 steps for `FrozenLake-v1`, 200 for
      `FrozenLake8x8-v1`.
    Stepping on after termination works as in Gymnasium: the agent stays, reward 0.

    ## Information
    `reset` and `step` return `{"prob": p}`, the probability of the transition taken (1 at
    reset), the same float as Gymnasium's.

    ## Arguments
    ```python
    import fastgym
    fastgym.make("FrozenLake-v1", desc=None, map_name="4x4", is_slippery=True,
                 success_rate=1.0 / 3.0, reward_schedule=(1, 0, 0), render_mode=None)
    ```
    - `desc=None`: a map of your own, rows of `S` (start), `F` (frozen), `H` (hole) and `G`
      (goal), e.g. `["SFFF", "FHFH", "FFFH", "HFFG"]` or `generate_random_map(size=8)`.
      With `desc=None` the map is `map_name`'s; with both None, a random 8x8 map with 80%
      of its tiles frozen. A map needs at least one `S` and one `G`.
    - `map_name="4x4"`: `"4x4"` or `"8x8"`, Gymnasium's two maps:

          "4x4": SFFF      "8x8": SFFFFFFF
                 FHFH             FFFFFFFF
                 FFFH             FFFHFFFF
                 HFFG             FFFFFHFF
                                  FFFHFFFF
                                  FHHFFFHF
                                  FHFFHFHF
                                  FFFHFFFG

    - `is_slippery=True`: a move goes the intended way with probability `success_rate`,
      else to either side of it, `(1 - success_rate) / 2` each. With `success_rate=1/3`
      moving left goes left, up or down, a third each.
    - `success_rate=1/3`: the chance a slippery move goes the intended way, 0 to 1.
    - `reward_schedule=(1, 0, 0)`: rewards for reaching the goal, a hole, a frozen tile.
    - `render_mode`: `"ansi"` (the map as text, the agent's tile highlighted, as Gymnasium
      prints it), `"rgb_array"` (a picture `min(64 * ncol, 512)` by `min(64 * nrow, 512)`
      pixels, drawn by fastgym's core) or `"human"` (that picture in a pygame window).

    `env.unwrapped.P` is Gymnasium's transition model:
    `P[s][a] = [(prob, next_state, reward, terminated), ...]`. It is a copy: changing it does
    not change the lake. `env.unwrapped.s` is the agent's state, and may be set.

    ## Version History
    - v1: Gymnasium's FrozenLake-v1 (bug fixes to rewards; `success_rate` and
      `reward_schedule` since Gymnasium 1.3).
    - v0: Initial version release.
    """

    metadata = {"render_modes": ["human", "ansi", "rgb_array"], "render_fps": 4}
    #: Gymnasium 1.4's ids and specs.
    _ids = {
        "FrozenLake-v1": {
            "batch": True,
            "kwargs": {"map_name": "4x4"},
            "max_episode_steps": 100,
            "reward_threshold": 0.70,
        },
        "FrozenLake8x8-v1": {
            "batch": True,
            "kwargs": {"map_name": "8x8"},
            "max_episode_steps": 200,
            "reward_threshold": 0.85,
        },
    }
    _screen_attr = "window_surface"
    _sprite_attrs = (
        "ice_img",
        "ice_crack_imgs",
        "hole_img",
        "agent_img",
        "goal_flag_img",
        "letter_s_img",
        "letter_g_img",
    )
    window_size = fixed_size("window_size")
    cell_size = fixed_size("cell_size")
    is_slippery = model_param("is_slippery", "Whether moves slip (setting it rebuilds ``P``).")
    success_rate = model_param(
        "success_rate", "The chance a slippery move goes the intended way, as given (setting it rebuilds ``P``)."
    )

    def __init__(
        self,
        render_mode: str | None = None,
        desc: list[str] | None = None,
        map_name: str | None = "4x4",
        is_slippery: bool = True,
        success_rate: float = 1.0 / 3.0,
        reward_schedule: tuple[int, int, int] = (1, 0, 0),
    ):
        check_render_mode(self, render_mode)
        if desc is None and map_name is None:
            rows = generate_random_map()
        elif desc is None:
            if not isinstance(map_name, str) or map_name not in MAPS:
                raise ValueError(
                    f"unknown map_name {map_name!r}: expected one of {list(MAPS)}, or None for a random 8x8 map"
                )
            rows = MAPS[map_name]
        else:
            rows = _rows(desc)
        core = _core.FrozenLakeCore(
            desc=rows,
            is_slippery=bool(is_slippery),
            success_rate=_number(success_rate, "success_rate"),
            reward_schedule=_schedule(reward_schedule),
        )
        self._init_core(core, render_mode)
        self.map_name = map_name
        n_states = self.nrow * self.ncol
        self.observation_space = spaces.Discrete(n_states)
        self.action_space = spaces.Discrete(4)
        self.window_size = (min(64 * self.ncol, 512), min(64 * self.nrow, 512))
        self.cell_size = (self.window_size[0] // self.ncol, self.window_size[1] // self.nrow)
        self._bind_step()

    @property
    def desc(self) -> np.ndarray:
        """The map, as Gymnasium's ``desc``: a ``(nrow, ncol)`` array of single bytes (a
        copy; assign a new map to change it, which rebuilds ``P``)."""
        return np.asarray(self._core.param("desc"), dtype="c")

    @desc.setter
    def desc(self, value: Any) -> None:
        self._core.set_param("desc", _rows(value))
        self._P = None

    @property
    def nrow(self) -> int:
        """The number of rows of the map."""
        return len(self._core.param("desc"))

    @property
    def ncol(self) -> int:
        """The number of columns of the map."""
        return len(self._core.param("desc")[0])

    @property
    def reward_schedule(self) -> tuple:
        """The rewards for reaching the goal, a hole and a frozen tile, as given (setting
        them rebuilds ``P``)."""
        return tuple(self._core.param("reward_schedule"))

    @reward_schedule.setter
    def reward_schedule(self, value: Any) -> None:
        self._core.set_param("reward_schedule", _schedule(value))
        self._P = None

    @property
    def reward_range(self) -> tuple:  # type: ignore[override]  # Gymnasium's attribute
        """``(min(reward_schedule), max(reward_schedule))``, as Gymnasium sets it."""
        return (min(self.reward_schedule), max(self.reward_schedule))

    def _initial_state_distribution(self) -> np.ndarray:
        isd = np.array(self.desc == b"S").astype("float64").ravel()
        return isd / isd.sum()


def _number(value: Any, name: str) -> Any:
    """A number as the core takes it, or a ValueError naming ``name``. Gymnasium computes
    with the object it is given, so the type stays: an int stays an int and a NumPy
    float16, float32, float64 or integer scalar stays one (a float32 ``success_rate`` makes
    float32 probabilities, summed in float32 as Gymnasium's ``categorical_sample`` sums
    them); other numbers are read as Python floats."""
    if isinstance(value, (str, bytes)) or not isinstance(value, numbers.Real):
        raise ValueError(f"{name} must be a number, got {value!r}")
    if isinstance(value, np.generic):
        if isinstance(value, np.floating) and value.dtype.itemsize > 8:
            raise ValueError(
                f"{name}={value!r} is a {value.dtype} (long double): fastgym computes in float16, float32 or "
                "float64, not in the C long double's extended precision Gymnasium would use; give a float"
            )
        return value
    if isinstance(value, bool) or not isinstance(value, int):
        return float(value)
    return value


def _schedule(schedule: Any) -> list:
    """Three rewards (goal, hole, frozen) as the core takes them, or a ValueError."""
    try:
        items = None if isinstance(schedule, (str, bytes)) else list(schedule)
    except TypeError:
        items = None
    if items is None or len(items) != 3:
        raise ValueError(f"reward_schedule must be three numbers (goal, hole, frozen), got {schedule!r}")
    return [_number(r, "each reward in reward_schedule") for r in items]


__all__ = ["FrozenLakeEnv", "generate_random_map", "MAPS", "LEFT", "DOWN", "RIGHT", "UP"]
