"""Type stubs for `fastgym._core`, the pyo3 extension (crates/fastgym-py)."""

from collections.abc import Mapping, Sequence
from typing import Any, ClassVar, Literal, SupportsFloat, final, type_check_only

import numpy as np
from numpy.typing import NDArray
from typing_extensions import Self, disjoint_base

__all__ = [
    "__version__",
    "Generator",
    "seed_sequence_state",
    "os_entropy",
    "BlackjackCore",
    "BlackjackBatch",
    "InfiniteVarianceCore",
    "InfiniteVarianceBatch",
    "ConstantAlphaControl",
    "McPrediction",
    "ExploringStarts",
    "OnPolicyControl",
    "OffPolicyMc",
    "OffPolicyStateValue",
    "TimeLimitStep",
    "OrderEnforcingStep",
    "PassiveEnvCheckerStep",
    "blackjack_optimal",
    "blackjack_evaluate",
    "TabularModel",
    "tabular_value_iteration",
    "tabular_policy_iteration",
    "tabular_policy_evaluation",
    "tabular_never_ending_states",
    "CartPoleCore",
    "CartPoleBatch",
    "render_cartpole",
    "MountainCarCore",
    "ContinuousMountainCarCore",
    "render_mountain_car",
    "AcrobotCore",
    "render_acrobot",
    "PendulumCore",
    "render_pendulum",
    "FrozenLakeCore",
    "frozen_lake_random_map",
    "frozen_lake_maps",
    "CliffWalkingCore",
    "TaxiCore",
    "TdControl",
    "TdPrediction",
    "VecCore",
    "noop",
    "step_floor",
]

__version__: str

# Private type aliases (stub-only; not present at runtime).
_RngState = tuple[int, int, bool, int]
"""A PCG64 generator state: `(state, inc, has_uint32, uinteger)`."""
_Frame = NDArray[np.uint8]
"""An `rgb_array` picture, `(height, width, 3)` uint8."""
_Info = dict[str, Any]
_TransitionModel = dict[int, dict[int, list[tuple[float, int, float, bool]]]]
"""Gymnasium's `P`: `{s: {a: [(prob, next_state, reward, terminated), ...]}}`."""
_Mode = Literal["next_step", "same_step", "disabled"]
_TabularOutput = tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.int64], int, int, bool, float]
_TabularCore = BlackjackCore | InfiniteVarianceCore | FrozenLakeCore | CliffWalkingCore | TaxiCore
"""The cores the native tabular algorithms run on (the registry's `tabular` lines, and the
envs not yet on the generic classes)."""
_EnvCore = (
    BlackjackCore
    | InfiniteVarianceCore
    | CartPoleCore
    | MountainCarCore
    | ContinuousMountainCarCore
    | AcrobotCore
    | PendulumCore
    | FrozenLakeCore
    | CliffWalkingCore
    | TaxiCore
)

@type_check_only
class _Seeded:
    """Seeding and the link with `np_random`, which every env core has (`slot.rs`)."""

    @property
    def seeded(self) -> bool:
        """Whether the generator has been seeded (by a seed or by OS entropy)."""
    def seed(self, seed: bytes) -> None:
        """Seeds with `SeedSequence(seed)`, the seed given as little-endian bytes."""
    def seed_from_entropy(self) -> int:
        """Seeds from OS entropy and returns it."""
    def rng_state(self) -> _RngState | None:
        """The generator state `(state, inc, has_uint32, uinteger)`, or None if never seeded."""
    def set_rng_state(self, state: _RngState) -> None: ...
    def link_generator(self, generator: np.random.Generator) -> None:
        """Links a NumPy Generator as `np_random`, giving it the core's state."""
    def adopt_generator(self, generator: np.random.Generator) -> None:
        """Adopts a NumPy Generator as `np_random`, taking its state."""
    def linked_generator(self) -> np.random.Generator | None: ...

# --- rng.rs ---------------------------------------------------------------------------

@final
class Generator:
    """NumPy's `Generator(PCG64(SeedSequence(seed, spawn_key)))`, drawing as NumPy does."""
    def __new__(cls, seed: bytes, spawn_key: Sequence[int] = ...) -> Generator: ...
    def state(self) -> _RngState: ...
    def random(self, n: int) -> NDArray[np.float64]: ...
    def uniform(self, low: float, high: float, n: int) -> NDArray[np.float64]: ...
    def integers(self, low: int, high: int, n: int) -> NDArray[np.int64]: ...
    def choice(self, k: int, n: int, p: Sequence[float] | None = None) -> NDArray[np.int64]:
        """`choice(k, size=n)` or, with `p`, `choice(len(p), size=n, p=p)`."""

def seed_sequence_state(seed: bytes, n_words: int, spawn_key: Sequence[int] = ...) -> list[int]:
    """`SeedSequence(seed, spawn_key=...).generate_state(n_words, uint32)`."""

def os_entropy() -> int:
    """128 bits of OS entropy, as NumPy draws for `SeedSequence()`."""

# --- mc.rs ----------------------------------------------------------------------------

@final
class ConstantAlphaControl:
    """Every-visit constant-alpha MC control with decaying epsilon, on a tabular env core."""
    def __new__(
        cls,
        core: _TabularCore,
        agent_rng: _RngState,
        alpha: float,
        gamma: float,
        epsilon: float,
        epsilon_decay: float,
        epsilon_min: float,
        max_steps: int | None = None,
    ) -> ConstantAlphaControl: ...
    def run(self, n: int) -> None:
        """Plays `n` more episodes, with the interpreter free for other threads."""
    def q(self) -> NDArray[np.float64]: ...
    def counts(self) -> NDArray[np.float64]: ...
    def env_rng_state(self) -> _RngState: ...
    def agent_rng_state(self) -> _RngState: ...
    @property
    def episodes(self) -> int: ...
    @property
    def epsilon(self) -> float: ...

@final
class McPrediction:
    """First- or every-visit MC prediction of action values, on a tabular env core."""
    def __new__(
        cls,
        core: _TabularCore,
        agent_rng: _RngState,
        policy: NDArray[np.int64] | None,
        gamma: float,
        first_visit: bool,
        max_steps: int | None = None,
    ) -> McPrediction: ...
    def run(self, n: int) -> None: ...
    def q(self) -> NDArray[np.float64]: ...
    def counts(self) -> NDArray[np.float64]: ...
    def env_rng_state(self) -> _RngState: ...
    def agent_rng_state(self) -> _RngState: ...
    @property
    def episodes(self) -> int: ...

@final
class ExploringStarts:
    """Monte Carlo ES (the book's Figure 5.2) on a fastgym env core."""
    def __new__(
        cls,
        core: _TabularCore,
        agent_rng: _RngState,
        starts: Sequence[int],
        gamma: float,
        first_visit: bool,
        alpha: float | None = None,
        initial_value: float = 0.0,
        max_steps: int | None = None,
    ) -> ExploringStarts: ...
    def run(self, n: int) -> None:
        """Plays `n` more episodes, with the interpreter free for other threads."""
    def q(self) -> NDArray[np.float64]: ...
    def counts(self) -> NDArray[np.float64]: ...
    def env_rng_state(self) -> _RngState: ...
    def agent_rng_state(self) -> _RngState: ...
    @property
    def episodes(self) -> int: ...

@final
class OnPolicyControl:
    """On-policy first-visit MC control with a fixed-epsilon epsilon-greedy policy."""
    def __new__(
        cls,
        core: _TabularCore,
        agent_rng: _RngState,
        epsilon: float,
        gamma: float,
        first_visit: bool,
        alpha: float | None = None,
        initial_value: float = 0.0,
        max_steps: int | None = None,
    ) -> OnPolicyControl: ...
    def run(self, n: int) -> None: ...
    def q(self) -> NDArray[np.float64]: ...
    def counts(self) -> NDArray[np.float64]: ...
    def env_rng_state(self) -> _RngState: ...
    def agent_rng_state(self) -> _RngState: ...
    @property
    def episodes(self) -> int: ...

@final
class OffPolicyMc:
    """Off-policy MC prediction (`target` a probability table) or control (`target` None)."""
    def __new__(
        cls,
        core: _TabularCore,
        agent_rng: _RngState,
        target: NDArray[np.float64] | None,
        behavior: NDArray[np.float64] | None,
        behavior_epsilon: float | None,
        weighted: bool,
        gamma: float,
        first_visit: bool,
        alpha: float | None = None,
        initial_value: float = 0.0,
        max_steps: int | None = None,
    ) -> OffPolicyMc: ...
    def run(self, n: int) -> None: ...
    def q(self) -> NDArray[np.float64]: ...
    def counts(self) -> NDArray[np.float64]: ...
    def weights(self) -> NDArray[np.float64]:
        """`C(s, a)`, the cumulative weights of weighted importance sampling."""
    def env_rng_state(self) -> _RngState: ...
    def agent_rng_state(self) -> _RngState: ...
    @property
    def episodes(self) -> int: ...

@final
class OffPolicyStateValue:
    """The value of the state at observation index `start` under the `target` probabilities."""
    def __new__(
        cls,
        core: _TabularCore,
        agent_rng: _RngState,
        start: int,
        target: NDArray[np.float64],
        behavior: NDArray[np.float64] | None,
        weighted: bool,
        gamma: float,
        first_visit: bool,
        alpha: float | None = None,
        initial_value: float = 0.0,
        checkpoints: Sequence[int] | None = None,
        max_steps: int | None = None,
    ) -> OffPolicyStateValue: ...
    def run(self, n: int) -> None: ...
    def trajectory(self) -> NDArray[np.float64]:
        """The estimates recorded so far, as a float64 array."""
    @property
    def value(self) -> float:
        """The current estimate."""
    @property
    def totals(self) -> tuple[float, float]:
        """`(cumulative weight, number of returns)` averaged in so far."""
    def env_rng_state(self) -> _RngState: ...
    def agent_rng_state(self) -> _RngState: ...
    @property
    def episodes(self) -> int: ...

# --- fused.rs -------------------------------------------------------------------------

_StepResult = tuple[Any, SupportsFloat, bool, bool, dict[str, Any]]

@disjoint_base
class TimeLimitStep:
    """The base of `fastgym.wrappers.TimeLimit`: its step state, and the chain's step."""
    def __new__(cls, *_args: Any, **_kwargs: Any) -> TimeLimitStep: ...
    def step(self, action: Any) -> _StepResult: ...
    _elapsed_steps: Any
    _max_episode_steps: Any
    def __getstate__(self) -> dict[str, Any]: ...
    def __setstate__(self, state: dict[str, Any]) -> None: ...

@disjoint_base
class OrderEnforcingStep:
    """The base of `fastgym.wrappers.OrderEnforcing`: its step state, and the chain's step."""
    def __new__(cls, *_args: Any, **_kwargs: Any) -> OrderEnforcingStep: ...
    def step(self, action: Any) -> _StepResult: ...
    _has_reset: Any
    def __getstate__(self) -> dict[str, Any]: ...
    def __setstate__(self, state: dict[str, Any]) -> None: ...

@disjoint_base
class PassiveEnvCheckerStep:
    """The base of `fastgym.wrappers.PassiveEnvChecker`: its step state, and the chain's step."""
    def __new__(cls, *_args: Any, **_kwargs: Any) -> PassiveEnvCheckerStep: ...
    def step(self, action: Any) -> _StepResult: ...
    checked_step: Any
    checked_data_reuse: Any
    def __getstate__(self) -> dict[str, Any]: ...
    def __setstate__(self, state: dict[str, Any]) -> None: ...

def step_floor(action: Any) -> tuple[NDArray[np.float32], float, bool, bool, dict[str, Any]]:
    """The floor of a step with Gymnasium's return value (nothing is stepped)."""

# --- dp.rs ----------------------------------------------------------------------------

_BlackjackOutput = tuple[
    NDArray[np.float64], float, NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]
]

def blackjack_optimal(natural: bool, sab: bool) -> _BlackjackOutput:
    """The optimal action values of Blackjack-v1 under Gymnasium's `natural`/`sab` rules."""

def blackjack_evaluate(natural: bool, sab: bool, policy: NDArray[np.float64]) -> _BlackjackOutput:
    """The exact action values of a policy of Blackjack-v1 under Gymnasium's `natural`/`sab` rules."""

@final
class TabularModel:
    """A finite MDP read from Gymnasium's tabular model `P`, checked once and kept in Rust."""
    def __new__(
        cls, p: Mapping[int, Mapping[int, Sequence[tuple[float, int, float, bool]]]] | Sequence[Any]
    ) -> TabularModel: ...
    @property
    def n_states(self) -> int: ...
    @property
    def n_actions(self) -> int: ...

def tabular_value_iteration(model: TabularModel, gamma: float, theta: float, max_sweeps: int) -> _TabularOutput:
    """Value iteration on `model` (Sutton & Barto, section 4.4)."""

def tabular_policy_iteration(
    model: TabularModel, gamma: float, theta: float, max_sweeps: int, max_rounds: int
) -> _TabularOutput:
    """Policy iteration on `model` (Sutton & Barto, section 4.3)."""

def tabular_policy_evaluation(
    model: TabularModel, policy: NDArray[np.float64], gamma: float, theta: float, max_sweeps: int
) -> _TabularOutput:
    """Iterative policy evaluation (Sutton & Barto, section 4.1) of `policy`, a float64 array."""

def tabular_never_ending_states(model: TabularModel, policy: NDArray[np.float64]) -> list[int]:
    """The states from which `policy` (a `(S, A)` probability array) never reaches a terminal."""

# --- cartpole.rs ----------------------------------------------------------------------

@type_check_only
class _GenericCore(_Seeded):
    """What every env core on the generic bindings (`env.rs`) has."""

    state_fields: ClassVar[list[str]]
    param_names: ClassVar[list[str]]
    info_fields: ClassVar[list[str]]
    def __new__(cls, *args: Any, **params: Any) -> Self: ...
    def __getnewargs__(self) -> tuple[()]: ...
    def __getstate__(self) -> dict[str, Any]: ...
    def __setstate__(self, state: dict[str, Any], /) -> None: ...
    def param(self, name: str) -> Any:
        """The parameter `name` (one of Gymnasium's attribute names)."""
    def set_param(self, name: str, value: Any) -> None:
        """Sets the parameter `name`; derived ones are not recomputed, as in Gymnasium."""
    def params(self) -> dict[str, Any]:
        """Every parameter by name."""
    def get(self, name: str) -> Any:
        """The state field `name` (None before the first reset)."""
    def set(self, name: str, value: Any) -> None:
        """Sets the state field `name`."""
    def reset(self, options: Any = None) -> tuple[Any, dict[str, Any]]:
        """Starts an episode (`options` None: the defaults); returns `(obs, info)`."""
    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        """`(obs, reward, terminated, truncated, info)` after `action`."""
    def obs(self) -> Any:
        """The current observation, or None before the first reset."""
    def render(self) -> _Frame | None:
        """The `rgb_array` frame of the current state (None before the first reset)."""

@type_check_only
class _GenericBatch:
    """What every batch on the generic bindings (`env.rs`) has."""

    info_fields: ClassVar[list[str]]
    @property
    def num_envs(self) -> int: ...
    def seed(self, seeds: Sequence[bytes | None], mask: Sequence[bool] | None = None) -> list[int | None]:
        """Seeds the sub-envs where `mask` is true (None: keep, or seed from OS entropy)."""
    def check_reset(self, options: Any = None) -> None:
        """Checks the options of an explicit reset as `reset` would, changing nothing."""
    def reset(self, mask: Sequence[bool] | None = None, options: Any = None) -> Any:
        """Resets the sub-envs where `mask` is true (all if None); returns the observations."""
    def step(self, actions: Any) -> tuple[Any, NDArray[np.float64], NDArray[np.bool_], NDArray[np.bool_]]:
        """Steps every sub-env; returns `(obs, rewards, terminated, truncated)`."""
    def final_obs(self) -> Any:
        """The final observations of the last step (SameStep; rows where an episode ended)."""
    def info_from_reset(self) -> NDArray[np.bool_]:
        """Whether each sub-env's info came from a reset rather than a step."""
    def ended(self) -> NDArray[np.bool_]:
        """Whether each sub-env ended on its last step."""
    def infos(self, final_: bool = False) -> dict[str, list[Any]]:
        """Each info field's values, one per sub-env, by name (`final_`: the final infos)."""
    def rng_state(self, i: int) -> _RngState | None:
        """The generator state of sub-env `i`."""
    @property
    def num_groups(self) -> int:
        """How many distinct sets of parameters the sub-envs have."""
    def frames(self) -> list[_Frame | None]:
        """The `rgb_array` frame of every sub-env (None before its first reset)."""
    def export(self, cores: Sequence[Any]) -> list[tuple[bool, int]]:
        """Puts each sub-env into the single env core `cores[i]`; returns `(started, elapsed)`."""
    def import_(self, cores: Sequence[Any], started: Sequence[bool], elapsed: Sequence[int]) -> None:
        """Takes each sub-env back from `cores[i]` (see `export`)."""

# --- the envs on the generic bindings (registry.rs): one pair of classes each -------------

@final
class CartPoleCore(_GenericCore):
    def batch(self, n: int, mode: _Mode, max_episode_steps: int | None = None) -> CartPoleBatch: ...

@final
class CartPoleBatch(_GenericBatch): ...

# --- the toy-text envs on the generic classes -------------------------------------------

@final
class BlackjackCore(_GenericCore):
    def batch(self, n: int, mode: _Mode, max_episode_steps: int | None = None) -> BlackjackBatch: ...

@final
class BlackjackBatch(_GenericBatch): ...

@final
class InfiniteVarianceCore(_GenericCore):
    def batch(self, n: int, mode: _Mode, max_episode_steps: int | None = None) -> InfiniteVarianceBatch: ...

@final
class InfiniteVarianceBatch(_GenericBatch): ...

def render_cartpole(x: float, theta: float, x_threshold: float = 2.4, length: float = 0.5) -> _Frame:
    """CartPole's ``rgb_array`` picture for cart position ``x`` and pole angle ``theta``."""

# --- mountain_car.rs ------------------------------------------------------------------

def render_mountain_car(position: float, goal_position: float = ...) -> _Frame:
    """MountainCar-v0's ``rgb_array`` picture of the car at ``position``."""

@final
class MountainCarCore(_Seeded):
    def __new__(cls, goal_velocity: float = 0.0) -> MountainCarCore: ...
    def __getnewargs__(self) -> tuple[float]: ...
    def __getstate__(
        self,
    ) -> tuple[
        float, tuple[float, float] | None, bool, _RngState | None, tuple[float, float, float, float, float, float]
    ]: ...
    def __setstate__(
        self,
        saved: tuple[
            float, tuple[float, float] | None, bool, _RngState | None, tuple[float, float, float, float, float, float]
        ],
        /,
    ) -> None: ...
    def param(self, name: str) -> float:
        """The parameter called `name` (one of Gymnasium's attribute names, e.g. "force")."""
    def set_param(self, name: str, value: float) -> None:
        """Sets a parameter, used from the next step on."""

    def reset(self, low: float = ..., high: float = ...) -> NDArray[np.float32]:
        """Starts an episode at a position uniform in `[low, high)`, at rest; returns the observation."""
    def step(self, action: Any) -> tuple[NDArray[np.float32], float, bool, bool, dict[str, Any]]:
        """`(obs, reward, terminated, truncated, info)` after `action` (0 left, 1 none, 2 right)."""
    def obs(self) -> NDArray[np.float32] | None: ...
    def state_parts(self) -> tuple[float, float, bool] | None:
        """`(position, velocity, from_step)`, or None before the first reset."""
    def set_state(self, position: float, velocity: float) -> None:
        """Sets `(position, velocity)`, stored in float64."""
    def render(self) -> _Frame | None:
        """The `rgb_array` frame of the current state (None before the first reset)."""
    @property
    def goal_velocity(self) -> float: ...
    @goal_velocity.setter
    def goal_velocity(self, value: float, /) -> None: ...

@final
class ContinuousMountainCarCore(_Seeded):
    def __new__(cls, goal_velocity: float | np.number[Any] | None = None) -> ContinuousMountainCarCore: ...
    def __getnewargs__(self) -> tuple[float | None]: ...
    def __getstate__(
        self,
    ) -> tuple[
        tuple[float, int],
        tuple[tuple[float, int], tuple[float, int]] | None,
        _RngState | None,
        tuple[tuple[float, int], ...],
    ]: ...
    def __setstate__(
        self,
        s: tuple[
            tuple[float, int],
            tuple[tuple[float, int], tuple[float, int]] | None,
            _RngState | None,
            tuple[tuple[float, int], ...],
        ],
        /,
    ) -> None: ...
    def param(self, name: str) -> tuple[float, str]:
        """`(value, type name)` of the parameter called `name` (e.g. "power")."""
    def set_param(self, name: str, value: float | np.number[Any]) -> None:
        """Sets a parameter to a Python or NumPy number, kept with its type."""

    def reset(self, low: float = ..., high: float = ...) -> NDArray[np.float32]:
        """Starts an episode at a position uniform in `[low, high)`, at rest; returns the observation."""
    def step(self, action: Any) -> tuple[NDArray[np.float32], float, bool, bool, dict[str, Any]]:
        """`(obs, reward, terminated, truncated, info)` after `action`, an array of one force."""
    def obs(self) -> NDArray[np.float32] | None: ...
    def state_parts(self) -> tuple[tuple[float, str], tuple[float, str]] | None:
        """`((position, type name), (velocity, type name))`, or None before the first reset."""
    def set_state(self, position: float | np.number[Any], velocity: float | np.number[Any]) -> None:
        """Sets `(position, velocity)`, each a Python or NumPy number keeping its type."""
    def render(self) -> _Frame | None:
        """The `rgb_array` frame of the current state (None before the first reset)."""
    @property
    def goal_velocity(self) -> tuple[float, str]:
        """`(value, type name)` of the goal velocity."""
    @goal_velocity.setter
    def goal_velocity(self, value: float | np.number[Any], /) -> None: ...

# --- acrobot.rs -----------------------------------------------------------------------

@final
class AcrobotCore(_Seeded):
    def __new__(cls) -> AcrobotCore: ...
    def __getnewargs__(self) -> tuple[()]: ...
    def __getstate__(
        self,
    ) -> tuple[tuple[list[float], list[float], float, bool], tuple[list[float], bool] | None, _RngState | None]: ...
    def __setstate__(
        self,
        saved: tuple[tuple[list[float], list[float], float, bool], tuple[list[float], bool] | None, _RngState | None],
        /,
    ) -> None: ...
    def set_params(
        self,
        *,
        dt: float,
        link_length_1: float,
        link_length_2: float,
        link_mass_1: float,
        link_mass_2: float,
        link_com_pos_1: float,
        link_com_pos_2: float,
        link_moi: float,
        max_vel_1: float,
        max_vel_2: float,
        avail_torque: Sequence[float],
        torque_noise_max: float,
        nips: bool,
    ) -> None:
        """Sets the dynamics: the `AcrobotEnv` attributes, as floats (and `nips` for the book's dynamics)."""
    def params(self) -> dict[str, Any]:
        """The dynamics as `set_params` takes them, as a dict."""
    def reset(self, low: float, high: float) -> NDArray[np.float32]:
        """Starts an episode with each state variable uniform in `[low, high)`; returns the observation."""
    def step(self, action: Any) -> tuple[NDArray[np.float32], float, bool, bool, dict[str, Any]]:
        """`(obs, reward, terminated, truncated, info)` after `action` (0, 1 or 2: torque -1, 0 or 1)."""
    def obs(self) -> NDArray[np.float32] | None:
        """The current observation, or None before the first reset."""
    def get_state(self) -> tuple[list[float], bool] | None:
        """`([theta1, theta2, dtheta1, dtheta2], float32)`, or None before the first reset."""
    def set_state(self, values: Sequence[float] | None, float32: bool = False) -> None:
        """Sets the state (None forgets it, as before the first reset)."""
    def terminal(self) -> bool | None:
        """Whether the free end is above the target line now."""
    def render(self, screen_dim: int = ...) -> _Frame | None:
        """The picture of the current state (see `render_acrobot`), or None before a reset."""

def render_acrobot(
    theta1: float,
    theta2: float,
    link_length_1: float = 1.0,
    link_length_2: float = 1.0,
    screen_dim: int = ...,
) -> _Frame:
    """Acrobot-v1's ``rgb_array`` picture of the state with angles ``theta1`` and ``theta2``."""

# --- pendulum.rs ----------------------------------------------------------------------

@final
class PendulumCore(_Seeded):
    def __new__(cls) -> PendulumCore: ...
    def __getnewargs__(self) -> tuple[()]: ...
    def __getstate__(
        self,
    ) -> tuple[
        tuple[float, float, float, float, float, float],
        tuple[float, float] | None,
        tuple[float, bool] | None,
        _RngState | None,
    ]: ...
    def __setstate__(
        self,
        saved: tuple[
            tuple[float, float, float, float, float, float],
            tuple[float, float] | None,
            tuple[float, bool] | None,
            _RngState | None,
        ],
        /,
    ) -> None: ...
    def set_params(self, *, max_speed: float, max_torque: float, dt: float, g: float, m: float, l: float) -> None:
        """Sets the dynamics: the `PendulumEnv` attributes, as floats."""
    def params(self) -> dict[str, float]:
        """The dynamics as `set_params` takes them, as a dict."""
    def reset(self, x: float, y: float) -> NDArray[np.float32]:
        """Starts an episode with the angle uniform in `[-x, x)` and the velocity in `[-y, y)`."""
    def step(self, action: Any) -> tuple[NDArray[np.float32], np.float32 | np.float64, bool, bool, dict[str, Any]]:
        """`(obs, reward, terminated, truncated, info)` after the torque `action`."""
    def obs(self) -> NDArray[np.float32] | None:
        """The current observation, or None before the first reset."""
    def get_state(self) -> tuple[float, float] | None:
        """`(th, thdot)`, or None before the first reset."""
    def set_state(self, state: tuple[float, float] | None) -> None:
        """Sets the state (None forgets it, as before the first reset)."""
    def last_u(self) -> np.float32 | np.float64 | None:
        """The last clipped torque as Gymnasium keeps it (`np.float32` for a float32 action, ...)."""
    def set_last_u(self, value: float | None, float32: bool = False) -> None:
        """Sets `last_u` (None after a reset; `float32` as for a float32 action)."""
    def render(self, screen_dim: int = ...) -> _Frame | None:
        """The picture of the current state (see `render_pendulum`), or None before a reset."""

def render_pendulum(theta: float, last_u: float | None = None, screen_dim: int = ...) -> _Frame:
    """Pendulum-v1's ``rgb_array`` picture of the pendulum at angle ``theta`` (0 upright)."""

# --- frozen_lake.rs -------------------------------------------------------------------

def frozen_lake_maps() -> list[tuple[str, list[str]]]:
    """Gymnasium's predefined maps by name."""

def frozen_lake_random_map(size: int, p: float, seed: bytes | None = None) -> list[str]:
    """Gymnasium's ``generate_random_map(size, p, seed)``: the same map for the same seed."""

@final
class FrozenLakeCore(_Seeded):
    def __new__(
        cls, desc: Sequence[str], is_slippery: bool, success_rate: float, reward_schedule: Sequence[Any]
    ) -> FrozenLakeCore:
        """A lake from its rows of `S`, `F`, `H` and `G`."""
    def __getnewargs__(self) -> tuple[list[str], bool, Any, list[Any]]: ...
    def __getstate__(self) -> tuple[int | None, int | None, _RngState | None]: ...
    def __setstate__(self, saved: tuple[int | None, int | None, _RngState | None], /) -> None: ...
    def reset(self) -> int:
        """Puts the agent on a start tile (drawn as Gymnasium draws it) and returns the state."""
    def step(self, action: Any) -> tuple[int, Any, bool, bool, dict[str, float]]:
        """`(obs, reward, terminated, truncated, {"prob": p})` after `action` (0 left, 1 down, 2 right, 3 up)."""
    def rows(self) -> list[str]:
        """The map's rows."""
    def initial_state_distrib(self) -> list[float]:
        """Gymnasium's `initial_state_distrib`."""
    @property
    def s(self) -> int | None:
        """The agent's state, or None before the first reset."""
    @s.setter
    def s(self, state: int, /) -> None: ...
    def transition_model(self) -> _TransitionModel:
        """Gymnasium's `P`: `{s: {a: [(prob, next_state, reward, terminated), ...]}}`."""
    def ansi(self) -> str:
        """Gymnasium's `ansi` text."""
    def rgb(self) -> _Frame:
        """The `rgb_array` picture, `(height, width, 3)` uint8."""
    @property
    def last_action(self) -> int | None:
        """The last action taken, or None since the last reset."""
    @last_action.setter
    def last_action(self, action: int | None, /) -> None: ...
    @property
    def is_slippery(self) -> bool: ...
    @property
    def nrow(self) -> int: ...
    @property
    def ncol(self) -> int: ...

# --- cliff_walking.rs -----------------------------------------------------------------

@final
class CliffWalkingCore(_Seeded):
    def __new__(cls, is_slippery: bool = False) -> CliffWalkingCore: ...
    def __getnewargs__(self) -> tuple[bool]: ...
    def __getstate__(self) -> tuple[int | None, int | None, _RngState | None]: ...
    def __setstate__(self, saved: tuple[int | None, int | None, _RngState | None], /) -> None: ...
    def reset(self) -> int:
        """Puts the agent on the start (drawing once, as Gymnasium does) and returns the state."""
    def step(self, action: Any) -> tuple[int, int, bool, bool, dict[str, float]]:
        """`(obs, reward, terminated, truncated, {"prob": p})` after `action` (0 up, 1 right, 2 down, 3 left)."""
    @property
    def s(self) -> int | None:
        """The agent's state, or None before the first reset."""
    @s.setter
    def s(self, state: int, /) -> None: ...
    def transition_model(self) -> _TransitionModel:
        """Gymnasium's `P`: `{s: {a: [(prob, next_state, reward, terminated), ...]}}`."""
    def ansi(self) -> str:
        """Gymnasium's `ansi` text."""
    def rgb(self) -> _Frame:
        """The `rgb_array` picture, `(256, 768, 3)` uint8."""
    @property
    def last_action(self) -> int | None:
        """The last action taken, or None since the last reset."""
    @last_action.setter
    def last_action(self, action: int | None, /) -> None: ...
    @property
    def is_slippery(self) -> bool: ...

# --- taxi.rs --------------------------------------------------------------------------

@final
class TaxiCore(_Seeded):
    def __new__(
        cls,
        is_rainy: bool = False,
        fickle_passenger: bool = False,
        rainy_probability: float = 0.8,
        fickle_probability: float = 0.3,
    ) -> TaxiCore: ...
    def __getnewargs__(self) -> tuple[bool, bool, float, float]: ...
    def __getstate__(
        self,
    ) -> tuple[tuple[bool, bool, float, float], tuple[int, bool, int | None] | None, int, _RngState | None]: ...
    def __setstate__(
        self,
        saved: tuple[tuple[bool, bool, float, float], tuple[int, bool, int | None] | None, int, _RngState | None],
        /,
    ) -> None: ...
    def reset(self) -> tuple[int, _Info]:
        """Starts an episode: `(obs, {"prob": 1.0, "action_mask": ...})`."""
    def step(self, action: Any) -> tuple[int, int, bool, bool, dict[str, Any]]:
        """`(obs, reward, terminated, truncated, info)` after `action` (0 south, 1 north, 2 east, 3 west, 4 pickup, 5 dropoff)."""
    def initial_state_distrib(self) -> NDArray[np.float64]:
        """Gymnasium's `initial_state_distrib`, float64."""
    @staticmethod
    def action_mask(state: int) -> NDArray[np.int8]:
        """Gymnasium's `action_mask(state)`: int8, 1 for each action that changes the state."""
    @property
    def s(self) -> int | None:
        """The encoded state (Gymnasium's `s`), or None before the first reset."""
    @s.setter
    def s(self, state: int, /) -> None: ...
    def transition_model(self) -> _TransitionModel:
        """Gymnasium's `P`: `{s: {a: [(prob, next_state, reward, terminated), ...]}}`."""
    def ansi(self) -> str:
        """The `ansi` text of the current state."""
    def rgb(self) -> _Frame:
        """The `rgb_array` frame of the current state, `(456, 536, 3)` uint8."""
    @property
    def lastaction(self) -> int | None: ...
    @lastaction.setter
    def lastaction(self, action: int | None, /) -> None: ...
    @property
    def fickle_step(self) -> bool: ...
    @fickle_step.setter
    def fickle_step(self, value: bool, /) -> None: ...
    @property
    def is_rainy(self) -> bool: ...
    @property
    def fickle_passenger(self) -> bool: ...
    @property
    def rainy_probability(self) -> float: ...
    @property
    def fickle_probability(self) -> float: ...
    @property
    def taxi_orientation(self) -> int:
        """Gymnasium's `taxi_orientation`: 0 south, 1 north, 2 east, 3 west."""

# --- td.rs ----------------------------------------------------------------------------

@final
class TdControl:
    """SARSA, Q-learning or Expected SARSA on a fastgym env core."""
    def __new__(
        cls,
        core: _EnvCore,
        agent_rng: _RngState,
        method: Literal["sarsa", "q_learning", "expected_sarsa"],
        alpha: float,
        gamma: float,
        epsilon: float,
        initial_value: float = 0.0,
        max_steps: int | None = None,
    ) -> TdControl: ...
    def run(self, n: int) -> None:
        """Plays `n` more episodes with the interpreter free for other threads."""
    def q(self) -> NDArray[np.float64]:
        """`Q[obs, action]`, float64."""
    def counts(self) -> NDArray[np.float64]:
        """How many updates each pair has had, float64 `(n_obs, n_actions)`."""
    def curves(self) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
        """`(returns, lengths)` of the finished episodes: float64 sums of rewards, int64 steps."""
    def env_rng_state(self) -> _RngState: ...
    def agent_rng_state(self) -> _RngState: ...
    @property
    def method(self) -> str: ...
    @property
    def episodes(self) -> int: ...
    @property
    def steps(self) -> int: ...

@final
class TdPrediction:
    """TD(0) prediction of the state values of a fixed policy on a fastgym env core."""
    def __new__(
        cls,
        core: _EnvCore,
        agent_rng: _RngState,
        actions: Sequence[int] | None,
        probs: NDArray[np.float64] | None,
        alpha: float,
        gamma: float,
        initial_value: float = 0.0,
        max_steps: int | None = None,
    ) -> TdPrediction: ...
    def run(self, n: int) -> None:
        """Plays `n` more episodes with the interpreter free for other threads."""
    def v(self) -> NDArray[np.float64]:
        """`V[obs]`, float64."""
    def counts(self) -> NDArray[np.float64]:
        """How many updates each observation has had, float64."""
    def curves(self) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
        """`(returns, lengths)` of the finished episodes."""
    def env_rng_state(self) -> _RngState: ...
    def agent_rng_state(self) -> _RngState: ...
    @property
    def episodes(self) -> int: ...
    @property
    def steps(self) -> int: ...

# --- vector.rs ------------------------------------------------------------------------

def noop() -> None:
    """Does nothing: the cheapest call into the extension, for measuring the call floor."""

@final
class VecCore:
    """N sub-envs of one env core, with Gymnasium's time limit and autoreset mode."""
    def __new__(
        cls,
        template: _EnvCore,
        n: int,
        mode: Literal["next_step", "same_step", "disabled"],
        max_episode_steps: int | None = None,
    ) -> VecCore:
        """A batch of `n` copies of the env core `template`."""
    @property
    def num_envs(self) -> int: ...
    @property
    def num_groups(self) -> int:
        """How many distinct sets of parameters the sub-envs have (each is stepped as one batch)."""
    def seed(self, seeds: Sequence[bytes | None], mask: Sequence[bool] | None = None) -> list[int | None]:
        """Seeds the sub-envs: `seeds[i]` is a seed's little-endian bytes, or None to keep the generator."""
    def check_reset(self, bounds: tuple[float, float] | None = None) -> None:
        """Checks the options of an explicit reset as `reset` would, changing nothing."""
    def reset(self, mask: Sequence[bool] | None = None, bounds: tuple[float, float] | None = None) -> NDArray[Any]:
        """Resets the sub-envs where `mask` is true (all if None), with the start bounds `bounds`
        (Pendulum's `(x_init, y_init)`, else `(low, high)`)."""
    def _time_core_steps(self, actions: Any, k: int) -> float: ...
    def step(
        self, actions: Any
    ) -> tuple[NDArray[Any] | tuple[NDArray[np.int64], ...], NDArray[np.float64], NDArray[np.bool_], NDArray[np.bool_]]:
        """Steps every sub-env; returns `(obs, rewards, terminated, truncated)`."""
    def final_obs(self) -> NDArray[Any] | tuple[NDArray[np.int64], ...]:
        """The final observations of the last step (SameStep; rows where an episode ended)."""
    def info_from_reset(self) -> NDArray[np.bool_]:
        """Whether each sub-env's info came from a reset rather than a step."""
    def ended(self) -> NDArray[np.bool_]:
        """Whether each sub-env ended on its last step (and, NextStep, resets on the next)."""
    def info_prob(self, final_: bool = False) -> NDArray[np.float64]:
        """The `prob` of each sub-env's info (toy-text envs; `final_` for the final infos)."""
    def info_action_mask(self, final_: bool = False) -> NDArray[np.int8]:
        """Taxi's `action_mask` of each sub-env's info, `(n, 6)` int8."""
    def rng_state(self, i: int) -> _RngState | None:
        """The generator state of sub-env `i`, as `CoreEnv.rng_state` gives it."""
    def export(self, cores: Sequence[_EnvCore]) -> list[tuple[bool, int]]:
        """Puts each sub-env `i` into the single env core `cores[i]`; returns `(started, elapsed steps)`."""
    def import_(self, cores: Sequence[_EnvCore], started: Sequence[bool], elapsed: Sequence[int]) -> None:
        """Takes each sub-env `i` back from `cores[i]` (see `export`), parameters included."""
