//! The one-state MDP of Sutton & Barto's Example 5.5 (Figure 5.4), where ordinary
//! importance sampling has infinite variance.
//!
//! One nonterminal state `s`, two actions. `right` ends the episode with reward 0; `left`
//! returns to `s` with probability [`P_STAY`] (reward 0) and otherwise ends the episode with
//! reward [`LEFT_END_REWARD`]. The target policy of the example always goes left (so
//! `v(s) = 1` undiscounted); the behaviour policy picks either action with probability 1/2.
//!
//! Randomness, as a Gymnasium env draws it from `np_random`: one `random()` per `left`
//! (`random() < P_STAY` stays), none for `right` or at reset.

use super::{ActionSpace, Described, Env, Field, ObsSpace, Outcome, RawAction, Tabular, Transition, Value};
use crate::error::{Error, Result};
use crate::render::Canvas;
use crate::rng::Generator;
use crate::tabular::mc::Starts;

/// The nonterminal state `s`.
pub const S: usize = 0;
/// The terminal state, observed after the episode ends.
pub const TERMINAL: usize = 1;
/// Observation space `Discrete(2)`: `s` and the terminal state.
pub const N_OBS: usize = 2;
/// Action 0 goes left, action 1 goes right.
pub const LEFT: usize = 0;
pub const RIGHT: usize = 1;
pub const N_ACTIONS: usize = 2;
/// The probability that `left` leads back to `s`.
pub const P_STAY: f64 = 0.9;
/// The probability that `left` ends the episode.
pub const P_END: f64 = 1.0 - P_STAY;
/// The reward when `left` ends the episode.
pub const LEFT_END_REWARD: f64 = 1.0;
/// The reward of every other transition.
pub const OTHER_REWARD: f64 = 0.0;
/// `v(s)` under the always-left target policy, undiscounted: the episode ends with +1 surely.
pub const TARGET_VALUE: f64 = LEFT_END_REWARD;

/// The MDP: no parameters; the state is the observation index.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct InfiniteVariance;

impl InfiniteVariance {
    /// Every episode starts in `s`; nothing is drawn.
    #[inline(always)]
    pub fn reset(&self) -> usize {
        S
    }

    /// The pure step from `state` (the caller's error if it is the terminal state or the
    /// action is not 0 or 1: the terminal state stays terminal with reward 0).
    #[inline(always)]
    pub fn step(&self, state: usize, action: usize, rng: &mut Generator) -> Transition<usize> {
        let mut next = state;
        let o = self.step_in_place(&mut next, action, rng);
        Transition { state: next, reward: o.reward, terminated: o.terminated, truncated: false }
    }

    #[inline(always)]
    pub fn step_in_place(&self, state: &mut usize, action: usize, rng: &mut Generator) -> Outcome {
        if *state != S {
            return Outcome { reward: OTHER_REWARD, terminated: true, truncated: false };
        }
        if action == LEFT && rng.random() < P_STAY {
            Outcome { reward: OTHER_REWARD, terminated: false, truncated: false }
        } else {
            *state = TERMINAL;
            let reward = if action == LEFT { LEFT_END_REWARD } else { OTHER_REWARD };
            Outcome { reward, terminated: true, truncated: false }
        }
    }

    /// Gymnasium's toy-text model, `P[s][a] = [(prob, next_state, reward, terminated), ...]`.
    pub fn transitions(&self, state: usize, action: usize) -> Vec<(f64, usize, f64, bool)> {
        if state != S {
            return vec![(1.0, TERMINAL, OTHER_REWARD, true)];
        }
        if action == LEFT {
            vec![(P_STAY, S, OTHER_REWARD, false), (P_END, TERMINAL, LEFT_END_REWARD, true)]
        } else {
            vec![(1.0, TERMINAL, OTHER_REWARD, true)]
        }
    }
}

/// The MDP on the generic env shape: no parameters, the state is the observation (`s`).
pub struct InfiniteVarianceEnv;

impl Env for InfiniteVarianceEnv {
    type Params = InfiniteVariance;
    type State = usize;
    type Action = u8;
    type Obs = i64;
    type Info = ();
    /// The `state` reset option can only name `s`, where every episode starts anyway.
    type Options = ();
    const OBS_LEN: usize = 1;

    #[inline(always)]
    fn reset(p: &InfiniteVariance, _rng: &mut Generator, _o: &()) -> Result<(usize, ())> {
        Ok((p.reset(), ()))
    }

    /// The step; from the terminal state (a step after the end) it stays there with
    /// reward 0, drawing nothing.
    #[inline(always)]
    fn step(p: &InfiniteVariance, state: &mut usize, action: u8, rng: &mut Generator) -> (Outcome, ()) {
        (p.step_in_place(state, usize::from(action), rng), ())
    }

    #[inline(always)]
    fn write_obs(_p: &InfiniteVariance, state: &usize, out: &mut [i64]) {
        out[0] = *state as i64;
    }
}

impl Described for InfiniteVarianceEnv {
    const NAME: &'static str = "InfiniteVariance";
    const PARAMS: &'static [Field<InfiniteVariance>] = &[];
    const STATE: &'static [Field<usize>] = &[Field {
        name: "s",
        get: |s| Value::Int(*s as i64),
        set: |s, v| match *v {
            Value::Int(i @ 0..=1) => {
                *s = i as usize;
                Ok(())
            }
            _ => Err(Error::Value(format!("s: expected a state 0 (s) or 1 (terminal), got {v}"))),
        },
    }];
    const INFO: &'static [Field<()>] = &[];
    const ACTIONS: ActionSpace = ActionSpace::Discrete { n: N_ACTIONS, strict: false };
    const OBS: ObsSpace = ObsSpace::Discrete;
    const STEP_DRAWS: bool = true;

    fn default_params() -> InfiniteVariance {
        InfiniteVariance
    }

    #[inline(always)]
    fn action(raw: RawAction) -> Result<u8> {
        super::describe::discrete_u8(Self::NAME, raw)
    }

    /// `None`, or the value of the `state` option, which must be `s` (0).
    fn options(v: &Value) -> Result<()> {
        match *v {
            Value::None | Value::Int(0) => Ok(()),
            _ => Err(Error::Value(format!("InfiniteVariance starts only in s (state 0), got state {v}"))),
        }
    }

    /// No picture (the env draws itself only as text): an empty canvas.
    fn render(_p: &InfiniteVariance, _s: &usize) -> Canvas {
        Canvas::new(0, 0)
    }
}

impl Tabular for InfiniteVarianceEnv {
    fn n_obs(_p: &InfiniteVariance) -> usize {
        N_OBS
    }

    fn n_actions(_p: &InfiniteVariance) -> usize {
        N_ACTIONS
    }

    #[inline(always)]
    fn obs_index(_p: &InfiniteVariance, state: &usize) -> usize {
        *state
    }

    #[inline(always)]
    fn action_of(a: usize) -> u8 {
        a as u8
    }

    #[inline(always)]
    fn reset_default(p: &InfiniteVariance, _rng: &mut Generator) -> usize {
        p.reset()
    }
}

impl Starts for InfiniteVarianceEnv {
    type Start = ();

    fn prepare_start(_p: &InfiniteVariance, obs: usize) -> Option<()> {
        (obs == S).then_some(())
    }

    #[inline(always)]
    fn start_from(_p: &InfiniteVariance, _start: &(), _rng: &mut Generator) -> usize {
        S
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn right_ends_at_once_with_nothing_and_draws_nothing() {
        let mut rng = Generator::from_seed(0);
        let before = rng;
        let t = InfiniteVariance.step(S, RIGHT, &mut rng);
        assert_eq!((t.state, t.reward, t.terminated), (TERMINAL, 0.0, true));
        assert_eq!(rng, before);
    }

    #[test]
    fn left_stays_when_the_draw_is_below_p_stay() {
        let mut rng = Generator::from_seed(3);
        let mut twin = rng;
        let (mut stays, mut ends) = (0, 0);
        for _ in 0..100_000 {
            let t = InfiniteVariance.step(S, LEFT, &mut rng);
            let u = twin.random();
            assert_eq!(t.terminated, u >= P_STAY);
            if t.terminated {
                assert_eq!((t.state, t.reward), (TERMINAL, 1.0));
                ends += 1;
            } else {
                assert_eq!((t.state, t.reward), (S, 0.0));
                stays += 1;
            }
        }
        assert!((ends as f64 / (stays + ends) as f64 - P_END).abs() < 0.005);
    }

    #[test]
    fn the_model_sums_to_one_and_matches_the_step() {
        for a in [LEFT, RIGHT] {
            let total: f64 = InfiniteVariance.transitions(S, a).iter().map(|t| t.0).sum();
            assert!((total - 1.0).abs() < 1e-12);
        }
        assert_eq!(InfiniteVariance.transitions(S, LEFT)[1], (P_END, TERMINAL, 1.0, true));
    }
}
