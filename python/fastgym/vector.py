"""Vector envs: N copies of a fastgym env stepped in one call into the extension.

``fastgym.make_vec(id, num_envs)`` gives a real ``gymnasium.vector.VectorEnv`` whose
sub-envs live in the Rust core (``fastgym._core.VecCore``): one call steps them all with the
interpreter lock released, across threads when the batch is large. Its results equal, bit
for bit, those of ``gymnasium.make_vec(id, num_envs, vectorization_mode="sync")``: sub-env
``i`` is seeded with ``seed + i``, each sub-env has the spec's time limit, and infos,
autoreset (``AutoresetMode.NEXT_STEP``, ``SAME_STEP``, ``DISABLED``) and final observations
are ``SyncVectorEnv``'s.

Envs with a batch in the core: CartPole-v0/v1, MountainCar-v0, Acrobot-v1, FrozenLake-v1,
FrozenLake8x8-v1, CliffWalking-v1, CliffWalkingSlippery-v1, Taxi-v4. Any other env (and
render modes other than CartPole's ``rgb_array``) is vectorized with Gymnasium's own
``SyncVectorEnv`` over fastgym's single envs.
"""

from __future__ import annotations

import functools

from typing import Any

import gymnasium
import numpy as np
from gymnasium.vector import AutoresetMode, SyncVectorEnv, VectorEnv
from gymnasium.vector.utils import batch_space

from fastgym import _core
from fastgym.envs._base import seed_bytes
from fastgym.registration import NAMESPACE, spec as _spec

__all__ = ["make_vec", "FastVectorEnv", "entry_point"]

_MODE_NAMES = {
    AutoresetMode.NEXT_STEP: "next_step",
    AutoresetMode.SAME_STEP: "same_step",
    AutoresetMode.DISABLED: "disabled",
}
_BOUNDED = ("CartPoleCore", "MountainCarCore", "AcrobotCore")
_CARTPOLE_PARAMS = (
    "gravity", "masscart", "masspole", "total_mass", "length", "polemass_length",
    "force_mag", "tau", "theta_threshold_radians", "x_threshold",
)


def _mode(value: Any) -> AutoresetMode:
    return value if isinstance(value, AutoresetMode) else AutoresetMode(value)


def _core_batchable(env: gymnasium.Env) -> bool:
    """Whether the core has a batch for this (single) env as made."""
    base = env.unwrapped
    name = type(getattr(base, "_core", None)).__name__
    if name not in ("CartPoleCore", "MountainCarCore", "AcrobotCore", "FrozenLakeCore", "CliffWalkingCore", "TaxiCore"):
        return False
    if env.render_mode not in (None, "rgb_array") or (env.render_mode == "rgb_array" and name != "CartPoleCore"):
        return False
    if name == "FrozenLakeCore":
        # Infos carry the success rate object as given: only floats batch exactly.
        rate = (env.spec.kwargs if env.spec else {}).get("success_rate", 1.0 / 3.0)
        if type(rate) is not float:
            return False
    if name == "TaxiCore" and getattr(base, "fickle_passenger", False) is not False:
        return True
    return True


class FastVectorEnv(VectorEnv):
    """``num_envs`` copies of the fastgym env ``id`` stepped together in the Rust core.

    Args:
        id: a fastgym id (``"CartPole-v1"``; the ``fastgym/`` prefix is optional).
        num_envs: the number of sub-envs.
        autoreset_mode: ``AutoresetMode.NEXT_STEP`` (default), ``SAME_STEP`` or ``DISABLED``
            (then reset ended sub-envs with ``reset(options={"reset_mask": mask})``).
        max_episode_steps: each sub-env's time limit (default: the spec's).
        render_mode: None, or ``"rgb_array"`` for CartPole.
        **env_kwargs: the env's own keywords, as ``fastgym.make`` takes them.
    """

    def __init__(
        self,
        id: str,
        num_envs: int = 1,
        autoreset_mode: str | AutoresetMode = AutoresetMode.NEXT_STEP,
        max_episode_steps: int | None = None,
        render_mode: str | None = None,
        **env_kwargs: Any,
    ):
        key = id[len(NAMESPACE) + 1 :] if id.startswith(NAMESPACE + "/") else id
        _spec(key)  # clear errors for unknown ids
        if not isinstance(num_envs, int) or num_envs < 1:
            raise ValueError(f"num_envs must be a positive int, got {num_envs!r}")
        make_kwargs = dict(env_kwargs)
        if max_episode_steps is not None:
            make_kwargs["max_episode_steps"] = max_episode_steps
        self._template = gymnasium.make(f"{NAMESPACE}/{key}", render_mode=render_mode, **make_kwargs)
        if not _core_batchable(self._template):
            self._template.close()
            raise TypeError(f"fastgym has no core batch for {key} with these arguments; use make_vec, which falls back to SyncVectorEnv")
        base = self._template.unwrapped
        self._kind = type(base._core).__name__
        self.autoreset_mode = _mode(autoreset_mode)
        self.num_envs = num_envs
        self.render_mode = render_mode
        self.metadata = dict(base.metadata)
        self.metadata["autoreset_mode"] = self.autoreset_mode
        self.single_observation_space = base.observation_space
        self.single_action_space = base.action_space
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self._limit = self._template.spec.max_episode_steps if self._template.spec else None
        self._core = _core.VecCore(base._core, num_envs, _MODE_NAMES[self.autoreset_mode], self._limit)
        self._np_random_seeds: list[int | None] = [None] * num_envs
        self._reset_once = False

    # -- reset -------------------------------------------------------------------------
    def reset(self, *, seed: int | list[int | None] | None = None, options: dict[str, Any] | None = None):
        """Resets every sub-env (or those of ``options["reset_mask"]``); sub-env ``i`` is
        seeded with ``seed + i``, or ``seed[i]`` for a list of seeds."""
        n = self.num_envs
        if seed is None:
            seeds = [None] * n
        elif isinstance(seed, int) and not isinstance(seed, bool):
            seeds = [seed + i for i in range(n)]
        else:
            seeds = list(seed)
        if len(seeds) != n:
            raise ValueError(
                f"If seeds are passed as a list the length must match num_envs={n} but got length={len(seeds)}."
            )
        options = dict(options) if options else {}
        mask = None
        if "reset_mask" in options:
            mask = options.pop("reset_mask")
            if not isinstance(mask, np.ndarray):
                raise TypeError(f"`options['reset_mask']` must be a numpy array, got {type(mask)}")
            if mask.shape != (n,):
                raise ValueError(f"`options['reset_mask']` must have shape `({n},)`, got {mask.shape}")
            if mask.dtype != np.bool_:
                raise TypeError(f"`options['reset_mask']` must have `dtype=np.bool_`, got {mask.dtype}")
            if not np.any(mask):
                raise ValueError(
                    f"`options['reset_mask']` must contain a boolean array with at least one True value, got reset_mask={mask}"
                )
        bounds = None
        if self._kind in _BOUNDED and options and ("low" in options or "high" in options):
            bounds = self._bounds(options)
        elif self._kind in _BOUNDED:
            bounds = None
        byte_seeds = [None if s is None else seed_bytes(s) for s in seeds]
        mask_list = None if mask is None else [bool(m) for m in mask]
        entropy = self._core.seed(byte_seeds, mask_list)
        for i in range(n):
            if mask_list is not None and not mask_list[i]:
                continue
            if seeds[i] is not None:
                self._np_random_seeds[i] = seeds[i]
            elif entropy[i] is not None:
                self._np_random_seeds[i] = entropy[i]
        obs = self._core.reset(mask_list, bounds)
        self._reset_once = True
        sel = np.ones(n, dtype=np.bool_) if mask is None else mask.copy()
        infos = self._infos(sel, np.ones(n, dtype=np.bool_), final=False)
        return obs, infos

    def _bounds(self, options: dict) -> tuple[float, float]:
        from gymnasium.envs.classic_control import utils

        defaults = {"CartPoleCore": (-0.05, 0.05), "MountainCarCore": (-0.6, -0.4), "AcrobotCore": (-0.1, 0.1)}
        low, high = utils.maybe_parse_reset_bounds(options, *defaults[self._kind])
        low, high = float(low), float(high)
        if not np.isfinite(high - low):
            raise OverflowError(f"high - low range exceeds valid bounds (reset options low={low}, high={high})")
        return low, high

    # -- step --------------------------------------------------------------------------
    def step(self, actions):
        """Steps every sub-env; returns ``(obs, rewards, terminations, truncations, infos)``."""
        if not self._reset_once:
            raise gymnasium.error.ResetNeeded("Cannot call `env.step()` before calling `env.reset()`")
        obs, rewards, terminated, truncated = self._core.step(actions)
        n = self.num_envs
        from_reset = self._core.info_from_reset()
        infos = self._infos(np.ones(n, dtype=np.bool_), from_reset, final=False)
        if self.autoreset_mode == AutoresetMode.SAME_STEP:
            ended = terminated | truncated
            if ended.any():
                infos = self._final_infos(infos, ended)
        return obs, rewards, terminated, truncated, infos

    def _infos(self, sel: np.ndarray, from_reset: np.ndarray, final: bool) -> dict[str, Any]:
        """The infos ``SyncVectorEnv._add_info`` gathers from the sub-envs in ``sel``."""
        kind = self._kind
        if kind in _BOUNDED or not sel.any():
            return {}
        n = self.num_envs
        prob = self._core.info_prob(final)
        if kind in ("FrozenLakeCore", "CliffWalkingCore"):
            present = sel
            first = int(np.argmax(present))
            # The first sub-env's value sets the array's type: a reset's prob is the int 1.
            dtype = np.int64 if from_reset[first] else np.float64
            values = np.zeros(n, dtype=dtype)
            values[present] = prob[present].astype(dtype)
            return {"prob": values, "_prob": present.copy()}
        # Taxi
        present = sel
        values = np.zeros(n, dtype=np.float64)
        values[present] = prob[present]
        masks = np.zeros((n, 6), dtype=np.int8)
        masks[present] = self._core.info_action_mask(final)[present]
        return {"prob": values, "_prob": present.copy(), "action_mask": masks, "_action_mask": present.copy()}

    def _final_infos(self, infos: dict[str, Any], ended: np.ndarray) -> dict[str, Any]:
        final = self._core.final_obs()
        final_obs = np.full(self.num_envs, fill_value=None, dtype=object)
        for i in np.flatnonzero(ended):
            final_obs[i] = final[i].copy() if final.ndim > 1 else int(final[i])
        final_info = self._infos(ended, np.zeros(self.num_envs, dtype=np.bool_), final=True)
        out = {"final_obs": final_obs, "_final_obs": ended.copy(), "final_info": final_info, "_final_info": ended.copy()}
        if ended[0]:
            out.update(infos)
            return out
        infos.update(out)
        return infos

    # -- the rest of VectorEnv ---------------------------------------------------------
    def render(self) -> tuple[Any, ...] | None:
        """The sub-envs' frames, as ``SyncVectorEnv.render`` gives them."""
        if self.render_mode is None:
            frame = self._template.render()  # Gymnasium's warning, once
            return tuple(frame for _ in range(self.num_envs))
        base = self._template.unwrapped
        frames = []
        for pos in self._core.cartpole_positions():
            if pos is None:
                frames.append(None)
            else:
                frames.append(_core.render_cartpole(pos[0], pos[1], base.x_threshold, base.length))
        return tuple(frames)

    def call(self, name: str, *args: Any, **kwargs: Any) -> tuple[Any, ...]:
        """Calls ``name`` on every sub-env. Attributes and methods that do not depend on a
        sub-env's state (spaces, parameters, ``render``) are supported; other methods are
        not, as the sub-envs live in the core."""
        if name == "render":
            return self.render() or ()
        if name == "np_random_seed":
            return tuple(self._np_random_seeds)
        value = self._template.get_wrapper_attr(name)
        if callable(value):
            raise NotImplementedError(
                f"call({name!r}): the sub-envs of fastgym's vector env live in the core; use "
                "make_vec(..., vectorization_mode='sync') for arbitrary methods"
            )
        return tuple(value for _ in range(self.num_envs))

    def get_attr(self, name: str) -> tuple[Any, ...]:
        """An attribute of every sub-env (see ``call``)."""
        return self.call(name)

    def set_attr(self, name: str, values: Any) -> None:
        """Sets an attribute of the sub-envs; supported: CartPole's physical parameters,
        one value for all sub-envs."""
        if not isinstance(values, (list, tuple)):
            values = [values for _ in range(self.num_envs)]
        if len(values) != self.num_envs:
            raise ValueError(
                "Values must be a list or tuple with length equal to the number of environments. "
                f"Got `{len(values)}` values for {self.num_envs} environments."
            )
        if self._kind == "CartPoleCore" and name in _CARTPOLE_PARAMS and all(v == values[0] for v in values):
            self._core.cartpole_set_param(name, float(values[0]))
            self._template.set_wrapper_attr(name, values[0])
            return
        raise NotImplementedError(
            f"set_attr({name!r}): fastgym's core batch supports CartPole's parameters (one value for all "
            "sub-envs); use make_vec(..., vectorization_mode='sync') for others"
        )

    def close_extras(self, **kwargs: Any) -> None:
        self._template.close()


def make_vec(
    id: str,
    num_envs: int = 1,
    vectorization_mode: str | None = None,
    vector_kwargs: dict[str, Any] | None = None,
    **env_kwargs: Any,
) -> VectorEnv:
    """``num_envs`` copies of the fastgym env ``id`` as a ``gymnasium.vector.VectorEnv``.

    ``vectorization_mode`` None or ``"vector_entry_point"`` gives fastgym's core batch
    (``FastVectorEnv``) where the core has one, else Gymnasium's ``SyncVectorEnv``;
    ``"sync"`` and ``"async"`` give Gymnasium's. ``vector_kwargs`` may hold
    ``autoreset_mode`` (and, for Gymnasium's modes, their other arguments).
    """
    key = id[len(NAMESPACE) + 1 :] if id.startswith(NAMESPACE + "/") else id
    vector_kwargs = dict(vector_kwargs or {})
    from fastgym import atari

    if atari.is_atari_id(key) and vectorization_mode in (None, "vector_entry_point"):
        # ale-py's own multithreaded engine (with its built-in preprocessing).
        return atari.make_vec(key, num_envs, **vector_kwargs, **env_kwargs)
    _spec(key)
    if vectorization_mode in (None, "vector_entry_point"):
        unknown = set(vector_kwargs) - {"autoreset_mode"}
        if unknown:
            raise TypeError(f"fastgym's vector env takes only autoreset_mode in vector_kwargs, got {sorted(unknown)}")
        try:
            return FastVectorEnv(key, num_envs, **vector_kwargs, **env_kwargs)
        except TypeError as e:
            if "no core batch" not in str(e) or vectorization_mode == "vector_entry_point":
                raise
        vectorization_mode = "sync"
    return gymnasium.make_vec(
        f"{NAMESPACE}/{key}", num_envs, vectorization_mode=vectorization_mode, vector_kwargs=vector_kwargs, **env_kwargs
    )


def entry_point(id: str):
    """The ``vector_entry_point`` of the spec ``id``: what ``gymnasium.make_vec(...,
    vectorization_mode="vector_entry_point")`` calls."""

    # A partial of the class (not a closure) so that specs, and envs holding them, pickle.
    return functools.partial(FastVectorEnv, id)
