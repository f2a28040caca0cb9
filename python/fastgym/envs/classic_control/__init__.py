"""Classic control: small continuous-state tasks from the RL literature."""

from fastgym.envs.classic_control.acrobot import AcrobotEnv
from fastgym.envs.classic_control.cartpole import CartPoleEnv
from fastgym.envs.classic_control.continuous_mountain_car import Continuous_MountainCarEnv
from fastgym.envs.classic_control.mountain_car import MountainCarEnv
from fastgym.envs.classic_control.pendulum import PendulumEnv

__all__ = ["AcrobotEnv", "CartPoleEnv", "Continuous_MountainCarEnv", "MountainCarEnv", "PendulumEnv"]
