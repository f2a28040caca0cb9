"""Toy-text environments: small discrete tasks from the RL literature."""

from fastgym.envs.toy_text.blackjack import BlackjackEnv
from fastgym.envs.toy_text.cliff_walking import CliffWalkingEnv
from fastgym.envs.toy_text.frozen_lake import FrozenLakeEnv
from fastgym.envs.toy_text.infinite_variance import InfiniteVarianceEnv
from fastgym.envs.toy_text.taxi import TaxiEnv

__all__ = ["BlackjackEnv", "CliffWalkingEnv", "FrozenLakeEnv", "InfiniteVarianceEnv", "TaxiEnv"]
