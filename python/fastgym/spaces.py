"""Gymnasium's spaces, under fastgym's name: ``from fastgym import spaces``."""

from gymnasium.spaces import *  # noqa: F401,F403
from gymnasium.spaces import __all__  # noqa: F401
