"""fastgym's environments: Rust cores behind real ``gymnasium.Env`` classes."""

from fastgym.envs.toy_text import BlackjackEnv

__all__ = ["BlackjackEnv"]
