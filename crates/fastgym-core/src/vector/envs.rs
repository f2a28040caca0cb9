//! The envs not yet written as an [`Env`]: each a [`VecEnv`] (the env's own struct is its
//! parameters), which [`Legacy`] makes an [`Env`] for the batch.

use crate::envs::{self, Env, Outcome};
use crate::error::Result;
use crate::rng::Generator;
use std::marker::PhantomData;

/// An environment as a batch needs it: a pure reset and step over a `Copy` state, and its
/// observation written into a slice of `OBS_LEN` elements.
pub trait VecEnv: Sync {
    /// The state of one episode (`Default` only fills the rows of sub-envs not yet reset).
    type State: Copy + Default + Send + Sync;
    /// The action of one sub-env, already checked against the action space.
    type Action: Copy + Send + Sync;
    /// The element type of the observation array (`f32` for boxes, `i64` for discrete).
    type Obs: Copy + Default + Send + Sync;
    /// What a step or reset reports besides the observation (Gymnasium's `info`).
    type Info: Copy + Default + Send + Sync;
    /// Options of an explicit reset (e.g. the bounds of the uniform start); autoresets use
    /// the default.
    type Options: Copy + Default + Send + Sync;
    /// Number of observation elements per sub-env.
    const OBS_LEN: usize;

    fn reset(&self, rng: &mut Generator, options: &Self::Options) -> (Self::State, Self::Info);
    fn step(&self, state: &mut Self::State, action: Self::Action, rng: &mut Generator) -> (Outcome, Self::Info);
    fn write_obs(&self, state: &Self::State, out: &mut [Self::Obs]);

    /// Steps the sub-envs of a block (at most [`super::BLOCK`]) where `live` is true, writing each
    /// one's outcome; the others are left as they are. The default steps them one by one;
    /// an env whose step draws nothing can instead compute the whole block at once, so
    /// that the arithmetic of several sub-envs runs side by side.
    #[inline(always)]
    fn step_block(
        &self,
        states: &mut [Self::State],
        actions: &[Self::Action],
        live: &[bool],
        rngs: &mut [Option<Generator>],
        out: &mut [(Outcome, Self::Info)],
    ) {
        for i in 0..states.len() {
            if let (true, Some(rng)) = (live[i], rngs[i].as_mut()) {
                out[i] = self.step(&mut states[i], actions[i], rng);
            }
        }
    }
}

/// A [`VecEnv`] as an [`Env`], with the env's struct as its parameters.
pub struct Legacy<T>(PhantomData<T>);

impl<T: VecEnv + Clone + PartialEq + Send + 'static> Env for Legacy<T> {
    type Params = T;
    type State = T::State;
    type Action = T::Action;
    type Obs = T::Obs;
    type Info = T::Info;
    type Options = T::Options;
    const OBS_LEN: usize = T::OBS_LEN;

    #[inline(always)]
    fn reset(p: &T, rng: &mut Generator, options: &T::Options) -> Result<(T::State, T::Info)> {
        Ok(p.reset(rng, options))
    }

    #[inline(always)]
    fn step(p: &T, state: &mut T::State, action: T::Action, rng: &mut Generator) -> (Outcome, T::Info) {
        p.step(state, action, rng)
    }

    #[inline(always)]
    fn write_obs(p: &T, state: &T::State, out: &mut [T::Obs]) {
        p.write_obs(state, out)
    }

    #[inline(always)]
    fn step_block(
        params: &[T],
        uniform: bool,
        states: &mut [T::State],
        actions: &[T::Action],
        live: &[bool],
        rngs: &mut [Option<Generator>],
        out: &mut [(Outcome, T::Info)],
    ) {
        if uniform {
            return params[0].step_block(states, actions, live, rngs, out);
        }
        for i in 0..states.len() {
            if let (true, Some(rng)) = (live[i], rngs[i].as_mut()) {
                out[i] = params[i].step(&mut states[i], actions[i], rng);
            }
        }
    }
}

/// Blackjack: the observation `(player sum, dealer's card, usable ace)` as three integers.
/// An explicit reset may start at a given hand (`options={"state": ...}`): the player's
/// cards and the dealer's face-up card, already checked ([`start_hand`]).
///
/// [`start_hand`]: envs::blackjack::start_hand
impl VecEnv for envs::blackjack::Blackjack {
    type State = envs::blackjack::State;
    type Action = u8;
    type Obs = i64;
    type Info = ();
    type Options = Option<(envs::blackjack::Hand, u8)>;
    const OBS_LEN: usize = 3;

    #[inline(always)]
    fn reset(&self, rng: &mut Generator, o: &Self::Options) -> (Self::State, ()) {
        match *o {
            Some((player, dealer_card)) => (self.deal_from(player, dealer_card, rng), ()),
            None => (envs::blackjack::Blackjack::reset(self, rng), ()),
        }
    }

    #[inline(always)]
    fn step(&self, state: &mut Self::State, action: u8, rng: &mut Generator) -> (Outcome, ()) {
        (self.step_in_place(state, usize::from(action), rng), ())
    }

    #[inline(always)]
    fn write_obs(&self, state: &Self::State, out: &mut [i64]) {
        let (sum, dealer, usable) = state.obs();
        out[0] = i64::from(sum);
        out[1] = i64::from(dealer);
        out[2] = i64::from(usable);
    }
}

#[cfg(test)]
mod tests {
    use super::super::{AutoresetMode, Batch};
    use super::*;

    type B<E> = Batch<Legacy<E>>;
    use envs::blackjack::Blackjack;

    /// A batch of `n` sub-envs seeded `0..n`, reset.
    fn batch<E: VecEnv + Clone + PartialEq + Send + 'static>(env: E, n: usize, limit: Option<u64>) -> B<E> {
        let mut b = Batch::new(env, n, AutoresetMode::NextStep, limit);
        for (i, r) in b.rngs.iter_mut().enumerate() {
            *r = Some(Generator::from_seed(i as u128));
        }
        b.reset(None, &E::Options::default()).unwrap();
        b
    }

    #[test]
    fn a_blackjack_sub_env_is_the_single_env_and_starts_where_asked() {
        let env = Blackjack::new(false, true);
        let mut b = batch(env, 3, None);
        let mut rng = Generator::from_seed(2);
        let mut s = Blackjack::reset(&env, &mut rng);
        for k in 0..100 {
            let a = u8::from(k % 3 != 0);
            b.step(&[a, a, a]).unwrap();
            if b.info_from_reset[2] {
                s = Blackjack::reset(&env, &mut rng);
            } else {
                let t = env.step(&s, usize::from(a), &mut rng);
                assert_eq!(b.rewards[2], t.reward);
                assert_eq!(b.terminated[2], t.terminated);
                s = t.state;
            }
            assert_eq!(b.states[2], s);
            let (sum, dealer, usable) = s.obs();
            assert_eq!(&b.obs[6..9], &[i64::from(sum), i64::from(dealer), i64::from(usable)]);
        }
        let hand = envs::blackjack::start_hand(13, false).unwrap();
        b.reset(None, &Some((hand, 2))).unwrap();
        assert!(b.obs.chunks(3).all(|o| o == [13, 2, 0]));
    }
}
