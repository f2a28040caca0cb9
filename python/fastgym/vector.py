"""Vector envs: N copies of a fastgym env stepped in one call into the extension.

``fastgym.make_vec(id, num_envs)`` gives a real ``gymnasium.vector.VectorEnv`` whose
sub-envs live in the Rust core (the env's batch class, ``fastgym._core.<Name>Batch``): one call steps them all with the
interpreter lock released, across threads when the batch is large. Its results equal, bit
for bit, those of ``gymnasium.make_vec(id, num_envs, vectorization_mode="sync")``: sub-env
``i`` is seeded with ``seed + i``, each sub-env has the spec's time limit, and infos,
autoreset (``AutoresetMode.NEXT_STEP``, ``SAME_STEP``, ``DISABLED``) and final observations
are ``SyncVectorEnv``'s; so are ``call``, ``get_attr`` and ``set_attr`` (see
``FastVectorEnv``).

Every env of fastgym's own (each one's core has a batch class) is batched in the core, with
render modes None, ``rgb_array`` (the frames drawn by the batch) and ``ansi``. Any other env
(Atari's), and any other render mode (``"human"``, ``"rgb_array_list"``), is vectorized with
Gymnasium's own ``SyncVectorEnv`` over fastgym's single envs.

Through Gymnasium: fastgym's specs (``fastgym.spec(id)``) have the core batch as their
``vector_entry_point``; the ``fastgym/`` ids registered with Gymnasium have one only where
Gymnasium's own id has one (CartPole-v0/v1), so that ``gymnasium.make_vec("fastgym/<id>", ...)``
defaults to the mode it defaults to for ``<id>`` and takes the same ``vector_kwargs`` and
``wrappers``. The vector entry point gives the sync env where the core has no batch for the
arguments (``render_mode="rgb_array_list"``, say), as ``make_vec`` does.
"""

from __future__ import annotations

import copy
import functools
import numbers
from collections.abc import Callable, Sequence
from typing import Any, Literal

import gymnasium
import numpy as np
from gymnasium.envs.registration import EnvSpec
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space
from gymnasium.wrappers import OrderEnforcing, PassiveEnvChecker, TimeLimit

from fastgym.envs._base import seed_bytes
from fastgym.error import ConcurrentUse, InvalidAction
from fastgym.registration import NAMESPACE, check_keywords
from fastgym.registration import spec as _spec

__all__ = ["make_vec", "FastVectorEnv", "entry_point"]

_MODE_NAMES: dict[AutoresetMode, Literal["next_step", "same_step", "disabled"]] = {
    AutoresetMode.NEXT_STEP: "next_step",
    AutoresetMode.SAME_STEP: "same_step",
    AutoresetMode.DISABLED: "disabled",
}
#: What an invalid action's error adds: the state it leaves the sub-envs in.
_NOTHING_STEPPED = (
    "No sub-env was stepped: the vector env checks every action before it steps any "
    "(Gymnasium's SyncVectorEnv steps the sub-envs before the bad one, then raises)"
)


class _NoCoreBatch(TypeError):
    """The core has no batch for the env as asked (``make_vec`` and the vector entry points
    then give ``SyncVectorEnv``)."""


def _mode(value: Any) -> AutoresetMode:
    return value if isinstance(value, AutoresetMode) else AutoresetMode(value)


def _core_batchable(env: gymnasium.Env) -> bool:
    """Whether the core has a batch for this (single) env as made."""
    if not hasattr(getattr(env.unwrapped, "_core", None), "batch"):  # (the generic core classes)
        return False
    if env.render_mode not in (None, "rgb_array", "ansi"):
        return False  # a window per sub-env: Gymnasium's SyncVectorEnv over fastgym's envs
    return True


def _named_spec(id: str) -> EnvSpec:
    """The spec of ``id`` as named: fastgym's for a plain id (``"CartPole-v1"``), Gymnasium's
    twin of it for a ``fastgym/`` id; the two differ only in their id."""
    key = id[len(NAMESPACE) + 1 :] if id.startswith(NAMESPACE + "/") else id
    own = _spec(key)  # clear errors for unknown ids
    return gymnasium.registry.get(id, own) if key != id else own


#: What pyo3 says when an object is entered while another thread is inside it.
_BORROWED = ("Already borrowed", "Already mutably borrowed")


def _in_use(env: Any, error: RuntimeError) -> Exception:
    """``error``, or, where it is pyo3's borrow error, the plain-words error to raise instead."""
    if str(error) not in _BORROWED:
        return error
    return ConcurrentUse(
        f"{type(env).__name__} is in use by another thread: an env is not to be used from two threads at "
        "once (give each thread its own env, or hold a lock around each call)"
    )


def _one_thread(method: Callable[..., Any]) -> Callable[..., Any]:
    """``method``, raising ``ConcurrentUse`` when another thread is inside the env's core."""

    @functools.wraps(method)
    def guarded(self: Any, *args: Any, **kwargs: Any) -> Any:
        try:
            return method(self, *args, **kwargs)
        except RuntimeError as e:
            error = _in_use(self, e)
            if error is e:
                raise
            raise error from None

    return guarded


def _base(env: gymnasium.Env) -> Any:
    """The fastgym env under ``env``'s wrappers, with its core and seed attributes."""
    return env.unwrapped


def _wrappers(env: gymnasium.Env):
    """The wrappers around ``env.unwrapped``, outermost first."""
    while isinstance(env, gymnasium.Wrapper):
        yield env
        env = env.env


class FastVectorEnv(VectorEnv):
    """``num_envs`` copies of the fastgym env ``id`` stepped together in the Rust core.

    Args:
        id: a fastgym id: ``"CartPole-v1"`` makes the sub-envs from fastgym's spec, as
            ``fastgym.make`` does; ``"fastgym/CartPole-v1"`` from the one registered with
            Gymnasium, as ``gymnasium.make`` does (the sub-envs' ``spec`` is that spec).
        num_envs: the number of sub-envs.
        autoreset_mode: ``AutoresetMode.NEXT_STEP`` (default), ``SAME_STEP`` or ``DISABLED``
            (then reset ended sub-envs with ``reset(options={"reset_mask": mask})``).
        max_episode_steps: each sub-env's time limit (default: the spec's).
        render_mode: None, ``"rgb_array"``, or ``"ansi"`` for the envs that draw text
            (for any other mode, ``make_vec`` and the vector entry points give Gymnasium's
            ``SyncVectorEnv``, with a window per sub-env for ``"human"``).
        **env_kwargs: the env's own keywords, as ``fastgym.make`` takes them.

    Everything equals ``gymnasium.make_vec(id, num_envs, vectorization_mode="sync")`` (the
    same ``SyncVectorEnv`` over ``fastgym.make``'s envs) bit for bit, including:

    - **Box actions** (MountainCarContinuous, Pendulum): an array of shape ``(num_envs, 1)``
      of float32, float64 or integer dtype; sub-env ``i`` gets row ``i`` with the array's
      dtype, which decides the precision of its step as it does in Gymnasium (a float32
      action keeps float32 arithmetic). A list of rows is read row by row, as the single
      env reads each. Out-of-range values are clipped by the envs; NaN or infinite values,
      other shapes and dtypes raise ``fastgym.error.InvalidAction`` naming the sub-env,
      before any sub-env is stepped (fastgym's single envs refuse them too, so the sync env
      over them would raise on that sub-env, having stepped those before it). So does an
      invalid Discrete action; the error says that no sub-env was stepped.
    - **state** and **prev_done**, the attributes of Gymnasium's ``CartPoleVectorEnv``:
      the sub-envs' states as columns, and which sub-envs ended on their last step.
    - **Threads**: an env is not to be used from two threads at once; a call while another
      thread is inside the env raises ``fastgym.error.ConcurrentUse`` (a ``RuntimeError``).
    - **call, get_attr, set_attr** work as ``SyncVectorEnv``'s, on every attribute and
      method: each sub-env is put, whole, into a real single env made as ``fastgym.make``
      makes it (its state, generator, parameters, what the env keeps besides such as toy
      text's ``lastaction``, its ``np_random_seed``, and its ``TimeLimit`` and
      ``OrderEnforcing`` wrappers' counters); the attribute is read (called, if callable,
      with the arguments), or set with ``set_wrapper_attr``, there; and the single env is
      taken back into the batch. So ``get_attr("state")``, ``get_attr("np_random")`` or
      ``call("reset", seed=3)`` give what the sync env's sub-envs give. The single envs are
      made on first use (a fraction of a millisecond each) and kept, so that attributes
      set on them stay; a call then costs a few microseconds per sub-env. ``np_random``
      is a ``Generator`` in the sub-env's state at the time: drawing from it later does
      not change the sub-env.
    - **Parameters per sub-env**: ``set_attr("gravity", [9.8, 1.6, ...])`` gives each
      sub-env its own value. The parameters are a column of the core's batch, like the
      states: while all sub-envs share them, blocks of sub-envs are stepped side by side;
      otherwise each sub-env is stepped with its own (``_core.num_groups`` counts the
      distinct sets).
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
        env_spec: EnvSpec = _named_spec(id)
        key = env_spec.id[len(NAMESPACE) + 1 :] if env_spec.id.startswith(NAMESPACE + "/") else env_spec.id
        if isinstance(num_envs, bool) or not isinstance(num_envs, numbers.Integral) or num_envs < 1:
            raise ValueError(f"num_envs must be a positive int, got {num_envs!r}")
        num_envs = int(num_envs)
        make_kwargs = dict(env_kwargs)
        if max_episode_steps is not None:
            make_kwargs["max_episode_steps"] = max_episode_steps
        check_keywords(env_spec, {**make_kwargs, "render_mode": render_mode})
        # The sub-envs are made from the spec named (fastgym's, or the fastgym/ one Gymnasium
        # finds), so that their spec is the one a single env or the sync env made so has.
        if render_mode is not None:  # (unset, as gymnasium.make_vec leaves it, the spec does not name it)
            make_kwargs["render_mode"] = render_mode
        self._make_args: tuple[EnvSpec, dict[str, Any]] = (env_spec, make_kwargs)
        self._template: gymnasium.Env = gymnasium.make(self._make_args[0], **self._make_args[1])
        if not _core_batchable(self._template):
            self._template.close()
            raise _NoCoreBatch(
                f"fastgym has no core batch for {key} with these arguments; use make_vec, which falls back to SyncVectorEnv"
            )
        base = _base(self._template)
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
        mode = _MODE_NAMES[self.autoreset_mode]
        self._core: Any = base._core.batch(num_envs, mode, self._limit)
        self._np_random_seeds: list[int | None] = [None] * num_envs
        self._reset_once: bool = False
        self._singles: list[gymnasium.Env] | None = None

    @property
    def np_random_seed(self) -> tuple[int | None, ...]:  # type: ignore[override]  # SyncVectorEnv's type
        """Each sub-env's ``np_random_seed``, as ``SyncVectorEnv`` gives them (a sub-env
        never seeded is seeded from entropy by asking, as a single env is)."""
        if None in self._np_random_seeds:
            return tuple(self.get_attr("np_random_seed"))
        return tuple(self._np_random_seeds)

    # -- the attributes of Gymnasium's own vector envs (CartPoleVectorEnv) -----------------
    @property
    def state(self) -> np.ndarray | None:
        """The sub-envs' states as Gymnasium's ``CartPoleVectorEnv`` has them: a float64 array
        of shape ``(state size, num_envs)``, column ``i`` sub-env ``i``'s ``state``; None
        before the first reset. For the envs whose single env has a ``state`` (the classic
        control envs). A copy, read from the core batch in one call: assign a whole array of
        that shape to change the states."""
        self._check_has_state()
        return self._core.field_columns("state")

    @state.setter
    def state(self, value: Any) -> None:
        self._check_has_state()
        columns = np.asarray(value, dtype=np.float64)
        if columns.ndim != 2 or columns.shape[1] != self.num_envs:
            raise ValueError(
                f"state must be an array of shape (state size, num_envs={self.num_envs}), one column per "
                f"sub-env, as CartPoleVectorEnv's; got shape {columns.shape}"
            )
        self.set_attr("state", [columns[:, i].copy() for i in range(self.num_envs)])

    def _check_has_state(self) -> None:
        if not hasattr(type(_base(self._template)), "state"):
            raise AttributeError(f"{type(self).__name__} of {self._make_args[0].id} has no 'state': its env has none")

    @property
    def prev_done(self) -> np.ndarray:
        """Which sub-envs ended (terminated or truncated) on their last step, as Gymnasium's
        ``CartPoleVectorEnv`` keeps it: with ``NEXT_STEP`` autoreset, those the next step
        resets instead of stepping; with ``DISABLED``, those to reset before stepping them;
        with ``SAME_STEP``, none (they are reset in the step that ends them). All False
        before the first step and after a reset."""
        return self._core.ended()

    # -- reset -------------------------------------------------------------------------
    @_one_thread
    def reset(self, *, seed: int | list[int | None] | None = None, options: dict[str, Any] | None = None):
        """Resets every sub-env (or those of ``options["reset_mask"]``); sub-env ``i`` is
        seeded with ``seed + i``, or ``seed[i]`` for a list of seeds. The other options are
        the env's own (``low``/``high``, ``x_init``/``y_init``, Blackjack's ``state``),
        given to every sub-env reset."""
        n = self.num_envs
        seeds: list[int | None]
        if seed is None:
            seeds = [None] * n
        elif isinstance(seed, int):  # True is 1 and False 0, as SyncVectorEnv reads them
            seeds = [seed + i for i in range(n)]
        else:
            try:
                seeds = list(seed)
            except TypeError:
                raise TypeError(
                    f"seed must be an int, a list of {n} seeds (ints or None), or None; got {seed!r}"
                ) from None
        if len(seeds) != n:
            raise ValueError(
                f"If seeds are passed as a list the length must match num_envs={n} but got length={len(seeds)}."
            )
        mask = None
        if options is not None and "reset_mask" in options:
            # Taken out of the caller's dict, as SyncVectorEnv takes it (Gymnasium's vector
            # wrappers read the dict after the call).
            mask = options.pop("reset_mask")
        options = dict(options) if options else {}
        if mask is not None:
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
        core_options = _base(self._template)._core_options(options) if options else None
        self._core.check_reset(core_options)  # refuses before any sub-env is seeded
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
        obs = self._core.reset(mask_list, core_options)
        self._reset_once = True
        infos = self._infos(None if mask is None else mask.copy(), final=False)
        return obs, infos

    # -- step --------------------------------------------------------------------------
    def step(self, actions):
        """Steps every sub-env; returns ``(obs, rewards, terminations, truncations, infos)``."""
        if not self._reset_once:
            raise gymnasium.error.ResetNeeded("Cannot call `env.step()` before calling `env.reset()`")
        try:
            obs, rewards, terminated, truncated = self._core.step(actions)
        except InvalidAction as e:
            # Checked for every sub-env before any steps (SyncVectorEnv would have stepped
            # the sub-envs before the bad one): say so, where it cannot be missed.
            e.args = (f"{e.args[0] if e.args else e}. {_NOTHING_STEPPED}", *e.args[1:])
            raise
        except RuntimeError as e:
            error = _in_use(self, e)
            if error is e:
                raise
            raise error from None
        infos = self._infos(None, final=False)
        if self.autoreset_mode == AutoresetMode.SAME_STEP:
            ended = terminated | truncated
            if ended.any():
                infos = self._final_infos(infos, ended)
        return obs, rewards, terminated, truncated, infos

    def _infos(self, sel: np.ndarray | None, final: bool) -> dict[str, Any]:
        """The infos ``SyncVectorEnv._add_info`` gathers from the sub-envs in ``sel`` (None:
        all), built by the core from the env's info fields."""
        if not self._core.info_fields:  # the env's infos are empty dicts
            return {}
        return self._core.sync_infos(sel, final)

    def _final_infos(self, infos: dict[str, Any], ended: np.ndarray) -> dict[str, Any]:
        final = self._core.final_obs()
        final_obs = np.full(self.num_envs, fill_value=None, dtype=object)
        for i in np.flatnonzero(ended):
            if isinstance(final, tuple):  # a Tuple space: the single env's tuple of ints
                final_obs[i] = tuple(int(column[i]) for column in final)
            else:
                final_obs[i] = final[i].copy() if final.ndim > 1 else int(final[i])
        final_info = self._infos(ended, final=True)
        out = {
            "final_obs": final_obs,
            "_final_obs": ended.copy(),
            "final_info": final_info,
            "_final_info": ended.copy(),
        }
        if ended[0]:
            out.update(infos)
            return out
        infos.update(out)
        return infos

    # -- the sub-envs as single envs ---------------------------------------------------
    def _single_envs(self) -> list[gymnasium.Env]:
        """Every sub-env as a single env made as ``fastgym.make`` makes it, in the
        sub-env's current state. Give them back with ``_take_back`` once used."""
        if self._singles is None:
            self._singles = [gymnasium.make(self._make_args[0], **self._make_args[1]) for _ in range(self.num_envs)]
        singles = self._singles
        status = self._core.export([_base(env)._core for env in singles])
        for env, (started, elapsed), seed in zip(singles, status, self._np_random_seeds):
            for w in _wrappers(env):
                if isinstance(w, TimeLimit):
                    w._elapsed_steps = elapsed if started else None  # type: ignore[assignment]  # Gymnasium types it None
                elif isinstance(w, OrderEnforcing):
                    w._has_reset = started
                elif isinstance(w, PassiveEnvChecker):
                    w.checked_reset = w.checked_step = w.checked_data_reuse = started
                    w._previous_data = None
            _base(env)._np_random_seed = seed
        return singles

    def _take_back(self, singles: list[gymnasium.Env]) -> None:
        """Takes the single envs of ``_single_envs`` back into the batch, with whatever
        was done to them (their parameters too)."""
        started, elapsed = [], []
        for i, env in enumerate(singles):
            s, e = True, 0
            for w in _wrappers(env):
                if isinstance(w, TimeLimit):
                    e = w._elapsed_steps or 0
                elif isinstance(w, OrderEnforcing):
                    s = bool(w._has_reset)
            started.append(s)
            elapsed.append(int(e))
            self._np_random_seeds[i] = _base(env)._np_random_seed
        self._core.import_([_base(env)._core for env in singles], started, elapsed)
        self._reset_once = self._reset_once or any(started)

    # -- the rest of VectorEnv ---------------------------------------------------------
    @_one_thread
    def render(self) -> tuple[Any, ...] | None:
        """The sub-envs' frames, as ``SyncVectorEnv.render`` gives them."""
        if self.render_mode is None:
            return self.call("render")  # each sub-env's warning and None, as SyncVectorEnv gives
        if self.render_mode == "rgb_array":
            return tuple(self._core.frames())  # drawn in the core, without single envs
        return self.call("render")

    @_one_thread
    def call(self, name: str, *args: Any, **kwargs: Any) -> tuple[Any, ...]:
        """Gets the attribute ``name`` of every sub-env (``get_wrapper_attr``) and, if it
        is callable, calls it with ``args`` and ``kwargs``, as ``SyncVectorEnv.call`` does,
        on the sub-envs as single envs (see the class docstring)."""
        singles = self._single_envs()
        results = []
        try:
            for env in singles:
                function = env.get_wrapper_attr(name)
                results.append(function(*args, **kwargs) if callable(function) else function)
        finally:
            self._take_back(singles)
        return tuple(results)

    def get_attr(self, name: str) -> tuple[Any, ...]:
        """The attribute ``name`` of every sub-env (``call(name)``, as in ``SyncVectorEnv``)."""
        return self.call(name)

    @_one_thread
    def set_attr(self, name: str, values: Any) -> None:
        """Sets the attribute ``name`` of every sub-env (``set_wrapper_attr``): ``values``
        is a list or tuple of one value per sub-env, or one value for all. Parameters (say
        CartPole's ``gravity``) may differ between sub-envs."""
        if not isinstance(values, (list, tuple)):
            values = [values for _ in range(self.num_envs)]
        if len(values) != self.num_envs:
            raise ValueError(
                "Values must be a list or tuple with length equal to the number of environments. "
                f"Got `{len(values)}` values for {self.num_envs} environments."
            )
        singles = self._single_envs()
        try:
            for env, value in zip(singles, values):
                env.set_wrapper_attr(name, value)
        finally:
            self._take_back(singles)

    def close_extras(self, **kwargs: Any) -> None:
        self._template.close()
        for env in self._singles or ():
            env.close()


def make_vec(
    id: str,
    num_envs: int = 1,
    vectorization_mode: str | None = None,
    vector_kwargs: dict[str, Any] | None = None,
    wrappers: Sequence[Callable[[gymnasium.Env], gymnasium.Wrapper]] | None = None,
    **env_kwargs: Any,
) -> VectorEnv:
    """``num_envs`` copies of the fastgym env ``id`` as a ``gymnasium.vector.VectorEnv``.

    ``vectorization_mode`` None or ``"vector_entry_point"`` gives fastgym's core batch
    (``FastVectorEnv``) where the core has one for the arguments, else Gymnasium's
    ``SyncVectorEnv``; ``"sync"`` and ``"async"`` give Gymnasium's. ``vector_kwargs`` may
    hold ``autoreset_mode``, and for Gymnasium's modes their other arguments: in the default
    mode those (``copy=False``, say) give ``SyncVectorEnv``, which takes them. ``wrappers``
    wrap each sub-env, as in ``gymnasium.make_vec``: the sub-envs are then single envs, so
    the default mode gives ``SyncVectorEnv``. The env's ``spec`` is set as
    ``gymnasium.make_vec`` sets it.
    """
    key = id[len(NAMESPACE) + 1 :] if id.startswith(NAMESPACE + "/") else id
    vector_kwargs = dict(vector_kwargs or {})
    from fastgym import atari

    if wrappers and vectorization_mode == "vector_entry_point":
        raise gymnasium.error.Error(
            f"Cannot use `vector_entry_point` vectorization mode with the wrappers argument ({wrappers})."
        )
    is_atari = atari.is_atari_id(key)
    if is_atari and vectorization_mode in (None, "vector_entry_point") and not wrappers:
        # ale-py's own multithreaded engine (with its built-in preprocessing).
        return atari.make_vec(key, num_envs, **vector_kwargs, **env_kwargs)
    env_spec = _spec(key)
    if vectorization_mode in (None, "vector_entry_point") and not wrappers and not is_atari:
        unknown = sorted(set(vector_kwargs) - {"autoreset_mode"})
        if unknown and vectorization_mode == "vector_entry_point":
            raise TypeError(f"fastgym's vector env takes only autoreset_mode in vector_kwargs, got {unknown}")
        if not unknown:  # (SyncVectorEnv's own arguments, say copy=False, need SyncVectorEnv)
            try:
                env = FastVectorEnv(key, num_envs, **vector_kwargs, **env_kwargs)
            except _NoCoreBatch:
                if vectorization_mode == "vector_entry_point":  # what the entry point gives
                    sync = _fast_or_sync(key, num_envs, **vector_kwargs, **env_kwargs)
                    sync.unwrapped.spec = _vector_spec(env_spec, num_envs, env_kwargs, vector_kwargs)
                    return sync
            else:
                env.spec = _vector_spec(env_spec, num_envs, env_kwargs, vector_kwargs)
                return env
    if vectorization_mode in (None, "vector_entry_point"):
        vectorization_mode = "sync"
    check_keywords(env_spec, env_kwargs)  # (FastVectorEnv checks its own)
    # fastgym's own spec, which Gymnasium takes as it is (an ALE/ id has no fastgym/ twin).
    return gymnasium.make_vec(
        env_spec,
        num_envs,
        vectorization_mode=vectorization_mode,
        vector_kwargs=vector_kwargs,
        wrappers=wrappers,
        **env_kwargs,
    )


def _vector_spec(spec: EnvSpec, num_envs: int, env_kwargs: dict[str, Any], vector_kwargs: dict[str, Any]) -> EnvSpec:
    """The ``spec`` ``gymnasium.make_vec`` gives its vector envs: the env's, with the
    keywords it was made with and the vector settings among them."""
    env_spec = copy.deepcopy(spec)
    kwargs = {**env_spec.kwargs, **env_kwargs}
    if env_spec.max_episode_steps is not None and "max_episode_steps" not in kwargs:
        kwargs["max_episode_steps"] = env_spec.max_episode_steps
    if num_envs != 1:
        kwargs["num_envs"] = num_envs
    kwargs["vectorization_mode"] = "vector_entry_point"
    # The entry point takes autoreset_mode among its keywords (gymnasium.make_vec refuses
    # vector_kwargs with it), so that gymnasium.make_vec(env.spec) makes the env again.
    kwargs.update(vector_kwargs)
    env_spec.kwargs = kwargs
    return env_spec


def _fast_or_sync(
    id: str, num_envs: int = 1, autoreset_mode: str | AutoresetMode = AutoresetMode.NEXT_STEP, **kwargs: Any
) -> VectorEnv:
    """The vector entry point of ``id``: ``FastVectorEnv`` where the core has a batch for the
    env as asked, else (``render_mode="rgb_array_list"`` or ``"human"``, say) the
    ``SyncVectorEnv`` that ``gymnasium.make_vec(..., vectorization_mode="sync")`` builds."""
    try:
        return FastVectorEnv(id, num_envs, autoreset_mode=autoreset_mode, **kwargs)
    except _NoCoreBatch:
        pass
    env_spec = _named_spec(id)

    def single() -> gymnasium.Env:
        return gymnasium.make(env_spec, **kwargs)

    return gymnasium.vector.SyncVectorEnv([single for _ in range(int(num_envs))], autoreset_mode=autoreset_mode)


def entry_point(id: str) -> str:
    """The ``vector_entry_point`` of the spec ``id``: the name of what ``gymnasium.make_vec(...,
    vectorization_mode="vector_entry_point")`` calls, ``FastVectorEnv`` with ``id`` (or, for
    what the core has no batch for, the sync env; see ``_fast_or_sync``). ``id`` names the
    spec the sub-envs are made from: ``"CartPole-v1"`` fastgym's, ``"fastgym/CartPole-v1"``
    the one registered with Gymnasium.

    A name (``"fastgym.vector:make_CartPole_v1"``) rather than the callable itself, so that
    ``spec.to_json()`` works as for Gymnasium's own specs, and specs pickle."""
    attr = "make_" + "".join(c if c.isalnum() else "_" for c in id)
    globals()[attr] = functools.partial(_fast_or_sync, id)
    return f"{__name__}:{attr}"
