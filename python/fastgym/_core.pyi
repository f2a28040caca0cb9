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
    "ContinuousMountainCarCore",
    "ContinuousMountainCarBatch",
    "PendulumCore",
    "PendulumBatch",
    "LunarLanderCore",
    "LunarLanderBatch",
    "LunarLanderContinuousCore",
    "LunarLanderContinuousBatch",
    "render_cartpole",
    "MountainCarCore",
    "MountainCarBatch",
    "AcrobotCore",
    "AcrobotBatch",
    "FrozenLakeCore",
    "FrozenLakeBatch",
    "frozen_lake_random_map",
    "frozen_lake_maps",
    "CliffWalkingCore",
    "CliffWalkingBatch",
    "TaxiCore",
    "TaxiBatch",
    "TdControl",
    "TdPrediction",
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
    | LunarLanderCore
    | LunarLanderContinuousCore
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
    typed: ClassVar[bool]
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
    def ansi(self) -> str:
        """The `ansi` text of the current state."""
    def transition_model(self) -> Any:
        """The transition model, Gymnasium's `P`, as nested tuples."""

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
    def sync_infos(self, sel: NDArray[np.bool_] | None = None, final_: bool = False) -> dict[str, Any]:
        """The infos of the sub-envs where `sel` is true as `SyncVectorEnv` gathers them."""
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

@final
class ContinuousMountainCarCore(_GenericCore):
    def batch(self, n: int, mode: _Mode, max_episode_steps: int | None = None) -> ContinuousMountainCarBatch: ...

@final
class ContinuousMountainCarBatch(_GenericBatch): ...

@final
class PendulumCore(_GenericCore):
    def batch(self, n: int, mode: _Mode, max_episode_steps: int | None = None) -> PendulumBatch: ...

@final
class PendulumBatch(_GenericBatch): ...

@final
class LunarLanderCore(_GenericCore):
    def batch(self, n: int, mode: _Mode, max_episode_steps: int | None = None) -> LunarLanderBatch: ...

@final
class LunarLanderBatch(_GenericBatch): ...

@final
class LunarLanderContinuousCore(_GenericCore):
    def batch(self, n: int, mode: _Mode, max_episode_steps: int | None = None) -> LunarLanderContinuousBatch: ...

@final
class LunarLanderContinuousBatch(_GenericBatch): ...

@final
class FrozenLakeCore(_GenericCore):
    def batch(self, n: int, mode: _Mode, max_episode_steps: int | None = None) -> FrozenLakeBatch: ...

@final
class FrozenLakeBatch(_GenericBatch): ...

@final
class CliffWalkingCore(_GenericCore):
    def batch(self, n: int, mode: _Mode, max_episode_steps: int | None = None) -> CliffWalkingBatch: ...

@final
class CliffWalkingBatch(_GenericBatch): ...

@final
class TaxiCore(_GenericCore):
    def batch(self, n: int, mode: _Mode, max_episode_steps: int | None = None) -> TaxiBatch: ...

@final
class TaxiBatch(_GenericBatch): ...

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

@final
class MountainCarCore(_GenericCore):
    def batch(self, n: int, mode: _Mode, max_episode_steps: int | None = None) -> MountainCarBatch: ...

@final
class MountainCarBatch(_GenericBatch): ...

@final
class AcrobotCore(_GenericCore):
    def batch(self, n: int, mode: _Mode, max_episode_steps: int | None = None) -> AcrobotBatch: ...

@final
class AcrobotBatch(_GenericBatch): ...

# --- mountain_car.rs ------------------------------------------------------------------

# --- frozen_lake.rs -------------------------------------------------------------------

def frozen_lake_maps() -> list[tuple[str, list[str]]]:
    """Gymnasium's predefined maps by name."""

def frozen_lake_random_map(size: int, p: float, seed: bytes | None = None) -> list[str]:
    """Gymnasium's ``generate_random_map(size, p, seed)``: the same map for the same seed."""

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
