"""Blackjack-v1 with a Rust core, identical to Gymnasium's for the same seed and actions."""

from __future__ import annotations

import operator
from collections.abc import Mapping
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from fastgym import _core
from fastgym.envs._base import CoreEnv, LegacyId, ReadOnlyList
from fastgym.envs._shared import StateOption

#: Card values' names where they are not their number (the face-up ten is named J, Q or K).
_CARD_NAMES = {1: "A", 10: "10"}


def _card(value: int) -> str:
    return _CARD_NAMES.get(value, str(value))


def _bool_ace(obs: tuple) -> tuple:
    """Gym 0.21's Blackjack observed ``usable_ace(hand)`` as a bool; Gymnasium casts it to int."""
    player_sum, dealer_card, usable_ace = obs
    return (player_sum, dealer_card, bool(usable_ace))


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

    `reset(options={"state": (player_sum, dealer_card, usable_ace)})` starts the game at
    that observation instead (for exploring starts, Sutton & Barto's Figure 5.2, and the
    single-state estimates of Figure 5.3). Any state the player can decide in is allowed:
    player sum 4 to 21 without a usable ace or 12 to 21 with one, dealer card 1 (ace) to
    10. The player holds the fewest cards that give it without being a natural:

    | state         | player's cards    |
    |---------------|-------------------|
    | hard 4 to 11  | 2, sum - 2        |
    | hard 12 to 20 | 10, sum - 10      |
    | hard 21       | 10, 9, 2          |
    | soft 12 to 20 | ace, sum - 11     |
    | soft 21       | ace, 5, 5         |

    (a hard hand holds no ace, so the game from there depends on the observation alone,
    and a started soft 21 is not a natural: it scores as `fastgym.dp` values `(21, d, 1)`).
    The dealer's face-up card is `dealer_card`. The randomness drawn from `np_random` is
    that of an ordinary deal less the cards given, in the same order: the dealer's hidden
    card (`np_random.choice(deck)`), the face-up card's suit
    (`np_random.choice(["C", "D", "H", "S"])`) and, when it counts ten, its picture
    (`np_random.choice(["J", "Q", "K"])`). Any other state raises `ValueError` and draws
    nothing; so does an unknown option. `seed` seeds first, as for any reset.

    ## Episode End
    Termination: the player goes bust, or sticks. No truncation (no time limit is
    registered). Stepping on after the end works as in Gymnasium: a stick scores the hands
    again (the dealer, already standing, draws nothing), a hit draws a card (and is bust
    again). A hand holds at most 29 cards (a game needs at most 22), so the `player` list of
    a game hit on for long after its end stops growing where Gymnasium's would not; the
    observation stays Gymnasium's until the player's raw total passes 255.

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
    - v1: Gymnasium's Blackjack-v1 (fixed natural handling); fastgym adds the `ansi` mode
      and the `options={"state": ...}` reset.
    - v0: Gym 0.21's Blackjack-v0 (usable ace as a bool): `fastgym.legacy.make("Blackjack-v0")`.
    """

    metadata = {"render_modes": ["human", "rgb_array", "ansi"], "render_fps": 4}
    #: Gymnasium 1.4's id and spec (which plays by Sutton & Barto's rules).
    _ids = {"Blackjack-v1": {"batch": True, "kwargs": {"sab": True, "natural": False}}}
    _renamed = {"Blackjack-v0": "Blackjack-v1"}
    #: Gym 0.21's Blackjack-v0: neither rule, and the usable ace observed as a bool.
    _legacy_ids = {
        "Blackjack-v0": LegacyId("Blackjack-v1", kwargs={"natural": False, "sab": False}, observation=_bool_ace)
    }
    _screen_attr = None
    _params = {
        "natural": "Pay +1.5 for a winning natural (ignored when ``sab`` is set).",
        "sab": "Sutton & Barto's rules: a natural wins unless the dealer also has one.",
    }
    _state_option = StateOption("state", "{'state': (13, 2, 1)}", "(player_sum, dealer_card, usable_ace)")

    def __init__(self, render_mode: str | None = None, natural: bool = False, sab: bool = False):
        self._init_core(_core.BlackjackCore(natural=bool(natural), sab=bool(sab)), render_mode)
        self.action_space = spaces.Discrete(2)
        self.observation_space = spaces.Tuple((spaces.Discrete(32), spaces.Discrete(11), spaces.Discrete(2)))
        self._bind_step()

    # -- what the game looks like ------------------------------------------------------
    # The hands live in the core: they are read-only copies here. A game starts at a chosen
    # state with reset(options={"state": (player_sum, dealer_card, usable_ace)}).
    @property
    def player(self) -> list[int]:
        """The player's cards (values 1 to 10), as Gymnasium's ``env.player`` (read-only)."""
        return ReadOnlyList(self._dealt("player"))

    @player.setter
    def player(self, value: Any) -> None:
        _refuse_hand("player")

    @property
    def dealer(self) -> list[int]:
        """The dealer's cards, face-up card first, as Gymnasium's ``env.dealer`` (read-only)."""
        return ReadOnlyList(self._dealt("dealer"))

    @dealer.setter
    def dealer(self, value: Any) -> None:
        _refuse_hand("dealer")

    @property
    def dealer_top_card_suit(self) -> str:
        """The suit of the dealer's face-up card: ``"C"``, ``"D"``, ``"H"`` or ``"S"``."""
        return self._dealt("suit")

    @property
    def dealer_top_card_value_str(self) -> str:
        """The rank of the dealer's face-up card as Gymnasium names it: ``"A"``, ``"2"`` to
        ``"9"``, or ``"J"``, ``"Q"``, ``"K"`` for a ten."""
        card = self._dealt("dealer")[0]
        return self._core.get("face") if card == 10 else _CARD_NAMES.get(card, str(card))

    def _dealt(self, name: str) -> Any:
        value = self._core.get(name)
        if value is None:
            raise gym.error.ResetNeeded("the game has not been dealt yet: call reset() first")
        return list(value) if isinstance(value, tuple) else value

    def _frame(self):
        self._dealt("dealer")  # raises ResetNeeded before the first deal
        return self._core.render()

    def _ansi(self) -> str:
        player, dealer = self.player, self.dealer
        card = self.dealer_top_card_value_str + self.dealer_top_card_suit
        player_sum, _, usable = self._core.obs()
        if self._core.get("over"):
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


def _refuse_hand(name: str) -> None:
    raise AttributeError(
        f"BlackjackEnv's {name} hand lives in the Rust core and cannot be assigned; start a game at a "
        "chosen state with reset(options={'state': (player_sum, dealer_card, usable_ace)})"
    )


def start_state(options: Any) -> tuple[int, int, int] | None:
    """The ``(player_sum, dealer_card, usable_ace)`` of ``options={"state": ...}`` as ints,
    checked to be a state a game can start at, or None without a state option."""
    if options is None:
        return None
    if not isinstance(options, Mapping):
        raise TypeError(f"options must be a dict such as {{'state': (13, 2, 1)}}, got {type(options).__name__}")
    unknown = sorted(str(k) for k in options if k != "state")
    if unknown:
        raise ValueError(
            f"Blackjack's reset takes options={{'state': (player_sum, dealer_card, usable_ace)}}; "
            f"unknown option(s): {', '.join(map(repr, unknown))}"
        )
    if "state" not in options or options["state"] is None:
        return None
    state = options["state"]
    try:
        player_sum, dealer_card, usable_ace = (_int(x) for x in state)
    except (TypeError, ValueError):
        raise ValueError(
            f"options['state'] must be a (player_sum, dealer_card, usable_ace) tuple of ints, got {state!r}"
        ) from None
    if usable_ace not in (0, 1):
        raise ValueError(f"usable_ace must be 0 or 1 (or a bool), got {usable_ace!r} in state {state!r}")
    key = (int(player_sum), int(dealer_card), int(usable_ace))
    problem = _start_problem(*key)
    if problem:
        raise ValueError(f"cannot start Blackjack at {key}: {problem}")
    return key


def _int(x: Any) -> int:
    return int(x) if isinstance(x, (bool, np.bool_)) else operator.index(x)


def _start_problem(player_sum: int, dealer_card: int, usable_ace: int) -> str | None:
    if not 1 <= dealer_card <= 10:
        return f"dealer card {dealer_card} is not a card value: expected 1 (ace) to 10"
    if usable_ace and not 12 <= player_sum <= 21:
        return f"no hand has a usable ace and sums to {player_sum}: with a usable ace the player's sum is 12 to 21"
    if not usable_ace and not 4 <= player_sum <= 21:
        return f"player sum {player_sum} without a usable ace is not a state to start from: expected 4 to 21"
    return None


def start_hand(player_sum: int, usable_ace: int) -> list[int]:
    """The player's cards for a game started at ``(player_sum, _, usable_ace)`` (the table in
    :class:`BlackjackEnv`'s docstring)."""
    if usable_ace:
        return [1, 5, 5] if player_sum == 21 else [1, player_sum - 11]
    if player_sum == 21:
        return [10, 9, 2]
    return [2, player_sum - 2] if player_sum <= 11 else [10, player_sum - 10]


def _hand_total(cards: list[int]) -> int:
    raw = sum(cards)
    return raw + 10 if 1 in cards and raw + 10 <= 21 else raw


__all__ = ["BlackjackEnv"]
