"""fastgym: Gymnasium's environments, exact and fast, with the tabular algorithms and the
pictures a course on them needs.

>>> import fastgym
>>> env = fastgym.make("Blackjack-v1")
>>> obs, info = env.reset(seed=0)
"""

import importlib as _importlib
from typing import TYPE_CHECKING

import gymnasium as _gymnasium
from gymnasium.envs.registration import EnvSpec as _EnvSpec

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


def _register_own(id: str, entry_point: str, batch: bool = False, **kwargs) -> None:
    """Registers one of fastgym's envs, as ``register`` does, with its vector entry point
    (``batch``: the core batch, ``FastVectorEnv``) in fastgym's registry; its ``fastgym/``
    twin in Gymnasium's registry has one only where Gymnasium's own id has one, so that
    ``gymnasium.make_vec`` vectorizes both ids the same way by default (sync for all but
    CartPole), and takes the same arguments (``vector_kwargs``, ``wrappers``)."""
    own = _vector.entry_point(id) if batch else None
    theirs = _gymnasium.registry.get(id)
    twin = _vector.entry_point(f"fastgym/{id}") if batch and theirs and theirs.vector_entry_point else None
    registry[id] = _EnvSpec(id=id, entry_point=entry_point, vector_entry_point=own, **kwargs)
    _gymnasium.register(id=f"fastgym/{id}", entry_point=entry_point, vector_entry_point=twin, **kwargs)


# The ids, time limits, thresholds and default keywords are Gymnasium 1.4's.
_register_own(
    id="Blackjack-v1",
    entry_point="fastgym.envs.toy_text.blackjack:BlackjackEnv",
    batch=True,
    kwargs={"sab": True, "natural": False},
)
# fastgym's own: the one-state MDP of Sutton & Barto's Example 5.5 (no time limit).
_register_own(
    id="InfiniteVariance-v0",
    entry_point="fastgym.envs.toy_text.infinite_variance:InfiniteVarianceEnv",
)
_register_own(
    id="CartPole-v0",
    entry_point="fastgym.envs.classic_control.cartpole:CartPoleEnv",
    batch=True,
    max_episode_steps=200,
    reward_threshold=195.0,
)
_register_own(
    id="CartPole-v1",
    entry_point="fastgym.envs.classic_control.cartpole:CartPoleEnv",
    batch=True,
    max_episode_steps=500,
    reward_threshold=475.0,
)
_register_own(
    id="MountainCar-v0",
    entry_point="fastgym.envs.classic_control.mountain_car:MountainCarEnv",
    batch=True,
    max_episode_steps=200,
    reward_threshold=-110.0,
)
_register_own(
    id="MountainCarContinuous-v0",
    entry_point="fastgym.envs.classic_control.continuous_mountain_car:Continuous_MountainCarEnv",
    batch=True,
    max_episode_steps=999,
    reward_threshold=90.0,
)
_register_own(
    id="Pendulum-v1",
    entry_point="fastgym.envs.classic_control.pendulum:PendulumEnv",
    batch=True,
    max_episode_steps=200,
)
_register_own(
    id="Acrobot-v1",
    entry_point="fastgym.envs.classic_control.acrobot:AcrobotEnv",
    batch=True,
    reward_threshold=-100.0,
    max_episode_steps=500,
)
# Toy text: FrozenLake and CliffWalking, with Gymnasium 1.4's ids, keywords and limits.
_register_own(
    id="FrozenLake-v1",
    entry_point="fastgym.envs.toy_text.frozen_lake:FrozenLakeEnv",
    batch=True,
    kwargs={"map_name": "4x4"},
    max_episode_steps=100,
    reward_threshold=0.70,
)
_register_own(
    id="FrozenLake8x8-v1",
    entry_point="fastgym.envs.toy_text.frozen_lake:FrozenLakeEnv",
    batch=True,
    kwargs={"map_name": "8x8"},
    max_episode_steps=200,
    reward_threshold=0.85,
)
_register_own(
    id="CliffWalking-v1",
    entry_point="fastgym.envs.toy_text.cliff_walking:CliffWalkingEnv",
    batch=True,
)
_register_own(
    id="CliffWalkingSlippery-v1",
    entry_point="fastgym.envs.toy_text.cliff_walking:CliffWalkingEnv",
    batch=True,
    kwargs={"is_slippery": True},
)
# Taxi: Gymnasium 1.4 registers only Taxi-v4 (its Taxi-v3 is deprecated).
_register_own(
    id="Taxi-v4",
    entry_point="fastgym.envs.toy_text.taxi:TaxiEnv",
    batch=True,
    reward_threshold=8,
    max_episode_steps=200,
)
# Box2D: on fastgym's port of Box2D 2.3 (Gymnasium's LunarLanderContinuous-v3 is LunarLander-v3
# with continuous=True).
_register_own(
    id="LunarLander-v3",
    entry_point="fastgym.envs.box2d.lunar_lander:LunarLander",
    batch=True,
    max_episode_steps=1000,
    reward_threshold=200,
)
_register_own(
    id="LunarLanderContinuous-v3",
    entry_point="fastgym.envs.box2d.lunar_lander:LunarLander",
    batch=True,
    kwargs={"continuous": True},
    max_episode_steps=1000,
    reward_threshold=200,
)

__all__ = ["make", "make_vec", "register", "spec", "pprint_registry", "registry", "spaces", "error", "__version__"]
