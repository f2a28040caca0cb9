"""Blackjack-v1 with a Rust core, identical to Gymnasium's for the same seed and actions."""

from __future__ import annotations

import gymnasium as gym
from gymnasium import spaces

from fastgym import _core
from fastgym.envs._base import CoreEnv

_CARD_NAMES = {1: "A", 10: "10"}


def _card(value: int) -> str:
    return _CARD_NAMES.get(value, str(value))


class BlackjackEnv(CoreEnv):
    """
    Blackjack: get closer to 21 than the dealer without going over.

    ## Description
    The dealer has one card face up and one face down; the player has two face-up cards.
    Cards come from an infinite deck (drawn with replacement). Jack, queen and king count
    10; an ace counts 11 while that does not take the hand over 21 (a *usable* ace) and 1
    otherwise; other cards count their number. The player hits (takes a card) until
    sticking or going over 21 (bust, an immediate loss). Then the dealer turns the hidden
    card over and draws until reaching 17 or more (standing on a soft 17). A dealer over 21
    loses; otherwise the hand closer to 21 wins. This is Example 5.1 of Sutton & Barto,
    *Reinforcement Learning: An Introduction* (2nd ed., 2018).

    The game runs in fastgym's Rust core and draws its cards from a NumPy-identical PCG64,
    in Gymnasium's order, so a seeded episode is the episode Gymnasium 1.4 plays.

    ## Action Space
    `Discrete(2)`:

    | Num | Action |
    |-----|--------|
    | 0   | Stick  |
    | 1   | Hit    |

    ## Observation Space
    `Tuple(Discrete(32), Discrete(11), Discrete(2))`, returned as a tuple of Python ints:

    | Index | Observation                    | Min | Max |
    |-------|--------------------------------|-----|-----|
    | 0     | player's current sum           | 4   | 31  |
    | 1     | dealer's face-up card (1 = ace)| 1   | 10  |
    | 2     | player holds a usable ace      | 0   | 1   |

    ## Rewards
    - win: +1; lose: -1; draw: 0
    - win with a natural (ace and a ten-card as the first two cards): +1.5 if `natural=True`
      (and `sab=False`), else +1.
    - hitting without going bust: 0

    ## Starting State
    Player sum 4 to 21, dealer's card 1 to 10, usable ace 0 or 1, as dealt.

    ## Episode End
    Termination: the player goes bust, or sticks. No truncation (no time limit is
    registered). Stepping after the end raises `fastgym.error.ResetNeeded`.

    ## Information
    An empty dict.

    ## Arguments
    ```python
    import fastgym
    fastgym.make("Blackjack-v1", natural=False, sab=True, render_mode=None)
    ```
    - `natural=False`: pay +1.5 for a winning natural.
    - `sab`: Sutton & Barto's rules: a natural wins (+1) unless the dealer also has one (a
      draw); overrides `natural`. `Blackjack-v1` is registered with `sab=True`, as in
      Gymnasium; the class itself defaults to `sab=False`.
    - `render_mode`: `"ansi"` (a text table of both hands), `"rgb_array"` (a 376x384 picture
      of the table, drawn by fastgym's core) or `"human"` (that picture in a pygame window:
      `pip install "fastgym[human]"`).

    ## Version History
    - v1: Gymnasium's Blackjack-v1 (fixed natural handling); fastgym adds the `ansi` mode.
    - v0: Gym 0.21's Blackjack-v0 (usable ace as a bool): `fastgym.legacy.make("Blackjack-v0")`.
    """

    metadata = {"render_modes": ["human", "rgb_array", "ansi"], "render_fps": 4}

    def __init__(self, render_mode: str | None = None, natural: bool = False, sab: bool = False):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode={render_mode!r} is not one of {self.metadata['render_modes']} or None"
            )
        self.action_space = spaces.Discrete(2)
        self.observation_space = spaces.Tuple((spaces.Discrete(32), spaces.Discrete(11), spaces.Discrete(2)))
        self.natural = bool(natural)
        self.sab = bool(sab)
        self.render_mode = render_mode
        self._core = _core.BlackjackCore(self.natural, self.sab)
        self._bind_step()

    def reset(self, seed: int | None = None, options: dict | None = None):
        """Deals a new game; ``seed`` seeds ``np_random`` first as Gymnasium does."""
        self._seed(seed)
        obs = self._core.reset()
        if self.render_mode == "human":
            self.render()
        return obs, {}

    # -- what the game looks like ------------------------------------------------------
    @property
    def player(self) -> list[int]:
        """The player's cards (values 1 to 10), as Gymnasium's ``env.player``."""
        return self._hands()[0]

    @property
    def dealer(self) -> list[int]:
        """The dealer's cards, face-up card first, as Gymnasium's ``env.dealer``."""
        return self._hands()[1]

    @property
    def dealer_top_card_suit(self) -> str:
        return self._hands()[2][-1]

    @property
    def dealer_top_card_value_str(self) -> str:
        return self._hands()[2][:-1]

    def _hands(self):
        hands = self._core.hands()
        if hands is None:
            raise gym.error.ResetNeeded("the game has not been dealt yet: call reset() first")
        return hands

    def render(self):
        """Draws the table as ``render_mode`` asks (see the class docstring)."""
        if self.render_mode is None:
            gym.logger.warn(
                "You are calling render method without specifying any render mode. "
                'You can specify the render_mode at initialization, e.g. fastgym.make("Blackjack-v1", '
                'render_mode="rgb_array")'
            )
            return None
        player, dealer, card = self._hands()
        player_sum, dealer_value, usable = self._core.obs()
        if self.render_mode == "ansi":
            return self._ansi(player, dealer, card, player_sum, usable)
        frame = _core.render_blackjack(player_sum, dealer_value, bool(usable), card)
        if self.render_mode == "human":
            self._show(frame)
            return None
        return frame

    def _ansi(self, player, dealer, card, player_sum, usable) -> str:
        if self._core.done:
            dealer_cards = " ".join([card] + [_card(c) for c in dealer[1:]])
            dealer_total = _hand_total(dealer)
        else:
            dealer_cards = f"{card} ??"
            dealer_total = dealer[0] + (10 if dealer[0] == 1 else 0)
        player_cards = " ".join(_card(c) for c in player)
        width = max(len(dealer_cards), len(player_cards), len("cards"))
        rule = f"+--------+-{'-' * width}-+-----+"
        rows = [
            rule,
            f"|        | {'cards'.ljust(width)} | sum |",
            rule,
            f"| dealer | {dealer_cards.ljust(width)} | {dealer_total:>3} |",
            f"| player | {player_cards.ljust(width)} | {player_sum:>3} |",
            rule,
        ]
        if usable:
            rows.append("usable ace")
        return "\n".join(rows) + "\n"


def _hand_total(cards: list[int]) -> int:
    raw = sum(cards)
    return raw + 10 if 1 in cards and raw + 10 <= 21 else raw


__all__ = ["BlackjackEnv"]
