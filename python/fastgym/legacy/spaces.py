"""Gym 0.21's ``gym.spaces``: Gymnasium's spaces, printed and sampled as Gym 0.21 did.

``from fastgym.legacy import spaces`` is the old ``from gym import spaces`` with its import
renamed. Every class here *is* the Gymnasium space of the same name (a subclass): it passes
``isinstance(space, gymnasium.spaces.Box)``, compares equal to the Gymnasium space with the same
bounds, seeds, samples and checks membership with Gymnasium's code and random streams, and works
with Gymnasium's wrappers and utilities. What differs is what a lecture written for Gym 0.21
shows on screen:

- ``Box`` prints its lowest and highest bound, ``Box(-1.0, 1.0, (3,), float32)``, as Gym 0.21
  did (Gymnasium prints whole bound arrays: ``Box([ 0.  0. -1.], 1.0, (3,), float32)``).
- ``Discrete.sample()`` returns a Python ``int`` (``4``), as Gym 0.21 did, where Gymnasium
  returns ``np.int64(4)``; it is the same draw from the same generator.
- ``Dict`` prints ``Dict(key:space, ...)``, as Gym 0.21 did.

``Discrete``, ``MultiDiscrete``, ``MultiBinary`` and ``Tuple`` already print as they did then.
The spaces of ``fastgym.legacy.make`` envs are these classes (see :func:`from_gymnasium`).
"""

from __future__ import annotations

from typing import Any

from gymnasium import spaces as _gymnasium
from gymnasium.spaces import (
    Graph,
    GraphInstance,
    OneOf,
    Sequence,
    Space,
    Text,
    flatdim,
    flatten,
    flatten_space,
    unflatten,
    utils,  # Gym 0.21's layout: gym.spaces.utils.flatten and friends
)

__all__ = [
    "Space",
    "Box",
    "Discrete",
    "MultiDiscrete",
    "MultiBinary",
    "Tuple",
    "Dict",
    "Text",
    "Graph",
    "GraphInstance",
    "Sequence",
    "OneOf",
    "flatdim",
    "flatten_space",
    "flatten",
    "unflatten",
    "utils",
    "from_gymnasium",
]


class Box(_gymnasium.Box):
    """Gymnasium's ``Box``, printed as Gym 0.21 printed it: ``Box(low.min(), high.max(), shape,
    dtype)``, e.g. ``Box(-3.4028234663852886e+38, 3.4028234663852886e+38, (4,), float32)``."""

    def __repr__(self) -> str:
        if self.low.size == 0:  # no minimum to show
            return super().__repr__()
        # str.format of a NumPy float writes it as a Python float, as Gym 0.21's repr did
        return f"Box({self.low.min()}, {self.high.max()}, {self.shape}, {self.dtype})"


class Discrete(_gymnasium.Discrete):
    """Gymnasium's ``Discrete`` whose ``sample()`` returns a Python ``int``, as Gym 0.21's did."""

    def sample(self, mask: Any = None, probability: Any = None) -> Any:  # type: ignore[override]
        """Gymnasium's draw (same generator, same stream), as a Python ``int``."""
        return int(super().sample(mask=mask, probability=probability))


class MultiDiscrete(_gymnasium.MultiDiscrete):
    """Gymnasium's ``MultiDiscrete`` (it prints as Gym 0.21's did)."""


class MultiBinary(_gymnasium.MultiBinary):
    """Gymnasium's ``MultiBinary`` (it prints as Gym 0.21's did)."""


def _subspace_views(space: Any, convert) -> Any:
    """The subspaces of a Tuple or Dict, as Gym 0.21 views (cached while they stay the same)."""
    state = space.__dict__
    source = state["spaces"]
    cached = state.get("_legacy_views")
    if cached is None or cached[0] is not source:
        cached = (source, convert(source))
        state["_legacy_views"] = cached
    return cached[1]


class Tuple(_gymnasium.Tuple):
    """Gymnasium's ``Tuple``: ``Tuple(Discrete(32), Discrete(11), Discrete(2))``. Its subspaces
    are seen as the classes here, so they print and sample as Gym 0.21's did."""

    @property  # type: ignore[override]
    def spaces(self) -> tuple:
        return _subspace_views(self, lambda source: tuple(from_gymnasium(s) for s in source))

    @spaces.setter
    def spaces(self, value: Any) -> None:
        self.__dict__["spaces"] = value


class Dict(_gymnasium.Dict):
    """Gymnasium's ``Dict``, printed as Gym 0.21 printed it: ``Dict(key:space, ...)``."""

    @property  # type: ignore[override]
    def spaces(self) -> dict:
        return _subspace_views(self, lambda source: {key: from_gymnasium(s) for key, s in source.items()})

    @spaces.setter
    def spaces(self, value: Any) -> None:
        self.__dict__["spaces"] = value

    def __repr__(self) -> str:
        return "Dict(" + ", ".join(f"{key}:{space}" for key, space in self.spaces.items()) + ")"


_LEGACY: dict[type, type[Space]] = {
    _gymnasium.Box: Box,
    _gymnasium.Discrete: Discrete,
    _gymnasium.MultiDiscrete: MultiDiscrete,
    _gymnasium.MultiBinary: MultiBinary,
    _gymnasium.Tuple: Tuple,
    _gymnasium.Dict: Dict,
}


def from_gymnasium(space: Space) -> Space:
    """The Gym 0.21 view of a Gymnasium space: the same space, seen as the class here.

    The view shares all its state with ``space`` (bounds, random generator, seed), so
    seeding or sampling either is seeding or sampling the other, as Gym 0.21's
    ``env.action_space`` was the env's own space; only the printing (and ``Discrete``'s
    ``int`` samples) differ. Spaces of other classes (a Gymnasium ``Text``, a user's own
    subclass, or one already seen as Gym 0.21's) are returned unchanged.
    """
    legacy = _LEGACY.get(type(space))
    if legacy is None:
        return space
    view: Space = object.__new__(legacy)  # no __init__: the state is the original's
    view.__dict__ = space.__dict__  # one state, two ways of printing it
    return view
