"""fastgym's environments: Rust cores behind real ``gymnasium.Env`` classes.

Nothing here, nor in the family packages (``classic_control``, ``toy_text``, ...), names an
env: a family is a subpackage of this one, an env module is a module of a family whose name
does not start with ``_``, and its envs are the classes it defines on ``CoreEnv``. Each such
class declares its ids (``_ids``), which ``import fastgym`` registers. The classes are found
on first use, so ``from fastgym.envs.classic_control import CartPoleEnv`` works as in
Gymnasium, and ``from fastgym.envs import CartPoleEnv`` too.
"""

from __future__ import annotations

import importlib
import pkgutil
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from fastgym.envs._base import CoreEnv

_found: dict[str, list[type[CoreEnv]]] = {}


def family_names() -> list[str]:
    """The env families (subpackages of ``fastgym.envs``), in name order."""
    return sorted(m.name for m in pkgutil.iter_modules(__path__) if m.ispkg and not m.name.startswith("_"))


def declared(package: str) -> list[type[CoreEnv]]:
    """The env classes of the family ``package`` (``"fastgym.envs.toy_text"``): the
    ``CoreEnv`` subclasses each of its public modules defines, by module name, then in the
    order the module defines them."""
    if package not in _found:
        from fastgym.envs._base import CoreEnv

        family = importlib.import_module(package)
        classes: list[type[CoreEnv]] = []
        for info in sorted(pkgutil.iter_modules(family.__path__), key=lambda m: m.name):
            if info.name.startswith("_") or info.ispkg:
                continue
            module = importlib.import_module(f"{package}.{info.name}")
            classes += [
                c
                for c in vars(module).values()
                if isinstance(c, type) and issubclass(c, CoreEnv) and c.__module__ == module.__name__
            ]
        _found[package] = classes
    return _found[package]


def env_classes() -> list[type[CoreEnv]]:
    """Every env class of every family, family by family."""
    return [c for family in family_names() for c in declared(f"{__name__}.{family}")]


def family_attribute(package: str, name: str) -> Any:
    """The env class ``name`` of the family ``package`` (a family's ``__getattr__``)."""
    for c in declared(package):
        if c.__name__ == name:
            return c
    if name == "__all__":
        return [c.__name__ for c in declared(package)]
    raise AttributeError(f"module {package!r} has no attribute {name!r}")


def __getattr__(name: str) -> Any:
    for c in env_classes():
        if c.__name__ == name:
            return c
    if name == "__all__":
        return [c.__name__ for c in env_classes()]
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | {c.__name__ for c in env_classes()})
