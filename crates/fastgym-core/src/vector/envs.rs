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

/// The action codes of a MountainCar batch beyond `0..=2`: a NumPy unsigned zero of 1, 2, 4
/// or 8 bytes, whose `action - 1` Gymnasium computes in the action's own type, so that it
/// wraps round to the type's largest value (a `np.uint8(0)` pushes 255 units right).
pub const MOUNTAIN_CAR_UNSIGNED_ZERO: [u8; 4] = [3, 4, 5, 6];

/// MountainCar: the action is `0..=2`, or one of [`MOUNTAIN_CAR_UNSIGNED_ZERO`].
impl VecEnv for envs::mountain_car::MountainCar {
    type State = envs::mountain_car::State;
    type Action = u8;
    type Obs = f32;
    type Info = ();
    type Options = Option<(f64, f64)>;
    const OBS_LEN: usize = 2;

    #[inline(always)]
    fn reset(&self, rng: &mut Generator, o: &Option<(f64, f64)>) -> (Self::State, ()) {
        let (low, high) = o.unwrap_or((envs::mountain_car::RESET_LOW, envs::mountain_car::RESET_HIGH));
        (envs::mountain_car::State { position: rng.uniform(low, high), velocity: 0.0 }, ())
    }

    #[inline(always)]
    fn step(&self, state: &mut Self::State, action: u8, _rng: &mut Generator) -> (Outcome, ()) {
        let push = match action {
            3 => f64::from(u8::MAX),
            4 => f64::from(u16::MAX),
            5 => f64::from(u32::MAX),
            6 => u64::MAX as f64,
            a => f64::from(a) - 1.0,
        };
        let t = self.step_push(state, push);
        *state = t.state;
        (t.outcome(), ())
    }

    #[inline(always)]
    fn write_obs(&self, state: &Self::State, out: &mut [f32]) {
        out.copy_from_slice(&state.obs());
    }
}

impl VecEnv for envs::acrobot::Acrobot {
    type State = envs::acrobot::State;
    type Action = u8;
    type Obs = f32;
    type Info = ();
    type Options = Option<(f64, f64)>;
    const OBS_LEN: usize = envs::acrobot::OBS_DIM;

    #[inline(always)]
    fn reset(&self, rng: &mut Generator, o: &Option<(f64, f64)>) -> (Self::State, ()) {
        let (low, high) = o.unwrap_or((envs::acrobot::RESET_LOW, envs::acrobot::RESET_HIGH));
        let mut values = [0.0; 4];
        rng.uniform_fill(low, high, &mut values);
        (envs::acrobot::State { values: values.map(|v| f64::from(v as f32)), float32: true }, ())
    }

    #[inline(always)]
    fn step(&self, state: &mut Self::State, action: u8, rng: &mut Generator) -> (Outcome, ()) {
        let t = envs::acrobot::Acrobot::step(self, state, action as usize, rng);
        *state = t.state;
        (t.outcome(), ())
    }

    #[inline(always)]
    fn write_obs(&self, state: &Self::State, out: &mut [f32]) {
        out.copy_from_slice(&state.obs());
    }
}

/// The grid worlds whose state is a cell number and whose info is `prob` (a reset's is 1):
/// their own reset and step, the same for both.
macro_rules! grid_world {
    ($($env:ident)::+) => {
        impl VecEnv for $($env)::+ {
            type State = u32;
            type Action = u8;
            type Obs = i64;
            type Info = f64;
            type Options = ();
            const OBS_LEN: usize = 1;

            #[inline(always)]
            fn reset(&self, rng: &mut Generator, _: &()) -> (u32, f64) {
                ($($env)::+::reset(self, rng), 1.0)
            }

            #[inline(always)]
            fn step(&self, state: &mut u32, action: u8, rng: &mut Generator) -> (Outcome, f64) {
                let b = $($env)::+::step(self, state, action as usize, rng);
                (Outcome { reward: b.reward, terminated: b.terminated, truncated: false }, b.prob)
            }

            #[inline(always)]
            fn write_obs(&self, state: &u32, out: &mut [i64]) {
                out[0] = i64::from(*state);
            }
        }
    };
}

grid_world!(envs::frozen_lake::FrozenLake);
grid_world!(envs::cliff_walking::CliffWalking);

/// Taxi: the info is `prob` and `action_mask` (a reset's prob is 1.0).
impl VecEnv for envs::taxi::Taxi {
    type State = envs::taxi::State;
    type Action = u8;
    type Obs = i64;
    type Info = (f64, [i8; envs::taxi::N_ACTIONS]);
    type Options = ();
    const OBS_LEN: usize = 1;

    #[inline(always)]
    fn reset(&self, rng: &mut Generator, _: &()) -> (Self::State, Self::Info) {
        let s = envs::taxi::Taxi::reset(self, rng);
        (s, (1.0, envs::taxi::action_mask(s.s as usize)))
    }

    #[inline(always)]
    fn step(&self, state: &mut Self::State, action: u8, rng: &mut Generator) -> (Outcome, Self::Info) {
        let t = self.step_taxi(state, action as usize, rng);
        let out = Outcome { reward: f64::from(t.reward), terminated: t.terminated, truncated: false };
        (out, (t.prob, envs::taxi::action_mask(state.s as usize)))
    }

    #[inline(always)]
    fn write_obs(&self, state: &Self::State, out: &mut [i64]) {
        out[0] = i64::from(state.s);
    }
}

/// MountainCarContinuous: the action is Gymnasium's `action[0]` with the type it has there
/// (float32, float64 or integer, from the dtype of the actions array), which decides the
/// precision of the step. An explicit reset's options are `(low, high)` of the start.
///
/// The caller refuses what the single env refuses before stepping: a non-finite action,
/// and one whose cost `0.1 * action**2` overflows (Gymnasium's `math.pow` raises).
impl VecEnv for envs::continuous_mountain_car::ContinuousMountainCar {
    type State = envs::continuous_mountain_car::State;
    type Action = envs::continuous_mountain_car::Num;
    type Obs = f32;
    type Info = ();
    type Options = Option<(f64, f64)>;
    const OBS_LEN: usize = 2;

    #[inline(always)]
    fn reset(&self, rng: &mut Generator, o: &Option<(f64, f64)>) -> (Self::State, ()) {
        use envs::continuous_mountain_car::{ContinuousMountainCar, RESET_HIGH, RESET_LOW};
        let (low, high) = o.unwrap_or((RESET_LOW, RESET_HIGH));
        // The default bounds always pass; the caller checks explicit ones (a finite range)
        // before resetting, so the fallback (which draws nothing) is never taken.
        (ContinuousMountainCar::reset(self, rng, low, high).unwrap_or_default(), ())
    }

    #[inline(always)]
    fn step(&self, state: &mut Self::State, action: Self::Action, _rng: &mut Generator) -> (Outcome, ()) {
        match envs::continuous_mountain_car::ContinuousMountainCar::step(self, state, action) {
            Ok(t) => {
                *state = t.state;
                (t.outcome(), ())
            }
            // Refused by the caller beforehand (see above); the state is left as it was.
            Err(_) => (Outcome { reward: f64::NAN, terminated: false, truncated: false }, ()),
        }
    }

    #[inline(always)]
    fn write_obs(&self, state: &Self::State, out: &mut [f32]) {
        out.copy_from_slice(&state.obs());
    }
}

/// Pendulum: the action is the torque as given, in the precision of the actions array's
/// dtype ([`Torque::F32`] for float32, else [`Torque::F64`]), clipped by the step as
/// Gymnasium clips it. The state keeps the last clipped torque (Gymnasium's `last_u`,
/// None after a reset). An explicit reset's options are `(x_init, y_init)`.
///
/// [`Torque::F32`]: envs::pendulum::Torque::F32
/// [`Torque::F64`]: envs::pendulum::Torque::F64
impl VecEnv for envs::pendulum::Pendulum {
    type State = (envs::pendulum::State, Option<envs::pendulum::Torque>);
    type Action = envs::pendulum::Torque;
    type Obs = f32;
    type Info = ();
    type Options = Option<(f64, f64)>;
    const OBS_LEN: usize = envs::pendulum::OBS_DIM;

    #[inline(always)]
    fn reset(&self, rng: &mut Generator, o: &Option<(f64, f64)>) -> (Self::State, ()) {
        use envs::pendulum::{Pendulum, DEFAULT_X, DEFAULT_Y};
        let (x, y) = o.unwrap_or((DEFAULT_X, DEFAULT_Y));
        // The default bounds always pass; the caller checks explicit ones (NumPy's refusals)
        // before resetting, so the fallback (which draws nothing) is never taken.
        ((Pendulum::reset(self, rng, x, y).unwrap_or_default(), None), ())
    }

    #[inline(always)]
    fn step(&self, state: &mut Self::State, action: Self::Action, _rng: &mut Generator) -> (Outcome, ()) {
        let float32 = matches!(action, envs::pendulum::Torque::F32(_));
        let (t, torque) = envs::pendulum::Pendulum::step(self, &state.0, action.value(), float32);
        *state = (t.state, Some(torque));
        (t.outcome(), ())
    }

    #[inline(always)]
    fn write_obs(&self, state: &Self::State, out: &mut [f32]) {
        out.copy_from_slice(&state.0.obs());
    }
}

#[cfg(test)]
mod tests {
    use super::super::{AutoresetMode, Batch};
    use super::*;

    type B<E> = Batch<Legacy<E>>;
    use envs::continuous_mountain_car::{ContinuousMountainCar, Num, Ty, RESET_HIGH, RESET_LOW};
    use envs::pendulum::{Pendulum, Torque, DEFAULT_X, DEFAULT_Y};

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
    fn a_pendulum_sub_env_is_the_single_env_in_both_precisions() {
        let env = Pendulum::default();
        let mut b = batch(env, 2, Some(200));
        let mut rng = Generator::from_seed(1);
        let mut s = env.reset(&mut rng, DEFAULT_X, DEFAULT_Y).unwrap();
        assert_eq!(b.states[1], (s, None));
        for k in 0..50 {
            let u = (k as f64 * 0.37).sin() * 3.0;
            let float32 = k % 2 == 0;
            let a = if float32 { Torque::F32(u as f32) } else { Torque::F64(u) };
            b.step(&[a, a]).unwrap();
            let (t, torque) = env.step(&s, a.value(), float32);
            s = t.state;
            assert_eq!(b.states[1], (s, Some(torque)));
            assert_eq!(b.rewards[1].to_bits(), t.reward.to_bits());
            assert_eq!(&b.obs[3..6], &s.obs());
        }
    }

    #[test]
    fn a_continuous_mountain_car_sub_env_is_the_single_env() {
        let env = ContinuousMountainCar::default();
        let mut b = batch(env, 2, Some(999));
        let mut rng = Generator::from_seed(1);
        let mut s = env.reset(&mut rng, RESET_LOW, RESET_HIGH).unwrap();
        for k in 0..200 {
            let ty = [Ty::F32, Ty::F64, Ty::Int][k % 3];
            let v = if ty == Ty::Int { 1.0 } else { ((k as f64 * 0.1).cos() * 1.5) as f32 as f64 };
            let a = Num::new(v, ty);
            b.step(&[a, a]).unwrap();
            let t = env.step(&s, a).unwrap();
            s = t.state;
            assert_eq!(b.states[1], s);
            assert_eq!(b.rewards[1].to_bits(), t.reward.to_bits());
        }
    }
}
