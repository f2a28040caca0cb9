"""The one-state MDP of Sutton & Barto's Example 5.5 (Figure 5.4), with a Rust core."""

from __future__ import annotations

import gymnasium as gym
from gymnasium import spaces

from fastgym import _core
from fastgym.envs._base import CoreEnv, ReadOnlyDict, ReadOnlyList
from fastgym.envs._shared import StateOption, state_field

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
    (no time limit is registered: one would change the values). A step after the end
    stays in the terminal state (reward 0, terminated), drawing nothing.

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
    #: fastgym's own: the one-state MDP of Sutton & Barto's Example 5.5 (no time limit, no batch).
    _ids: dict = {"InfiniteVariance-v0": {}}
    _screen_attr = None
    _state_option = StateOption("state", "{'state': 0}", "0")

    def __init__(self, render_mode: str | None = None):
        self._init_core(_core.InfiniteVarianceCore(), render_mode)
        self.action_space = spaces.Discrete(2)
        self.observation_space = spaces.Discrete(2)
        self.P = ReadOnlyDict(
            {s: ReadOnlyDict({a: ReadOnlyList(_model(s, a)) for a in (LEFT, RIGHT)}) for s in (S, TERMINAL)}
        )
        self._bind_step()

    s = state_field("s", "The state: 0 (``s``) or 1 (terminal).", needs_reset=True)

    def _ansi(self) -> str:
        state = self._core.obs()
        if state is None:
            raise gym.error.ResetNeeded("the episode has not started yet: call reset() first")
        where = "in s (left: 0.9 back to s, 0.1 end with +1; right: end with 0)" if state == S else "ended"
        return f"InfiniteVariance: {where}\n"


def _model(state: int, action: int) -> list[tuple[float, int, float, bool]]:
    """``P[state][action]``, Gymnasium's ``[(prob, next_state, reward, terminated), ...]``."""
    if state == S and action == LEFT:
        return [(P_STAY, S, 0.0, False), (1.0 - P_STAY, TERMINAL, TARGET_VALUE, True)]
    return [(1.0, TERMINAL, 0.0, True)]


__all__ = ["InfiniteVarianceEnv"]
