"""The one-state MDP of Sutton & Barto's Example 5.5 (Figure 5.4), with a Rust core."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import gymnasium as gym
from gymnasium import spaces

from fastgym import _core
from fastgym.envs._base import CoreEnv

#: Action 0 goes left, action 1 goes right.
LEFT, RIGHT = 0, 1
#: Observation 0 is the nonterminal state s; 1 is the terminal state.
S, TERMINAL = 0, 1
#: The probability that going left leads back to s.
P_STAY = 0.9
#: v(s) under the always-left target policy, undiscounted.
TARGET_VALUE = 1.0


class InfiniteVarianceEnv(CoreEnv):
    """
    The one-state MDP on which ordinary importance sampling has infinite variance.

    ## Description
    One nonterminal state `s` and two actions. Going *right* ends the episode at once with
    reward 0. Going *left* leads back to `s` with probability 0.9 (reward 0) and ends the
    episode with probability 0.1 and reward +1. This is Example 5.5 of Sutton & Barto,
    *Reinforcement Learning: An Introduction* (2nd ed., 2018), whose Figure 5.4 estimates
    `v(s)` under the target policy "always left" (`v(s) = 1` undiscounted) from episodes of
    the uniformly random behaviour policy: ordinary importance sampling's estimates do not
    settle down, because the scaled returns have infinite variance; weighted importance
    sampling's are exactly 1 after the first episode that ends by going left.

    ```python
    from fastgym import make, mc
    env = make("InfiniteVariance-v0")
    v = mc.off_policy_state_value(env, 0, 100_000, {0: 0}, weighted=False, seed=0)
    ```

    ## Action Space
    `Discrete(2)`:

    | Num | Action |
    |-----|--------|
    | 0   | left   |
    | 1   | right  |

    ## Observation Space
    `Discrete(2)`, returned as a Python int:

    | Num | Observation                   |
    |-----|-------------------------------|
    | 0   | the nonterminal state `s`     |
    | 1   | the terminal state            |

    ## Transitions
    Gymnasium's toy-text model, `env.unwrapped.P[s][a] = [(prob, next_state, reward,
    terminated), ...]`:

    - `P[0][0] = [(0.9, 0, 0.0, False), (0.1, 1, 1.0, True)]` (left)
    - `P[0][1] = [(1.0, 1, 0.0, True)]` (right)

    Going left draws `np_random.random()` once and stays in `s` when it is below 0.9 (as
    Gymnasium's `categorical_sample` would pick the first of the two outcomes); going right
    and resetting draw nothing.

    ## Rewards
    +1 when going left ends the episode, 0 for every other transition.

    ## Starting State
    Always `s` (observation 0). `reset(options={"state": 0})` is accepted, so the
    exploring-start style algorithms of `fastgym.mc` can start here; other states raise
    `ValueError`.

    ## Episode End
    Termination: going right, or going left and leaving (probability 0.1). No truncation
    (no time limit is registered: one would change the values). Stepping after the end
    raises `fastgym.error.ResetNeeded`.

    ## Information
    An empty dict.

    ## Arguments
    ```python
    import fastgym
    fastgym.make("InfiniteVariance-v0", render_mode=None)
    ```
    - `render_mode`: `"ansi"` (a line of text naming the state) or None.

    ## Version History
    - v0: the MDP of Sutton & Barto's Example 5.5 (fastgym's own; Gymnasium has none).
    """

    metadata = {"render_modes": ["ansi"], "render_fps": 4}

    def __init__(self, render_mode: str | None = None):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode={render_mode!r} is not one of {self.metadata['render_modes']} or None")
        self.action_space = spaces.Discrete(2)
        self.observation_space = spaces.Discrete(2)
        self.render_mode = render_mode
        self._core = _core.InfiniteVarianceCore()
        self.P = {s: {a: self._core.transitions(s, a) for a in (LEFT, RIGHT)} for s in (S, TERMINAL)}
        self._bind_step()

    def reset(self, seed: int | None = None, options: dict | None = None):
        """Starts in ``s``; ``seed`` seeds ``np_random`` first as Gymnasium does."""
        _check_options(options)
        self._seed(seed)
        return self._core.reset(), {}

    def render(self):
        """The state as a line of text (``render_mode="ansi"``)."""
        if self.render_mode is None:
            gym.logger.warn(
                "You are calling render method without specifying any render mode. "
                'You can specify the render_mode at initialization, e.g. fastgym.make("InfiniteVariance-v0", '
                'render_mode="ansi")'
            )
            return None
        state = self._core.obs()
        if state is None:
            raise gym.error.ResetNeeded("the episode has not started yet: call reset() first")
        where = "in s (left: 0.9 back to s, 0.1 end with +1; right: end with 0)" if state == S else "ended"
        return f"InfiniteVariance: {where}\n"


def _check_options(options: Any) -> None:
    if options is None:
        return
    if not isinstance(options, Mapping):
        raise TypeError(f"options must be a dict such as {{'state': 0}}, got {type(options).__name__}")
    unknown = sorted(str(k) for k in options if k != "state")
    if unknown:
        raise ValueError(
            f"InfiniteVariance's reset takes options={{'state': 0}}; unknown option(s): {', '.join(map(repr, unknown))}"
        )
    state = options.get("state")
    if state is not None and (isinstance(state, bool) or state != S):
        raise ValueError(f"InfiniteVariance starts only in s (state 0), got state {state!r}")


__all__ = ["InfiniteVarianceEnv"]
