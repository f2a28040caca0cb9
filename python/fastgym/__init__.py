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

from fastgym import _core, atari, error, registration, spaces  # noqa: F401 (atari: its ids register on import)
from fastgym import envs as _envs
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
    ``gymnasium.make_vec`` vectorizes both ids the same way by default (sync where Gymnasium's
    id has no vector entry point), and takes the same arguments (``vector_kwargs``, ``wrappers``)."""
    own = _vector.entry_point(id) if batch else None
    theirs = _gymnasium.registry.get(id)
    twin = _vector.entry_point(f"fastgym/{id}") if batch and theirs and theirs.vector_entry_point else None
    registry[id] = _EnvSpec(id=id, entry_point=entry_point, vector_entry_point=own, **kwargs)
    _gymnasium.register(id=f"fastgym/{id}", entry_point=entry_point, vector_entry_point=twin, **kwargs)


# Every env declares its ids (``_ids``: Gymnasium 1.4's, with their time limits, thresholds
# and default keywords), the ids Gymnasium retired for them (``_renamed``) and Gym 0.21's
# (``_legacy_ids``); ``fastgym.envs`` finds the envs, so nothing here names one.
def _register_envs() -> None:
    for cls in _envs.env_classes():
        for env_id, settings in cls._ids.items():
            _register_own(env_id, f"{cls.__module__}:{cls.__name__}", **settings)
        registration._OLD_IDS.update(cls._renamed)
        registration._LEGACY_IDS.update(cls._legacy_ids)


_register_envs()

__all__ = ["make", "make_vec", "register", "spec", "pprint_registry", "registry", "spaces", "error", "__version__"]
