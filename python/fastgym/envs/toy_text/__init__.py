"""Toy-text environments: small discrete tasks from the RL literature."""

from fastgym.envs.toy_text.blackjack import BlackjackEnv

__all__ = ["BlackjackEnv"]
