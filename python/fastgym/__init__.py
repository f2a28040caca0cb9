"""fastgym: Gymnasium's environments, exact and fast, with the tabular algorithms and the
pictures a course on them needs.

>>> import fastgym
>>> env = fastgym.make("Blackjack-v1")
>>> obs, info = env.reset(seed=0)
"""

import importlib as _importlib
from typing import TYPE_CHECKING

from fastgym import _core, atari, error, spaces  # noqa: F401 (atari: its ids register on import)
from fastgym import vector as _vector
from fastgym.registration import make, pprint_registry, register, registry, spec
from fastgym.vector import make_vec

if TYPE_CHECKING:  # imported on first use (see __getattr__), so that `import fastgym` stays quick
    from fastgym import dp, experiment, legacy, mc, plot, td, video  # noqa: F401

#: Submodules reachable as attributes, ``fastgym.dp.optimal(...)``, each imported on first use.
_LAZY_SUBMODULES = ("dp", "mc", "td", "plot", "video", "experiment", "legacy")


def __getattr__(name: str):
    if name in _LAZY_SUBMODULES:
        return _importlib.import_module(f"fastgym.{name}")  # the import also sets the attribute
    raise AttributeError(f"module 'fastgym' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY_SUBMODULES))


__version__ = _core.__version__

# The ids, time limits, thresholds and default keywords are Gymnasium 1.4's.
register(
    id="Blackjack-v1",
    entry_point="fastgym.envs.toy_text.blackjack:BlackjackEnv",
    vector_entry_point=_vector.entry_point("Blackjack-v1"),
    kwargs={"sab": True, "natural": False},
)
# fastgym's own: the one-state MDP of Sutton & Barto's Example 5.5 (no time limit).
register(
    id="InfiniteVariance-v0",
    entry_point="fastgym.envs.toy_text.infinite_variance:InfiniteVarianceEnv",
)
register(
    id="CartPole-v0",
    entry_point="fastgym.envs.classic_control.cartpole:CartPoleEnv",
    vector_entry_point=_vector.entry_point("CartPole-v0"),
    max_episode_steps=200,
    reward_threshold=195.0,
)
register(
    id="CartPole-v1",
    entry_point="fastgym.envs.classic_control.cartpole:CartPoleEnv",
    vector_entry_point=_vector.entry_point("CartPole-v1"),
    max_episode_steps=500,
    reward_threshold=475.0,
)
register(
    id="MountainCar-v0",
    entry_point="fastgym.envs.classic_control.mountain_car:MountainCarEnv",
    vector_entry_point=_vector.entry_point("MountainCar-v0"),
    max_episode_steps=200,
    reward_threshold=-110.0,
)
register(
    id="MountainCarContinuous-v0",
    entry_point="fastgym.envs.classic_control.continuous_mountain_car:Continuous_MountainCarEnv",
    vector_entry_point=_vector.entry_point("MountainCarContinuous-v0"),
    max_episode_steps=999,
    reward_threshold=90.0,
)
register(
    id="Pendulum-v1",
    entry_point="fastgym.envs.classic_control.pendulum:PendulumEnv",
    vector_entry_point=_vector.entry_point("Pendulum-v1"),
    max_episode_steps=200,
)
register(
    id="Acrobot-v1",
    entry_point="fastgym.envs.classic_control.acrobot:AcrobotEnv",
    vector_entry_point=_vector.entry_point("Acrobot-v1"),
    reward_threshold=-100.0,
    max_episode_steps=500,
)
# Toy text: FrozenLake and CliffWalking, with Gymnasium 1.4's ids, keywords and limits.
register(
    id="FrozenLake-v1",
    entry_point="fastgym.envs.toy_text.frozen_lake:FrozenLakeEnv",
    vector_entry_point=_vector.entry_point("FrozenLake-v1"),
    kwargs={"map_name": "4x4"},
    max_episode_steps=100,
    reward_threshold=0.70,
)
register(
    id="FrozenLake8x8-v1",
    entry_point="fastgym.envs.toy_text.frozen_lake:FrozenLakeEnv",
    vector_entry_point=_vector.entry_point("FrozenLake8x8-v1"),
    kwargs={"map_name": "8x8"},
    max_episode_steps=200,
    reward_threshold=0.85,
)
register(
    id="CliffWalking-v1",
    entry_point="fastgym.envs.toy_text.cliff_walking:CliffWalkingEnv",
    vector_entry_point=_vector.entry_point("CliffWalking-v1"),
)
register(
    id="CliffWalkingSlippery-v1",
    entry_point="fastgym.envs.toy_text.cliff_walking:CliffWalkingEnv",
    vector_entry_point=_vector.entry_point("CliffWalkingSlippery-v1"),
    kwargs={"is_slippery": True},
)
# Taxi: Gymnasium 1.4 registers only Taxi-v4 (its Taxi-v3 is deprecated).
register(
    id="Taxi-v4",
    entry_point="fastgym.envs.toy_text.taxi:TaxiEnv",
    vector_entry_point=_vector.entry_point("Taxi-v4"),
    reward_threshold=8,
    max_episode_steps=200,
)

__all__ = ["make", "make_vec", "register", "spec", "pprint_registry", "registry", "spaces", "error", "__version__"]
