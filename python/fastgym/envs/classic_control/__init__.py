"""Classic control: small continuous-state tasks from the RL literature."""

from typing import Any

from fastgym import envs as _envs


def __getattr__(name: str) -> Any:  # the env classes, found in this package's modules
    return _envs.family_attribute(__name__, name)


def __dir__() -> list[str]:
    return sorted(set(globals()) | {c.__name__ for c in _envs.declared(__name__)})
