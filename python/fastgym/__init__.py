"""fastgym: Gymnasium's environments, exact and fast, with the tabular algorithms and the
pictures a course on them needs.

>>> import fastgym
>>> env = fastgym.make("Blackjack-v1")
>>> obs, info = env.reset(seed=0)
"""

from fastgym import _core, error, spaces
from fastgym.registration import make, pprint_registry, register, registry, spec

__version__ = _core.__version__

# The ids, time limits, thresholds and default keywords are Gymnasium 1.4's.
register(
    id="Blackjack-v1",
    entry_point="fastgym.envs.toy_text.blackjack:BlackjackEnv",
    kwargs={"sab": True, "natural": False},
)
register(
    id="CartPole-v0",
    entry_point="fastgym.envs.classic_control.cartpole:CartPoleEnv",
    max_episode_steps=200,
    reward_threshold=195.0,
)
register(
    id="CartPole-v1",
    entry_point="fastgym.envs.classic_control.cartpole:CartPoleEnv",
    max_episode_steps=500,
    reward_threshold=475.0,
)
register(
    id="MountainCar-v0",
    entry_point="fastgym.envs.classic_control.mountain_car:MountainCarEnv",
    max_episode_steps=200,
    reward_threshold=-110.0,
)
register(
    id="MountainCarContinuous-v0",
    entry_point="fastgym.envs.classic_control.continuous_mountain_car:Continuous_MountainCarEnv",
    max_episode_steps=999,
    reward_threshold=90.0,
)
register(
    id="Pendulum-v1",
    entry_point="fastgym.envs.classic_control.pendulum:PendulumEnv",
    max_episode_steps=200,
)
register(
    id="Acrobot-v1",
    entry_point="fastgym.envs.classic_control.acrobot:AcrobotEnv",
    reward_threshold=-100.0,
    max_episode_steps=500,
)

__all__ = ["make", "register", "spec", "pprint_registry", "registry", "spaces", "error", "__version__"]
