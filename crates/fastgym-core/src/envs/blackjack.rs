//! Blackjack-v1, as Gymnasium 1.4 plays it (Sutton & Barto, Example 5.1).
//!
//! Cards come from an infinite deck. The dealer gets two cards (one face up), the player
//! two; the player hits until sticking or going bust; the dealer then draws until reaching
//! [`DEALER_STANDS_AT`]. Randomness is consumed exactly as Gymnasium consumes it from
//! `np_random`: at reset the dealer's two cards, the player's two, the suit of the dealer's
//! face-up card and, when that card counts ten, which picture it is; one card per hit; the
//! dealer's cards after a stick.

use super::{ActionSpace, Described, Env, Field, ObsSpace, Outcome, RawAction, Tabular, Transition, Value};
use crate::bool_field;
use crate::error::{Error, Result};
use crate::render::blackjack::blackjack_frame;
use crate::render::Canvas;
use crate::rng::Generator;
use crate::tabular::mc::Starts;

/// The infinite deck Gymnasium draws from with `np_random.choice(deck)`: ace (1), 2 to 9,
/// and four cards that count ten (10, jack, queen, king).
pub const DECK: [u8; 13] = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 10, 10, 10];
/// The probability of each card value: 1/13 for 1..=9, 4/13 for 10.
pub const CARD_PROBS: [f64; 11] = [
    0.0,
    1.0 / 13.0,
    1.0 / 13.0,
    1.0 / 13.0,
    1.0 / 13.0,
    1.0 / 13.0,
    1.0 / 13.0,
    1.0 / 13.0,
    1.0 / 13.0,
    1.0 / 13.0,
    4.0 / 13.0,
];
/// The best total a hand can have without going bust.
pub const BLACKJACK: u8 = 21;
/// What an ace adds on top of its 1 when it is counted as 11.
pub const ACE_BONUS: u8 = 10;
/// The dealer draws while the hand totals less than this (and so stands on a soft 17).
pub const DEALER_STANDS_AT: u8 = 17;
/// The suits Gymnasium draws for the picture of the dealer's face-up card, in its order.
pub const SUITS: [char; 4] = ['C', 'D', 'H', 'S'];
/// The pictures Gymnasium draws for a face-up card that counts ten.
pub const FACES: [char; 3] = ['J', 'Q', 'K'];
/// Observation space: `Tuple(Discrete(32), Discrete(11), Discrete(2))`.
pub const OBS_SUMS: usize = 32;
pub const OBS_DEALER: usize = 11;
pub const OBS_ACE: usize = 2;
/// Number of distinct observation indices (`32 * 11 * 2`).
pub const N_OBS: usize = OBS_SUMS * OBS_DEALER * OBS_ACE;
/// Action 0 sticks, action 1 hits.
pub const STICK: usize = 0;
pub const HIT: usize = 1;
pub const N_ACTIONS: usize = 2;
/// More cards than any hand can hold (21 aces and the card that busts them), chosen so a
/// [`Hand`] fills 32 bytes.
pub const MAX_CARDS: usize = 29;

/// The scoring rules Gymnasium's `natural` and `sab` keywords choose.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Rules {
    /// Pay 1.5 for a winning natural (ignored when `sab` is set).
    pub natural: bool,
    /// Sutton & Barto's rules: a natural wins outright unless the dealer has one too.
    pub sab: bool,
}

/// A hand of cards, with its raw total (aces counted as 1) kept as it grows.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[repr(C, align(8))]
pub struct Hand {
    raw: u8,
    len: u8,
    has_ace: bool,
    cards: [u8; MAX_CARDS],
}

impl Hand {
    pub const EMPTY: Hand = Hand { raw: 0, len: 0, has_ace: false, cards: [0; MAX_CARDS] };

    pub fn from_cards(cards: &[u8]) -> Hand {
        let mut hand = Hand::EMPTY;
        for &c in cards {
            hand.push(c);
        }
        hand
    }

    #[inline(always)]
    pub fn push(&mut self, card: u8) {
        if (self.len as usize) < MAX_CARDS {
            self.cards[self.len as usize] = card;
            self.len += 1;
        }
        self.raw = self.raw.saturating_add(card);
        self.has_ace |= card == 1;
    }

    pub fn cards(&self) -> &[u8] {
        &self.cards[..self.len as usize]
    }

    /// An ace that can count as 11 without going bust.
    #[inline(always)]
    pub fn usable_ace(&self) -> bool {
        self.has_ace & (self.raw + ACE_BONUS <= BLACKJACK)
    }

    /// The hand's total, counting a usable ace as 11.
    #[inline(always)]
    pub fn sum(&self) -> u8 {
        self.raw + ACE_BONUS * u8::from(self.usable_ace())
    }

    #[inline(always)]
    pub fn is_bust(&self) -> bool {
        self.sum() > BLACKJACK
    }

    /// 0 for a bust hand, else its total.
    #[inline(always)]
    pub fn score(&self) -> u8 {
        if self.is_bust() {
            0
        } else {
            self.sum()
        }
    }

    /// An ace and a ten-count card, and nothing else.
    #[inline(always)]
    pub fn is_natural(&self) -> bool {
        self.len == 2 && self.has_ace && self.raw == 11
    }
}

/// Everything a game of Blackjack is: both hands and the picture of the face-up card.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct State {
    pub player: Hand,
    pub dealer: Hand,
    /// Index into [`SUITS`] of the dealer's face-up card.
    pub suit: u8,
    /// Index into [`FACES`] when the face-up card counts ten.
    pub face: u8,
    /// Whether a step has ended the game (the dealer's hand is then shown).
    pub over: bool,
}

impl State {
    /// The observation `(player sum, dealer's face-up card, usable ace)`.
    #[inline(always)]
    pub fn obs(&self) -> (u8, u8, bool) {
        (self.player.sum(), self.dealer.cards[0], self.player.usable_ace())
    }

    /// The face-up card as Gymnasium names its picture, e.g. `"KS"` or `"7H"`.
    pub fn dealer_card_name(&self) -> String {
        let value = self.dealer.cards[0];
        let rank = match value {
            1 => "A".to_string(),
            10 => FACES[self.face as usize].to_string(),
            v => v.to_string(),
        };
        format!("{rank}{}", SUITS[self.suit as usize])
    }
}

/// One card from the infinite deck, drawn as `int(np_random.choice(deck))`.
#[inline(always)]
pub fn draw_card(rng: &mut Generator) -> u8 {
    rng.choice(&DECK)
}

/// Why [`Blackjack::reset_to`] refused a state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StartError {
    /// No hand gives this sum with this ace status at a decision point.
    PlayerSum { sum: i64, usable: bool },
    /// The dealer's face-up card is not 1 (ace) to 10.
    DealerCard(i64),
}

impl std::fmt::Display for StartError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            StartError::PlayerSum { sum, usable: true } => {
                write!(f, "no hand has a usable ace and sums to {sum}: with a usable ace the player's sum is 12 to 21")
            }
            StartError::PlayerSum { sum, usable: false } => {
                write!(f, "player sum {sum} without a usable ace is not a state to start from: expected 4 to 21")
            }
            StartError::DealerCard(d) => write!(f, "dealer card {d} is not a card value: expected 1 (ace) to 10"),
        }
    }
}

impl std::error::Error for StartError {}

/// The smallest soft sum: two aces, one of them counted as 11.
pub const MIN_SOFT_SUM: u8 = 1 + ACE_BONUS + 1;
/// The smallest hard sum a hand can show (two twos).
pub const MIN_HARD_SUM: u8 = 4;
/// Cards of a soft 21 that is not a natural: an ace and two fives.
pub const SOFT_21: [u8; 3] = [1, 5, 5];
/// Cards of a hard 21 without an ace.
pub const HARD_21: [u8; 3] = [10, 9, 2];

/// The player's cards for a game started at `(sum, usable)`, the fewest that give that
/// observation without being a natural (so a started soft 21 scores as a soft 21 reached by
/// hitting, as `fastgym.dp` values it):
///
/// | state          | cards               |
/// |----------------|---------------------|
/// | hard 4 to 11   | 2 and `sum - 2`     |
/// | hard 12 to 20  | 10 and `sum - 10`   |
/// | hard 21        | 10, 9, 2            |
/// | soft 12 to 20  | ace and `sum - 11`  |
/// | soft 21        | ace, 5, 5           |
///
/// A hard hand has no ace, so what follows depends on the observation alone.
pub fn start_hand(sum: u8, usable: bool) -> Result<Hand, StartError> {
    let bad = StartError::PlayerSum { sum: i64::from(sum), usable };
    let hand = match (usable, sum) {
        (true, BLACKJACK) => Hand::from_cards(&SOFT_21),
        (true, s) if (MIN_SOFT_SUM..BLACKJACK).contains(&s) => Hand::from_cards(&[1, s - ACE_BONUS - 1]),
        (false, BLACKJACK) => Hand::from_cards(&HARD_21),
        (false, s) if (MIN_HARD_SUM..=11).contains(&s) => Hand::from_cards(&[2, s - 2]),
        (false, s) if (12..BLACKJACK).contains(&s) => Hand::from_cards(&[10, s - 10]),
        _ => return Err(bad),
    };
    debug_assert_eq!((hand.sum(), hand.usable_ace()), (sum, usable));
    Ok(hand)
}

/// `float(a > b) - float(a < b)`, worked out in integers and converted once (the same -1,
/// 0 or 1) so the compiler has no constant to pick with a jump: who wins a hand is as good
/// as random, and a jump on it is mispredicted often.
#[inline(always)]
fn cmp(a: u8, b: u8) -> f64 {
    f64::from(i32::from(a > b) - i32::from(a < b))
}

/// The game under one set of [`Rules`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Blackjack {
    pub rules: Rules,
}

impl Blackjack {
    pub fn new(natural: bool, sab: bool) -> Self {
        Blackjack { rules: Rules { natural, sab } }
    }

    /// Deals a new game: dealer's two cards, player's two, then the face-up card's picture.
    #[inline(always)]
    pub fn reset(&self, rng: &mut Generator) -> State {
        let mut dealer = Hand::EMPTY;
        dealer.push(draw_card(rng));
        dealer.push(draw_card(rng));
        let mut player = Hand::EMPTY;
        player.push(draw_card(rng));
        player.push(draw_card(rng));
        let suit = rng.choice_index(SUITS.len()) as u8;
        let face = if dealer.cards[0] == 10 { rng.choice_index(FACES.len()) as u8 } else { 0 };
        State { player, dealer, suit, face, over: false }
    }

    /// Deals a game that starts at the observation `(sum, dealer_card, usable)`: the player
    /// holds [`start_hand`], the dealer's face-up card is `dealer_card`. The draws are those
    /// of [`Blackjack::reset`] less the cards given: the dealer's hidden card, then the
    /// face-up card's suit and, when it counts ten, its picture. The state is checked before
    /// anything is drawn.
    pub fn reset_to(&self, sum: u8, dealer_card: u8, usable: bool, rng: &mut Generator) -> Result<State, StartError> {
        if !(1..=10).contains(&dealer_card) {
            return Err(StartError::DealerCard(i64::from(dealer_card)));
        }
        let player = start_hand(sum, usable)?;
        Ok(self.deal_from(player, dealer_card, rng))
    }

    /// [`Blackjack::reset_to`] for a hand and card already checked.
    #[inline(always)]
    pub fn deal_from(&self, player: Hand, dealer_card: u8, rng: &mut Generator) -> State {
        let mut dealer = Hand::EMPTY;
        dealer.push(dealer_card);
        dealer.push(draw_card(rng));
        let suit = rng.choice_index(SUITS.len()) as u8;
        let face = if dealer_card == 10 { rng.choice_index(FACES.len()) as u8 } else { 0 };
        State { player, dealer, suit, face, over: false }
    }

    /// The reward for sticking with `player` once the dealer has finished `dealer`.
    #[inline(always)]
    pub fn stick_reward(&self, player: &Hand, dealer: &Hand) -> f64 {
        let reward = cmp(player.score(), dealer.score());
        if self.rules.sab && player.is_natural() && !dealer.is_natural() {
            1.0
        } else if !self.rules.sab && self.rules.natural && player.is_natural() && reward == 1.0 {
            1.5
        } else {
            reward
        }
    }

    /// The pure step: `action` 1 hits, 0 sticks (any other value is the caller's error).
    #[inline(always)]
    pub fn step(&self, state: &State, action: usize, rng: &mut Generator) -> Transition<State> {
        let mut next = *state;
        let o = self.step_in_place(&mut next, action, rng);
        Transition { state: next, reward: o.reward, terminated: o.terminated, truncated: false }
    }

    /// [`Blackjack::step`] writing the next state over `state`, for loops that keep one
    /// state and should not copy it.
    #[inline(always)]
    pub fn step_in_place(&self, state: &mut State, action: usize, rng: &mut Generator) -> Outcome {
        if action == HIT {
            state.player.push(draw_card(rng));
            let bust = state.player.is_bust();
            Outcome { reward: if bust { -1.0 } else { 0.0 }, terminated: bust, truncated: false }
        } else {
            while state.dealer.sum() < DEALER_STANDS_AT {
                state.dealer.push(draw_card(rng));
            }
            let reward = self.stick_reward(&state.player, &state.dealer);
            Outcome { reward, terminated: true, truncated: false }
        }
    }
}

/// The flat index of an observation `(sum, dealer, usable)` in `0..N_OBS`.
#[inline(always)]
pub fn obs_index(sum: u8, dealer: u8, usable: bool) -> usize {
    ((sum as usize).min(OBS_SUMS - 1) * OBS_DEALER + dealer as usize) * OBS_ACE + usize::from(usable)
}

/// The observation `(sum, dealer, usable)` at a flat index.
pub fn obs_from_index(index: usize) -> (u8, u8, bool) {
    let usable = index % OBS_ACE == 1;
    let rest = index / OBS_ACE;
    ((rest / OBS_DEALER) as u8, (rest % OBS_DEALER) as u8, usable)
}

/// Blackjack-v1 on the generic env shape: the params are the [`Blackjack`] rules, the
/// state a [`State`], the action 0 (stick) or 1 (hit), the observation three ints.
pub struct BlackjackEnv;

/// The cards of a hand as a list of ints.
fn cards_value(h: &Hand) -> Value {
    Value::List(h.cards().iter().map(|&c| Value::Int(i64::from(c))).collect())
}

/// A hand of card values 1 to 10 (at most [`MAX_CARDS`]).
fn hand_of(what: &str, v: &Value) -> Result<Hand> {
    let bad = || Error::Value(format!("{what}: expected a list of at most {MAX_CARDS} card values 1 to 10, got {v}"));
    let Value::List(items) = v else { return Err(bad()) };
    if items.len() > MAX_CARDS {
        return Err(bad());
    }
    let mut hand = Hand::EMPTY;
    for item in items {
        match *item {
            Value::Int(c @ 1..=10) => hand.push(c as u8),
            _ => return Err(bad()),
        }
    }
    Ok(hand)
}

/// The index in `letters` of the one-letter string `v`.
fn letter_of(what: &str, letters: &[char], v: &Value) -> Result<u8> {
    let found = match v {
        Value::Str(s) => letters.iter().position(|&c| s.len() == 1 && s.starts_with(c)),
        _ => None,
    };
    found.map(|i| i as u8).ok_or_else(|| Error::Value(format!("{what}: expected one of {letters:?}, got {v}")))
}

/// The start of `options={"state": (player_sum, dealer_card, usable_ace)}`: the player's
/// hand ([`start_hand`]) and the dealer's face-up card, checked as [`Blackjack::reset_to`] checks.
fn start_option(v: &Value) -> Result<(Hand, u8)> {
    let form = || {
        Error::Value(format!("options['state'] must be a (player_sum, dealer_card, usable_ace) tuple of ints, got {v}"))
    };
    let Value::List(items) = v else { return Err(form()) };
    let [sum, dealer, usable] = items.as_slice() else { return Err(form()) };
    let int = |x: &Value| match *x {
        Value::Int(i) => Ok(i),
        Value::Bool(b) => Ok(i64::from(b)),
        _ => Err(form()),
    };
    let (sum, dealer, usable) = (int(sum)?, int(dealer)?, int(usable)?);
    if !(0..=1).contains(&usable) {
        return Err(Error::Value(format!("usable_ace must be 0 or 1 (or a bool), got {usable} in state {v}")));
    }
    let refuse = |e: StartError| Error::Value(format!("cannot start Blackjack at ({sum}, {dealer}, {usable}): {e}"));
    let Ok(dealer_card @ 1..=10) = u8::try_from(dealer) else {
        return Err(refuse(StartError::DealerCard(dealer)));
    };
    let bad_sum = StartError::PlayerSum { sum, usable: usable == 1 };
    let sum = u8::try_from(sum).map_err(|_| refuse(bad_sum))?;
    Ok((start_hand(sum, usable == 1).map_err(refuse)?, dealer_card))
}

impl Env for BlackjackEnv {
    type Params = Blackjack;
    type State = State;
    type Action = u8;
    type Obs = i64;
    type Info = ();
    /// The start of a game dealt at a chosen observation (the `state` reset option).
    type Options = Option<(Hand, u8)>;
    const OBS_LEN: usize = 3;

    #[inline(always)]
    fn reset(p: &Blackjack, rng: &mut Generator, o: &Option<(Hand, u8)>) -> Result<(State, ())> {
        Ok((
            match *o {
                None => p.reset(rng),
                Some((hand, dealer_card)) => p.deal_from(hand, dealer_card, rng),
            },
            (),
        ))
    }

    /// Gymnasium's step, also after the game has ended (a hit draws and busts again, a
    /// stick scores the hands again).
    #[inline(always)]
    fn step(p: &Blackjack, state: &mut State, action: u8, rng: &mut Generator) -> (Outcome, ()) {
        let o = p.step_in_place(state, usize::from(action), rng);
        state.over |= o.terminated;
        (o, ())
    }

    #[inline(always)]
    fn write_obs(_p: &Blackjack, state: &State, out: &mut [i64]) {
        let (sum, dealer, usable) = state.obs();
        out.copy_from_slice(&[i64::from(sum), i64::from(dealer), i64::from(usable)]);
    }
}

impl Described for BlackjackEnv {
    const NAME: &'static str = "Blackjack";
    const PARAMS: &'static [Field<Blackjack>] =
        &[bool_field!(Blackjack, "natural", rules.natural), bool_field!(Blackjack, "sab", rules.sab)];
    const STATE: &'static [Field<State>] = &[
        Field {
            name: "player",
            get: |s| cards_value(&s.player),
            set: |s, v| {
                s.player = hand_of("player", v)?;
                Ok(())
            },
        },
        Field {
            name: "dealer",
            get: |s| cards_value(&s.dealer),
            set: |s, v| {
                s.dealer = hand_of("dealer", v)?;
                Ok(())
            },
        },
        Field {
            name: "suit",
            get: |s| Value::Str(SUITS[s.suit as usize % SUITS.len()].to_string()),
            set: |s, v| {
                s.suit = letter_of("suit", &SUITS, v)?;
                Ok(())
            },
        },
        Field {
            name: "face",
            get: |s| Value::Str(FACES[s.face as usize % FACES.len()].to_string()),
            set: |s, v| {
                s.face = letter_of("face", &FACES, v)?;
                Ok(())
            },
        },
        bool_field!(State, "over", over),
    ];
    const INFO: &'static [Field<()>] = &[];
    /// Gymnasium's step asserts `action_space.contains(action)`.
    const ACTIONS: ActionSpace = ActionSpace::Discrete { n: N_ACTIONS, strict: true };
    const OBS: ObsSpace = ObsSpace::Tuple;
    const STEP_DRAWS: bool = true;

    fn default_params() -> Blackjack {
        Blackjack::default()
    }

    #[inline(always)]
    fn action(raw: RawAction) -> Result<u8> {
        super::describe::discrete_u8(Self::NAME, raw)
    }

    /// `None`, or the value of the `state` option: `(player_sum, dealer_card, usable_ace)`.
    fn options(v: &Value) -> Result<Option<(Hand, u8)>> {
        match v {
            Value::None => Ok(None),
            v => start_option(v).map(Some),
        }
    }

    fn render(_p: &Blackjack, s: &State) -> Canvas {
        let (sum, dealer, usable) = s.obs();
        blackjack_frame(sum, dealer, usable, &s.dealer_card_name())
    }
}

impl Tabular for BlackjackEnv {
    fn n_obs(_p: &Blackjack) -> usize {
        N_OBS
    }

    fn n_actions(_p: &Blackjack) -> usize {
        N_ACTIONS
    }

    #[inline(always)]
    fn obs_index(_p: &Blackjack, state: &State) -> usize {
        let (s, d, u) = state.obs();
        obs_index(s, d, u)
    }

    #[inline(always)]
    fn action_of(a: usize) -> u8 {
        a as u8
    }

    #[inline(always)]
    fn reset_default(p: &Blackjack, rng: &mut Generator) -> State {
        p.reset(rng)
    }
}

impl Starts for BlackjackEnv {
    /// The player's hand and the dealer's face-up card.
    type Start = (Hand, u8);

    fn prepare_start(_p: &Blackjack, obs: usize) -> Option<(Hand, u8)> {
        if obs >= N_OBS {
            return None;
        }
        let (sum, dealer, usable) = obs_from_index(obs);
        let hand = start_hand(sum, usable).ok()?;
        (1..=10).contains(&dealer).then_some((hand, dealer))
    }

    #[inline(always)]
    fn start_from(p: &Blackjack, start: &(Hand, u8), rng: &mut Generator) -> State {
        p.deal_from(start.0, start.1, rng)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn usable_ace_counts_eleven_until_it_would_bust() {
        let soft = Hand::from_cards(&[1, 6]);
        assert!(soft.usable_ace());
        assert_eq!(soft.sum(), 17);
        let hard = Hand::from_cards(&[1, 6, 9]);
        assert!(!hard.usable_ace());
        assert_eq!(hard.sum(), 16);
    }

    #[test]
    fn natural_is_two_cards_ace_and_ten() {
        assert!(Hand::from_cards(&[10, 1]).is_natural());
        assert!(!Hand::from_cards(&[5, 5, 1]).is_natural());
    }

    #[test]
    fn sab_natural_beats_a_three_card_21_and_draws_with_a_natural() {
        let sab = Blackjack::new(false, true);
        let natural = Hand::from_cards(&[1, 10]);
        assert_eq!(sab.stick_reward(&natural, &Hand::from_cards(&[7, 4, 10])), 1.0);
        assert_eq!(sab.stick_reward(&natural, &Hand::from_cards(&[10, 1])), 0.0);
        let plain = Blackjack::new(false, false);
        assert_eq!(plain.stick_reward(&natural, &Hand::from_cards(&[7, 4, 10])), 0.0);
        let paid = Blackjack::new(true, false);
        assert_eq!(paid.stick_reward(&natural, &Hand::from_cards(&[10, 9])), 1.5);
    }

    #[test]
    fn dealer_draws_to_seventeen() {
        let game = Blackjack::default();
        let mut rng = Generator::from_seed(1);
        for _ in 0..1000 {
            let s = game.reset(&mut rng);
            let t = game.step(&s, STICK, &mut rng);
            assert!(t.terminated);
            assert!(t.state.dealer.sum() >= DEALER_STANDS_AT);
        }
    }

    #[test]
    fn reset_to_starts_at_the_state_and_draws_as_a_deal_less_the_given_cards() {
        let game = Blackjack::default();
        for usable in [false, true] {
            let sums = if usable { 12..=21 } else { 4..=21 };
            for sum in sums {
                for d in 1..=10u8 {
                    let mut rng = Generator::from_seed(u128::from(sum) * 100 + u128::from(d));
                    let mut twin = rng;
                    let s = game.reset_to(sum, d, usable, &mut rng).unwrap();
                    assert_eq!(s.obs(), (sum, d, usable));
                    assert!(!s.player.is_natural());
                    // hidden card, suit, picture (for a ten): the same draws, in that order
                    assert_eq!(s.dealer.cards(), &[d, draw_card(&mut twin)]);
                    assert_eq!(s.suit as usize, twin.choice_index(4));
                    if d == 10 {
                        assert_eq!(s.face as usize, twin.choice_index(3));
                    }
                    assert_eq!(rng, twin);
                }
            }
        }
    }

    #[test]
    fn reset_to_refuses_states_no_hand_has_and_draws_nothing() {
        let game = Blackjack::default();
        let mut rng = Generator::from_seed(0);
        let before = rng;
        assert_eq!(game.reset_to(11, 5, true, &mut rng), Err(StartError::PlayerSum { sum: 11, usable: true }));
        assert_eq!(game.reset_to(22, 5, false, &mut rng), Err(StartError::PlayerSum { sum: 22, usable: false }));
        assert_eq!(game.reset_to(3, 5, false, &mut rng), Err(StartError::PlayerSum { sum: 3, usable: false }));
        assert_eq!(game.reset_to(15, 0, false, &mut rng), Err(StartError::DealerCard(0)));
        assert_eq!(game.reset_to(15, 11, false, &mut rng), Err(StartError::DealerCard(11)));
        assert_eq!(rng, before);
        assert!(StartError::DealerCard(11).to_string().contains("1 (ace) to 10"));
    }

    #[test]
    fn obs_index_round_trips() {
        for i in 0..N_OBS {
            let (s, d, u) = obs_from_index(i);
            assert_eq!(obs_index(s, d, u), i);
        }
    }

    #[test]
    fn a_batch_sub_env_is_the_single_env_and_starts_where_asked() {
        use crate::vector::{AutoresetMode, Batch};
        let game = Blackjack::new(false, true);
        let mut b = Batch::<BlackjackEnv>::seeded(game, 3, AutoresetMode::NextStep, None);
        let mut rng = Generator::from_seed(2);
        let mut s = game.reset(&mut rng);
        for k in 0..100 {
            let a = u8::from(k % 3 != 0);
            b.step(&[a, a, a]).unwrap();
            if b.info_from_reset[2] {
                s = game.reset(&mut rng);
            } else {
                let (o, ()) = BlackjackEnv::step(&game, &mut s, a, &mut rng);
                assert_eq!((b.rewards[2], b.terminated[2]), (o.reward, o.terminated));
            }
            assert_eq!(b.states[2], s);
            let (sum, dealer, usable) = s.obs();
            assert_eq!(&b.obs[6..9], &[i64::from(sum), i64::from(dealer), i64::from(usable)]);
        }
        let state = Value::List(vec![Value::Int(13), Value::Int(2), Value::Bool(false)]);
        b.reset(None, &BlackjackEnv::options(&state).unwrap()).unwrap();
        assert!(b.obs.chunks(3).all(|o| o == [13, 2, 0]));
    }

    #[test]
    fn a_step_after_the_end_is_gymnasiums_step() {
        let game = Blackjack::default();
        let mut rng = Generator::from_seed(5);
        let mut s = game.reset(&mut rng);
        let (o, ()) = BlackjackEnv::step(&game, &mut s, STICK as u8, &mut rng);
        assert!(o.terminated && s.over);
        let dealer = s.dealer;
        // Sticking again: the dealer already stands, so nothing is drawn and the score repeats.
        let before = rng;
        let (again, ()) = BlackjackEnv::step(&game, &mut s, STICK as u8, &mut rng);
        assert_eq!((again, s.dealer, rng), (o, dealer, before));
        // Hitting on: a card each time, bust and -1 once over 21.
        for _ in 0..10 {
            let (hit, ()) = BlackjackEnv::step(&game, &mut s, HIT as u8, &mut rng);
            assert_eq!(hit.terminated, s.player.is_bust());
        }
        assert!(s.player.is_bust() && s.over);
    }

    #[test]
    fn the_state_option_is_read_and_checked_before_anything_is_drawn() {
        let ints = |v: &[i64]| Value::List(v.iter().map(|&i| Value::Int(i)).collect());
        let (hand, card) = BlackjackEnv::options(&ints(&[16, 10, 0])).unwrap().unwrap();
        assert_eq!((hand.sum(), hand.usable_ace(), card), (16, false, 10));
        assert_eq!(BlackjackEnv::options(&Value::None), Ok(None));
        let e = BlackjackEnv::options(&ints(&[13, 12, 0])).unwrap_err().to_string();
        assert!(e.contains("cannot start Blackjack at (13, 12, 0)") && e.contains("dealer card 12"), "{e}");
        let e = BlackjackEnv::options(&ints(&[300, 2, 1])).unwrap_err().to_string();
        assert!(e.contains("at (300, 2, 1)") && e.contains("usable ace and sums to 300"), "{e}");
        let e = BlackjackEnv::options(&ints(&[-1, 5, 0])).unwrap_err().to_string();
        assert!(e.contains("player sum -1"), "{e}");
        assert!(BlackjackEnv::options(&ints(&[13, 2, 2]))
            .unwrap_err()
            .to_string()
            .contains("usable_ace must be 0 or 1"));
        let float = Value::List(vec![Value::Float(15.0), Value::Int(5), Value::Int(0)]);
        assert!(BlackjackEnv::options(&float).unwrap_err().to_string().contains("tuple of ints"));
        assert!(BlackjackEnv::options(&Value::Str("15,5,0".into())).is_err());
    }

    #[test]
    fn the_state_fields_round_trip_and_refuse_what_no_game_has() {
        let game = Blackjack::default();
        let mut rng = Generator::from_seed(9);
        for _ in 0..50 {
            let s = game.reset(&mut rng);
            let mut copy = State::default();
            for f in BlackjackEnv::STATE {
                (f.set)(&mut copy, &(f.get)(&s)).unwrap();
            }
            assert_eq!(copy, s);
        }
        let player = &BlackjackEnv::STATE[0];
        let mut s = State::default();
        assert!((player.set)(&mut s, &Value::List(vec![Value::Int(11)])).is_err());
        assert!((BlackjackEnv::STATE[2].set)(&mut s, &Value::Str("X".into())).is_err());
    }
}
