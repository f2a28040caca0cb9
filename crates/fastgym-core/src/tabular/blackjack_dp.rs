//! Exact dynamic programming for Blackjack-v1: the action values of any policy, and the
//! optimal ones, computed from the rules with no sampling.
//!
//! The deck is infinite, so every card is an independent draw from [`CARD_PROBS`], and the
//! dealer's hidden card is independent of everything the player sees. Given the face-up
//! card, the dealer's final hand therefore has a fixed distribution
//! ([`dealer_distribution`]), and the player's observation `(sum, dealer card, usable ace)`
//! carries everything that matters for the rest of the game, except whether a soft 21 is a
//! natural (see below).
//!
//! Hitting never revisits an observation: a hard sum only grows, and a soft hand either
//! stays soft with a larger sum or turns into a hard hand of 12 or more. So one backward
//! pass over the decision observations, in the order hard 21..=12, soft 21..=12,
//! hard 11..=4, finds every successor's value before it is needed. [`evaluate`] takes the
//! expectation over a given policy at each observation, [`optimal`] the maximum.
//!
//! # Naturals
//!
//! A natural (an ace and a ten-count card, as the first two cards) is observed as
//! `(21, d, usable=1)`, the same observation as a soft 21 reached by hitting. Under
//! `natural` or `sab` rules the two score differently when sticking. The hand tables
//! (`q`, `v`, `policy`) describe the **non-natural** soft 21 at that observation: it is the
//! only kind of hand that can arrive there after a hit. The natural's own action values are
//! [`Solution::natural_q`]: sticking scores it as a natural, and hitting it continues exactly
//! as hitting a non-natural soft 21 does (the hand becomes a three-card hand of hard
//! 12..=21). The policy's action probabilities at `(21, d, 1)` apply to both.
//!
//! # What Monte Carlo estimates
//!
//! Every-visit Monte Carlo averages the return over every visit to an observation (or to an
//! observation and action), so at `(21, d, 1)` it estimates a mixture of the natural and the
//! soft 21, each weighted by how often the policy visits it. [`Solution::visits`] holds the
//! expected number of visits per game to each observation (exactly, by a forward pass from
//! the deal distribution through the policy's own hits), [`Solution::natural_visits`] the
//! part of them that are naturals, and [`Solution::observed_q`] / [`Solution::observed_v`]
//! the visit-weighted values: the limits of every-visit (and first-visit: no observation is
//! visited twice in a game) Monte Carlo prediction under the policy. They equal the hand
//! tables everywhere but at `(21, d, 1)`.

use super::argmax;
use crate::envs::blackjack::{
    self, obs_index, Blackjack, Hand, Rules, ACE_BONUS, BLACKJACK, CARD_PROBS, DEALER_STANDS_AT, HIT, N_ACTIONS, N_OBS,
    STICK,
};

/// The smallest and largest dealer face-up card (ace counts 1).
pub const DEALER_CARDS: std::ops::RangeInclusive<u8> = 1..=10;
/// The hard sums the player can have to decide at: two cards make at least 4 (2 + 2).
pub const HARD_SUMS: std::ops::RangeInclusive<u8> = 4..=BLACKJACK;
/// The soft sums the player can have to decide at: an ace counted 11 makes at least 12.
pub const SOFT_SUMS: std::ops::RangeInclusive<u8> = (1 + ACE_BONUS + 1)..=BLACKJACK;
/// The number of decision observations: 18 hard sums and 10 soft ones against 10 cards.
pub const N_DECISION_OBS: usize = (18 + 10) * 10;
/// The tolerance [`try_evaluate`] allows on each probability and on each row's sum.
pub const PROB_TOLERANCE: f64 = 1e-9;
/// The number of ways the dealer's hand can end: bust, 17..=21 without a natural, a natural.
pub const N_DEALER_OUTCOMES: usize = 2 + (BLACKJACK - DEALER_STANDS_AT + 1) as usize;
/// The highest raw total (aces as 1) a dealer can reach: 16 and a ten.
const DEALER_MAX_RAW: usize = (DEALER_STANDS_AT - 1 + 10) as usize;

/// How the dealer's hand ends, given the face-up card.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DealerDistribution {
    /// The probability of going bust.
    pub bust: f64,
    /// `stand[k - 17]`: the probability of finishing on `k` in 17..=21 without a natural.
    pub stand: [f64; N_DEALER_OUTCOMES - 2],
    /// The probability that the face-up and hidden cards are a natural (the dealer stands).
    pub natural: f64,
}

impl DealerDistribution {
    /// The probabilities in the order of [`DealerDistribution::outcome_hand`]: bust, 17..=21, natural.
    pub fn outcomes(&self) -> [f64; N_DEALER_OUTCOMES] {
        let mut out = [0.0; N_DEALER_OUTCOMES];
        out[0] = self.bust;
        out[1..N_DEALER_OUTCOMES - 1].copy_from_slice(&self.stand);
        out[N_DEALER_OUTCOMES - 1] = self.natural;
        out
    }

    /// The sum of all the probabilities (1 up to rounding).
    pub fn total(&self) -> f64 {
        self.outcomes().iter().sum()
    }

    /// A finished dealer hand ending as outcome `i` of [`DealerDistribution::outcomes`].
    pub fn outcome_hand(i: usize) -> Hand {
        match i {
            0 => Hand::from_cards(&[10, 6, 10]),
            i if i == N_DEALER_OUTCOMES - 1 => Hand::from_cards(&[1, 10]),
            i if i == N_DEALER_OUTCOMES - 2 => Hand::from_cards(&[10, 5, 6]),
            i => Hand::from_cards(&[10, DEALER_STANDS_AT - 10 + (i as u8 - 1)]),
        }
    }
}

/// The dealer's hand as the draw loop sees it: raw total (aces as 1) and whether it holds an ace.
fn dealer_sum(raw: usize, has_ace: bool) -> usize {
    if has_ace && raw + ACE_BONUS as usize <= BLACKJACK as usize {
        raw + ACE_BONUS as usize
    } else {
        raw
    }
}

/// The final distribution (bust, 17..=21) from every dealer hand `[raw][has_ace]`, for
/// hands that are not naturals. Drawing only raises `raw`, so fill from the top down.
fn dealer_finals() -> [[[f64; N_DEALER_OUTCOMES - 1]; 2]; DEALER_MAX_RAW + 1] {
    let mut table = [[[0.0; N_DEALER_OUTCOMES - 1]; 2]; DEALER_MAX_RAW + 1];
    for raw in (0..=DEALER_MAX_RAW).rev() {
        for has_ace in [true, false] {
            let sum = dealer_sum(raw, has_ace);
            let mut out = [0.0; N_DEALER_OUTCOMES - 1];
            if sum > BLACKJACK as usize {
                out[0] = 1.0;
            } else if sum >= DEALER_STANDS_AT as usize {
                out[1 + sum - DEALER_STANDS_AT as usize] = 1.0;
            } else {
                for card in DEALER_CARDS {
                    let next = &table[raw + card as usize][usize::from(has_ace || card == 1)];
                    for (o, n) in out.iter_mut().zip(next) {
                        *o += CARD_PROBS[card as usize] * n;
                    }
                }
            }
            table[raw][usize::from(has_ace)] = out;
        }
    }
    table
}

/// How the dealer's hand ends when the face-up card is `up` (1..=10): the hidden card is a
/// fresh draw, then the dealer hits while the sum is below 17 (standing on a soft 17).
pub fn dealer_distribution(up: u8) -> DealerDistribution {
    dealer_distributions()[up as usize]
}

/// [`dealer_distribution`] for every face-up card, indexed by the card (entry 0 is zero).
pub fn dealer_distributions() -> [DealerDistribution; 11] {
    let finals = dealer_finals();
    let mut out = [DealerDistribution::default(); 11];
    for up in DEALER_CARDS {
        let dist = &mut out[up as usize];
        for hidden in DEALER_CARDS {
            let p = CARD_PROBS[hidden as usize];
            if Hand::from_cards(&[up, hidden]).is_natural() {
                dist.natural += p;
                continue;
            }
            let end = &finals[(up + hidden) as usize][usize::from(up == 1 || hidden == 1)];
            dist.bust += p * end[0];
            for (s, e) in dist.stand.iter_mut().zip(&end[1..]) {
                *s += p * e;
            }
        }
    }
    out
}

/// Whether `(sum, dealer, usable)` is a decision observation: hard 4..=21 or soft 12..=21,
/// against a dealer card 1..=10.
pub fn is_decision(sum: u8, dealer: u8, usable: bool) -> bool {
    DEALER_CARDS.contains(&dealer) && if usable { SOFT_SUMS.contains(&sum) } else { HARD_SUMS.contains(&sum) }
}

/// The player's `(sum, usable)` pairs in backward-pass order: every hand a hit can reach
/// comes before the hand it was hit from.
fn backward_order() -> impl Iterator<Item = (u8, bool)> {
    let hard_high = (12..=BLACKJACK).rev().map(|s| (s, false));
    let soft = SOFT_SUMS.rev().map(|s| (s, true));
    let hard_low = (*HARD_SUMS.start()..12).rev().map(|s| (s, false));
    hard_high.chain(soft).chain(hard_low)
}

/// The decision observations `(sum, dealer, usable)`: hard 4..=21 and soft 12..=21 against
/// dealer cards 1..=10.
pub fn decision_observations() -> impl Iterator<Item = (u8, u8, bool)> {
    backward_order().flat_map(|(s, u)| DEALER_CARDS.map(move |d| (s, d, u)))
}

/// A non-natural hand with this sum and usable ace (sum 4..=21; soft sums 12..=21).
fn player_hand(sum: u8, usable: bool) -> Hand {
    let hand = match (usable, sum) {
        (true, BLACKJACK) => Hand::from_cards(&[1, 4, 6]),
        (true, s) => Hand::from_cards(&[1, s - 1 - ACE_BONUS]),
        (false, BLACKJACK) => Hand::from_cards(&[10, 9, 2]),
        (false, s) if s <= 12 => Hand::from_cards(&[2, s - 2]),
        (false, s) => Hand::from_cards(&[10, s - 10]),
    };
    debug_assert_eq!((hand.sum(), hand.usable_ace(), hand.is_natural()), (sum, usable, false));
    hand
}

/// Everything the backward pass needs under one set of rules.
struct Model {
    /// `stick[obs]`: the expected reward for sticking with a non-natural hand.
    stick: Vec<f64>,
    /// `natural_stick[d]`: the expected reward for sticking with a natural against `d`.
    natural_stick: [f64; 11],
}

impl Model {
    fn new(rules: Rules) -> Model {
        let game = Blackjack { rules };
        let dealer = dealer_distributions();
        let dealer_hands: Vec<Hand> = (0..N_DEALER_OUTCOMES).map(DealerDistribution::outcome_hand).collect();
        let expected = |player: &Hand, d: u8| -> f64 {
            dealer[d as usize].outcomes().iter().zip(&dealer_hands).map(|(p, h)| p * game.stick_reward(player, h)).sum()
        };
        let mut stick = vec![0.0; N_OBS];
        for (s, d, u) in decision_observations() {
            stick[obs_index(s, d, u)] = expected(&player_hand(s, u), d);
        }
        let mut natural_stick = [0.0; 11];
        let natural = Hand::from_cards(&[1, 10]);
        for d in DEALER_CARDS {
            natural_stick[d as usize] = expected(&natural, d);
        }
        Model { stick, natural_stick }
    }
}

/// The result of one backward pass.
#[derive(Clone, Debug, PartialEq)]
pub struct Solution {
    /// The rules solved under.
    pub rules: Rules,
    /// `q[obs_index(sum, dealer, usable) * 2 + action]`: the expected return of taking
    /// `action` (0 stick, 1 hit) at the observation and following the policy after. At
    /// `(21, d, 1)` this is the non-natural soft 21 (see the module's notes on naturals).
    /// Zero outside the decision observations.
    pub q: Vec<f64>,
    /// `v[obs_index(...)]`: the expected return of following the policy from the observation.
    pub v: Vec<f64>,
    /// The greedy action of `q` at each observation, ties going to stick (0); 0 outside the
    /// decision observations. For [`optimal`] this is an optimal policy.
    pub policy: Vec<usize>,
    /// The expected return of a whole game from the deal under the policy: player's two
    /// cards and the dealer's face-up card independent draws, a natural scored as one.
    pub start_value: f64,
    /// `natural_q[d][action]`: the action values of a natural against dealer card `d`
    /// (entry 0 is zero). Hitting a natural is worth what hitting a soft 21 is.
    pub natural_q: [[f64; N_ACTIONS]; 11],
    /// `visits[obs_index(...)]`: the expected number of visits per game to the observation
    /// under the policy, naturals included (each game visits an observation at most once, so
    /// this is also the probability of visiting it).
    pub visits: Vec<f64>,
    /// `natural_visits[d]`: the probability of being dealt a natural against dealer card `d`,
    /// the natural part of `visits` at `(21, d, 1)` (entry 0 is zero).
    pub natural_visits: [f64; 11],
    /// The action values every-visit Monte Carlo estimates under the policy: the hand values
    /// `q`, except at `(21, d, 1)`, where they are the natural's and the soft 21's weighted by
    /// their visits (a pair's visits are its observation's times the action's probability,
    /// which is the same for both kinds of hand).
    pub observed_q: Vec<f64>,
    /// The state values every-visit Monte Carlo estimates under the policy: `v`, except at
    /// `(21, d, 1)`, the visit-weighted average of the natural's and the soft 21's values.
    pub observed_v: Vec<f64>,
}

/// Why [`try_evaluate`] refused a policy.
#[derive(Clone, Debug, PartialEq)]
pub enum PolicyError {
    /// The policy does not have `N_OBS * 2` entries.
    WrongLength { expected: usize, got: usize },
    /// A probability at a decision observation is not a finite number in [0, 1].
    BadProbability { obs: (u8, u8, bool), action: usize, value: f64 },
    /// The probabilities at a decision observation do not sum to 1.
    RowSum { obs: (u8, u8, bool), sum: f64 },
}

impl std::fmt::Display for PolicyError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PolicyError::WrongLength { expected, got } => {
                write!(f, "the policy must have {expected} probabilities (N_OBS * 2), got {got}")
            }
            PolicyError::BadProbability { obs: (s, d, u), action, value } => write!(
                f,
                "the probability of action {action} at observation ({s}, {d}, {}) must be in [0, 1], got {value}",
                u8::from(*u)
            ),
            PolicyError::RowSum { obs: (s, d, u), sum } => write!(
                f,
                "the action probabilities at observation ({s}, {d}, {}) must sum to 1, they sum to {sum}",
                u8::from(*u)
            ),
        }
    }
}

impl std::error::Error for PolicyError {}

/// The backward pass: `value(obs, q)` turns an observation's action values into its value;
/// `probs` are the policy's action probabilities (`None`: the greedy policy of `q`), for the
/// visits.
fn solve(rules: Rules, value: impl Fn(usize, &[f64; N_ACTIONS]) -> f64, probs: Option<&[f64]>) -> Solution {
    let model = Model::new(rules);
    let mut q = vec![0.0; N_OBS * N_ACTIONS];
    let mut v = vec![0.0; N_OBS];
    let mut policy = vec![STICK; N_OBS];
    for (s, u) in backward_order() {
        // The hands one more card makes, with None for bust; the same against every dealer card.
        let hand = player_hand(s, u);
        let next: [Option<(u8, bool)>; 10] = std::array::from_fn(|i| {
            let mut h = hand;
            h.push(i as u8 + 1);
            (!h.is_bust()).then(|| (h.sum(), h.usable_ace()))
        });
        for d in DEALER_CARDS {
            let i = obs_index(s, d, u);
            let hit: f64 = next
                .iter()
                .zip(&CARD_PROBS[1..])
                .map(|(n, p)| p * n.map_or(-1.0, |(s2, u2)| v[obs_index(s2, d, u2)]))
                .sum();
            let qs = [model.stick[i], hit];
            q[i * N_ACTIONS + STICK] = qs[STICK];
            q[i * N_ACTIONS + HIT] = qs[HIT];
            v[i] = value(i, &qs);
            policy[i] = argmax(&qs);
        }
    }
    let mut natural_q = [[0.0; N_ACTIONS]; 11];
    for d in DEALER_CARDS {
        let i = obs_index(BLACKJACK, d, true);
        natural_q[d as usize] = [model.natural_stick[d as usize], q[i * N_ACTIONS + HIT]];
    }
    let mut sol = Solution {
        rules,
        q,
        v,
        policy,
        start_value: 0.0,
        natural_q,
        visits: vec![0.0; N_OBS],
        natural_visits: [0.0; 11],
        observed_q: Vec::new(),
        observed_v: Vec::new(),
    };
    sol.start_value = start_value(&sol, &model, |i, qs| value(i, qs));
    let natural_v: [f64; 11] =
        std::array::from_fn(|d| if d == 0 { 0.0 } else { value(obs_index(BLACKJACK, d as u8, true), &natural_q[d]) });
    (sol.visits, sol.natural_visits) = match probs {
        Some(p) => visits(|i| p[i * N_ACTIONS + HIT]),
        None => visits(|i| if sol.policy[i] == HIT { 1.0 } else { 0.0 }),
    };
    observe(&mut sol, &natural_v);
    sol
}

/// The expected visits per game to every observation when `hit(obs_index)` is the
/// probability of hitting there, and the natural part of them at `(21, d, 1)`: the deal
/// distribution (two player cards and the dealer's face-up card, independent draws), carried
/// forward through the hits in the reverse of the backward pass's order, so each
/// observation's visits are complete before it passes them on.
fn visits(hit: impl Fn(usize) -> f64) -> (Vec<f64>, [f64; 11]) {
    let mut n = vec![0.0; N_OBS];
    let mut natural = [0.0; 11];
    for d in DEALER_CARDS {
        for c1 in DEALER_CARDS {
            for c2 in DEALER_CARDS {
                let hand = Hand::from_cards(&[c1, c2]);
                let p = CARD_PROBS[d as usize] * CARD_PROBS[c1 as usize] * CARD_PROBS[c2 as usize];
                n[obs_index(hand.sum(), d, hand.usable_ace())] += p;
                if hand.is_natural() {
                    natural[d as usize] += p;
                }
            }
        }
    }
    let order: Vec<(u8, bool)> = backward_order().collect();
    for &(s, u) in order.iter().rev() {
        let hand = player_hand(s, u);
        for d in DEALER_CARDS {
            let i = obs_index(s, d, u);
            let flow = n[i] * hit(i);
            if flow == 0.0 {
                continue;
            }
            for card in DEALER_CARDS {
                let mut h = hand;
                h.push(card);
                if !h.is_bust() {
                    n[obs_index(h.sum(), d, h.usable_ace())] += flow * CARD_PROBS[card as usize];
                }
            }
        }
    }
    (n, natural)
}

/// Fills `observed_q` and `observed_v` from the hand tables, the natural's values and the visits.
fn observe(sol: &mut Solution, natural_v: &[f64; 11]) {
    sol.observed_q = sol.q.clone();
    sol.observed_v = sol.v.clone();
    for d in DEALER_CARDS {
        let i = obs_index(BLACKJACK, d, true);
        let (all, nat) = (sol.visits[i], sol.natural_visits[d as usize]);
        // A natural is dealt with positive probability against every card, so `all > 0`.
        let w = nat / all;
        for a in 0..N_ACTIONS {
            let k = i * N_ACTIONS + a;
            sol.observed_q[k] = w * sol.natural_q[d as usize][a] + (1.0 - w) * sol.q[k];
        }
        sol.observed_v[i] = w * natural_v[d as usize] + (1.0 - w) * sol.v[i];
    }
}

/// The expected return from the deal, `value` scoring a natural's two action values.
fn start_value(sol: &Solution, model: &Model, value: impl Fn(usize, &[f64; N_ACTIONS]) -> f64) -> f64 {
    let mut total = 0.0;
    for d in DEALER_CARDS {
        let mut given_d = 0.0;
        for c1 in DEALER_CARDS {
            for c2 in DEALER_CARDS {
                let hand = Hand::from_cards(&[c1, c2]);
                let i = obs_index(hand.sum(), d, hand.usable_ace());
                let g = if hand.is_natural() {
                    let qs = [model.natural_stick[d as usize], sol.q[i * N_ACTIONS + HIT]];
                    value(i, &qs)
                } else {
                    sol.v[i]
                };
                given_d += CARD_PROBS[c1 as usize] * CARD_PROBS[c2 as usize] * g;
            }
        }
        total += CARD_PROBS[d as usize] * given_d;
    }
    total
}

/// The exact action values of `policy`, which gives the probability of each action at each
/// observation: `policy[obs_index(sum, dealer, usable) * 2 + action]` (stick 0, hit 1).
/// Only the decision observations are read. At `(21, d, 1)` the probabilities apply to a
/// natural as well as to a soft 21 reached by hitting.
///
/// # Panics
/// If the policy is not a valid one; see [`try_evaluate`] for the checks.
pub fn evaluate(rules: Rules, policy: &[f64]) -> Solution {
    try_evaluate(rules, policy).unwrap_or_else(|e| panic!("{e}"))
}

/// [`evaluate`], refusing a policy of the wrong length, or whose probabilities at some
/// decision observation are not finite numbers in [0, 1] summing to 1 (each within
/// [`PROB_TOLERANCE`]).
pub fn try_evaluate(rules: Rules, policy: &[f64]) -> Result<Solution, PolicyError> {
    if policy.len() != N_OBS * N_ACTIONS {
        return Err(PolicyError::WrongLength { expected: N_OBS * N_ACTIONS, got: policy.len() });
    }
    for (s, d, u) in decision_observations() {
        let i = obs_index(s, d, u);
        let row = &policy[i * N_ACTIONS..(i + 1) * N_ACTIONS];
        for (action, &p) in row.iter().enumerate() {
            if !(p.is_finite() && (-PROB_TOLERANCE..=1.0 + PROB_TOLERANCE).contains(&p)) {
                return Err(PolicyError::BadProbability { obs: (s, d, u), action, value: p });
            }
        }
        let sum: f64 = row.iter().sum();
        if (sum - 1.0).abs() > PROB_TOLERANCE {
            return Err(PolicyError::RowSum { obs: (s, d, u), sum });
        }
    }
    Ok(solve(rules, |i, qs| policy[i * N_ACTIONS] * qs[STICK] + policy[i * N_ACTIONS + 1] * qs[HIT], Some(policy)))
}

/// The optimal action values (the Bellman optimality equation, solved by the same backward
/// pass with a maximum), and the greedy policy, ties going to stick. At `(21, d, 1)` sticking
/// is optimal for a natural as for any soft 21, so the policy's action there serves both.
pub fn optimal(rules: Rules) -> Solution {
    solve(rules, |_, qs| qs[argmax(qs)], None)
}

/// A deterministic policy as the probabilities [`evaluate`] takes: one action per
/// observation index (`actions[obs_index(...)]`) becomes probability 1 on that action.
pub fn deterministic(actions: &[usize]) -> Vec<f64> {
    let mut p = vec![0.0; actions.len() * N_ACTIONS];
    for (i, &a) in actions.iter().enumerate() {
        p[i * N_ACTIONS + a.min(N_ACTIONS - 1)] = 1.0;
    }
    p
}

/// The probabilities of the policy that sticks on `threshold` or more and hits below it.
pub fn stick_at(threshold: u8) -> Vec<f64> {
    deterministic(&(0..N_OBS).map(|i| usize::from(blackjack::obs_from_index(i).0 < threshold)).collect::<Vec<_>>())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::envs::blackjack::{obs_from_index, N_OBS};
    use crate::rng::Generator;

    const ALL_RULES: [Rules; 3] = [
        Rules { natural: false, sab: false },
        Rules { natural: true, sab: false },
        Rules { natural: false, sab: true },
    ];

    #[test]
    fn dealer_outcomes_sum_to_one() {
        for d in DEALER_CARDS {
            let dist = dealer_distribution(d);
            assert!((dist.total() - 1.0).abs() < 1e-14, "dealer {d}: {}", dist.total());
            assert!(dist.outcomes().iter().all(|&p| p >= 0.0));
        }
        assert_eq!(dealer_distribution(1).natural, 4.0 / 13.0);
        assert_eq!(dealer_distribution(10).natural, 1.0 / 13.0);
        assert!((2..=9).all(|d| dealer_distribution(d).natural == 0.0));
    }

    #[test]
    fn outcome_hands_score_as_labelled() {
        for i in 0..N_DEALER_OUTCOMES {
            let h = DealerDistribution::outcome_hand(i);
            assert!(h.sum() >= DEALER_STANDS_AT);
            match i {
                0 => assert!(h.is_bust()),
                i if i == N_DEALER_OUTCOMES - 1 => assert!(h.is_natural()),
                i => assert_eq!((h.score(), h.is_natural()), (DEALER_STANDS_AT + i as u8 - 1, false)),
            }
        }
    }

    #[test]
    fn dealer_distribution_matches_simulation() {
        let mut rng = Generator::from_seed(11);
        let n = 200_000;
        for up in [1u8, 6, 10] {
            let dist = dealer_distribution(up).outcomes();
            let mut counts = [0usize; N_DEALER_OUTCOMES];
            for _ in 0..n {
                let mut h = Hand::from_cards(&[up, blackjack::draw_card(&mut rng)]);
                let natural = h.is_natural();
                while h.sum() < DEALER_STANDS_AT {
                    h.push(blackjack::draw_card(&mut rng));
                }
                let o = if natural {
                    N_DEALER_OUTCOMES - 1
                } else if h.is_bust() {
                    0
                } else {
                    (h.sum() - DEALER_STANDS_AT) as usize + 1
                };
                counts[o] += 1;
            }
            for (p, &c) in dist.iter().zip(&counts) {
                let se = (p * (1.0 - p) / n as f64).sqrt();
                assert!((c as f64 / n as f64 - p).abs() <= 4.0 * se + 1e-12, "up {up}: {p} vs {c}/{n}");
            }
        }
    }

    #[test]
    fn backward_order_puts_successors_first() {
        let order: Vec<(u8, bool)> = backward_order().collect();
        assert_eq!(order.len() * 10, N_DECISION_OBS);
        for (k, &(s, u)) in order.iter().enumerate() {
            for c in 1..=10 {
                let mut h = player_hand(s, u);
                h.push(c);
                if !h.is_bust() {
                    let pos = order.iter().position(|&x| x == (h.sum(), h.usable_ace())).expect("a decision hand");
                    assert!(pos < k, "({s}, {u}) + {c} comes after it");
                }
            }
        }
    }

    #[test]
    fn the_deal_only_reaches_decision_observations() {
        for c1 in 1..=10 {
            for c2 in 1..=10 {
                let h = Hand::from_cards(&[c1, c2]);
                assert!(is_decision(h.sum(), 1, h.usable_ace()));
            }
        }
    }

    #[test]
    fn optimal_beats_other_policies() {
        for rules in ALL_RULES {
            let best = optimal(rules);
            let others = [stick_at(20), stick_at(17), stick_at(12), stick_at(4), stick_at(22), vec![0.5; N_OBS * 2]];
            for p in &others {
                let sol = evaluate(rules, p);
                assert!(best.start_value >= sol.start_value, "{rules:?}");
                for i in 0..N_OBS {
                    assert!(best.v[i] >= sol.v[i] - 1e-12, "{rules:?} at {:?}", obs_from_index(i));
                }
            }
        }
    }

    #[test]
    fn evaluating_the_optimal_policy_reproduces_its_values() {
        for rules in ALL_RULES {
            let best = optimal(rules);
            let again = evaluate(rules, &deterministic(&best.policy));
            for i in 0..N_OBS * 2 {
                assert!((best.q[i] - again.q[i]).abs() < 1e-12);
            }
            assert!((best.start_value - again.start_value).abs() < 1e-12);
            assert_eq!(best.policy, again.policy);
        }
    }

    #[test]
    fn values_are_zero_off_the_decision_observations_and_bounded_on_them() {
        for rules in ALL_RULES {
            let sol = optimal(rules);
            for i in 0..N_OBS {
                let (s, d, u) = obs_from_index(i);
                if is_decision(s, d, u) {
                    assert!((-1.0..=1.5).contains(&sol.v[i]));
                } else {
                    assert_eq!((sol.v[i], sol.q[2 * i], sol.q[2 * i + 1], sol.policy[i]), (0.0, 0.0, 0.0, 0));
                }
            }
        }
    }

    #[test]
    fn sticking_is_optimal_for_a_natural() {
        for rules in ALL_RULES {
            let model = Model::new(rules);
            let sol = optimal(rules);
            for d in DEALER_CARDS {
                let i = obs_index(21, d, true);
                assert_eq!(sol.policy[i], STICK);
                assert!(model.natural_stick[d as usize] >= sol.q[i * 2 + HIT]);
                assert!(model.natural_stick[d as usize] >= model.stick[i]);
            }
        }
    }

    #[test]
    fn a_natural_pays_under_natural_and_sab_only() {
        let plain = optimal(Rules::default());
        let natural = optimal(Rules { natural: true, sab: false });
        let sab = optimal(Rules { natural: false, sab: true });
        let both = optimal(Rules { natural: true, sab: true });
        assert_eq!(plain.q, natural.q);
        assert_eq!(plain.q, sab.q);
        assert_eq!(sab, Solution { rules: sab.rules, ..both.clone() });
        assert!(natural.start_value > sab.start_value && sab.start_value > plain.start_value);
    }

    #[test]
    fn bad_policies_are_refused() {
        let r = Rules::default();
        assert!(matches!(try_evaluate(r, &[0.5; 3]), Err(PolicyError::WrongLength { got: 3, .. })));
        let mut p = stick_at(20);
        p[obs_index(15, 3, false) * 2] = f64::NAN;
        assert!(matches!(try_evaluate(r, &p), Err(PolicyError::BadProbability { obs: (15, 3, false), .. })));
        let mut p = stick_at(20);
        p[obs_index(15, 3, true) * 2] = 0.5;
        assert!(matches!(try_evaluate(r, &p), Err(PolicyError::RowSum { obs: (15, 3, true), .. })));
        let mut p = stick_at(20);
        p[obs_index(12, 3, false) * 2] = -1.0;
        p[obs_index(12, 3, false) * 2 + 1] = 2.0;
        assert!(matches!(try_evaluate(r, &p), Err(PolicyError::BadProbability { .. })));
        // Entries off the decision observations are not read.
        let mut p = stick_at(20);
        p[obs_index(3, 3, false) * 2] = f64::NAN;
        assert!(try_evaluate(r, &p).is_ok());
    }

    /// Plays `n` games of `actions` with the env's own step, returning mean and standard error.
    fn simulate(rules: Rules, actions: &[usize], n: usize, seed: u128) -> (f64, f64) {
        let game = Blackjack { rules };
        let mut rng = Generator::from_seed(seed);
        let (mut sum, mut sum_sq) = (0.0, 0.0);
        for _ in 0..n {
            let mut state = game.reset(&mut rng);
            let g = loop {
                let (s, d, u) = state.obs();
                let t = game.step(&state, actions[obs_index(s, d, u)], &mut rng);
                if t.terminated {
                    break t.reward;
                }
                state = t.state;
            };
            sum += g;
            sum_sq += g * g;
        }
        let mean = sum / n as f64;
        (mean, ((sum_sq / n as f64 - mean * mean) / n as f64).sqrt())
    }

    #[test]
    fn start_values_match_simulated_games() {
        let stick_at_20: Vec<usize> = (0..N_OBS).map(|i| usize::from(obs_from_index(i).0 < 20)).collect();
        for (k, rules) in ALL_RULES.into_iter().enumerate() {
            let n = 2_000_000;
            let exact = evaluate(rules, &deterministic(&stick_at_20)).start_value;
            let (mean, se) = simulate(rules, &stick_at_20, n, 100 + k as u128);
            assert!((mean - exact).abs() < 4.0 * se, "{rules:?} stick at 20: {mean} ± {se} vs {exact}");
            let best = optimal(rules);
            let (mean, se) = simulate(rules, &best.policy, n / 2, 200 + k as u128);
            assert!(
                (mean - best.start_value).abs() < 4.0 * se,
                "{rules:?} optimal: {mean} ± {se} vs {}",
                best.start_value
            );
        }
    }

    /// Plays `n` games of `actions` and returns, per observation, the visits, the sum of the
    /// returns that followed them and the sum of their squares (every visit).
    fn simulate_visits(rules: Rules, actions: &[usize], n: usize, seed: u128) -> Vec<(f64, f64, f64)> {
        let game = Blackjack { rules };
        let mut rng = Generator::from_seed(seed);
        let mut out = vec![(0.0, 0.0, 0.0); N_OBS];
        let mut seen = Vec::new();
        for _ in 0..n {
            let mut state = game.reset(&mut rng);
            seen.clear();
            let g = loop {
                let (s, d, u) = state.obs();
                let i = obs_index(s, d, u);
                seen.push(i);
                let t = game.step(&state, actions[i], &mut rng);
                if t.terminated {
                    break t.reward;
                }
                state = t.state;
            };
            // Blackjack's rewards come at the end, so every visit's return is the game's.
            for &i in &seen {
                out[i].0 += 1.0;
                out[i].1 += g;
                out[i].2 += g * g;
            }
        }
        out
    }

    #[test]
    fn visits_start_from_the_deal_and_follow_the_hits() {
        for rules in ALL_RULES {
            // A policy that always sticks visits exactly the deal: one observation per game.
            let sol = evaluate(rules, &stick_at(0));
            assert!((sol.visits.iter().sum::<f64>() - 1.0).abs() < 1e-12);
            for d in DEALER_CARDS {
                let nat = sol.natural_visits[d as usize];
                assert!((nat - CARD_PROBS[d as usize] * 2.0 * (1.0 / 13.0) * (4.0 / 13.0)).abs() < 1e-15);
                // Always sticking, a soft 21 only comes from the deal: it is all natural.
                let i = obs_index(21, d, true);
                assert!((sol.visits[i] - nat).abs() < 1e-15);
                assert_eq!(sol.observed_v[i], sol.natural_q[d as usize][STICK]);
            }
            // The observed tables differ from the hand tables only at (21, d, 1).
            let sol = optimal(rules);
            for i in 0..N_OBS {
                let (s, _, u) = obs_from_index(i);
                if !(s == 21 && u) {
                    assert_eq!(sol.observed_v[i], sol.v[i]);
                    assert_eq!(sol.observed_q[2 * i..2 * i + 2], sol.q[2 * i..2 * i + 2]);
                }
            }
        }
    }

    #[test]
    fn observed_values_are_what_every_visit_monte_carlo_averages() {
        let n = 1_000_000;
        // Tolerances: z standard errors, z the two-sided Bonferroni bound for a 1e-4 chance
        // of any false alarm over the observations checked (z = 5.3 for 2 x 280 checks).
        let z = 5.3;
        for (k, rules) in
            [Rules { natural: false, sab: true }, Rules { natural: true, sab: false }].into_iter().enumerate()
        {
            let stick_at_20: Vec<usize> = (0..N_OBS).map(|i| usize::from(obs_from_index(i).0 < 20)).collect();
            let best = optimal(rules);
            for (actions, sol) in [(stick_at_20.clone(), evaluate(rules, &stick_at(20))), (best.policy.clone(), best)] {
                let sim = simulate_visits(rules, &actions, n, 300 + k as u128);
                for (s, d, u) in decision_observations() {
                    let i = obs_index(s, d, u);
                    let (count, total, squares) = sim[i];
                    let p = sol.visits[i];
                    let se = (p * (1.0 - p) / n as f64).sqrt();
                    assert!((count / n as f64 - p).abs() <= z * se + 1e-12, "{rules:?} visits at {:?}", (s, d, u));
                    if count < 100.0 {
                        continue;
                    }
                    let mean = total / count;
                    let se = ((squares / count - mean * mean) / count).sqrt();
                    assert!(
                        (mean - sol.observed_v[i]).abs() <= z * se + 1e-12,
                        "{rules:?} at {:?}: MC {mean} ± {se} vs exact {}",
                        (s, d, u),
                        sol.observed_v[i]
                    );
                }
            }
        }
    }

    #[test]
    fn a_natural_makes_the_observed_soft_21_worth_more_under_sab() {
        let sol = optimal(Rules { natural: false, sab: true });
        for d in DEALER_CARDS {
            let i = obs_index(21, d, true);
            assert!(sol.natural_visits[d as usize] > 0.0 && sol.visits[i] > sol.natural_visits[d as usize]);
            assert!(sol.observed_v[i] > sol.v[i]);
            assert!(sol.observed_v[i] < sol.natural_q[d as usize][STICK]);
        }
    }
}
