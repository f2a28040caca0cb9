//! The environments, one file each: constants named, and a pure step that the single env,
//! the batch and the tabular algorithms all share.

// The shared modules, declared here (their exported macros must not come from a macro's
// expansion); build.rs declares every other file of this directory, one env each.
pub mod describe;
pub mod grid;
pub mod libm;
pub mod num;
include!(concat!(env!("OUT_DIR"), "/envs_mods.rs"));

use crate::error::Result;
use crate::rng::Generator;

pub use describe::{ActionSpace, Described, Field, ObsSpace, RawAction, Value};

/// What one step of an environment gives back besides the next state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transition<S> {
    pub state: S,
    pub reward: f64,
    pub terminated: bool,
    pub truncated: bool,
}

impl<S> Transition<S> {
    /// The reward and flags.
    #[inline(always)]
    pub fn outcome(&self) -> Outcome {
        Outcome { reward: self.reward, terminated: self.terminated, truncated: self.truncated }
    }
}

/// A step's reward and flags, for steps that write the next state in place.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outcome {
    pub reward: f64,
    pub terminated: bool,
    pub truncated: bool,
}

/// An environment whose observations and actions are small integers: what the tabular
/// algorithms need. `obs_index` numbers every observation the env can emit in `0..n_obs()`.
pub trait DiscreteEnv {
    type State: Copy;
    fn n_obs(&self) -> usize;
    fn n_actions(&self) -> usize;
    fn reset(&self, rng: &mut Generator) -> Self::State;
    /// The pure step, writing the next state over `state`.
    fn step_in_place(&self, state: &mut Self::State, action: usize, rng: &mut Generator) -> Outcome;
    fn obs_index(&self, state: &Self::State) -> usize;
}

/// An [`Env`] whose observations and actions are small integers, as the tabular algorithms
/// see it. An env moved to the [`Env`] shape implements this instead of [`DiscreteEnv`];
/// [`Task`] then gives the algorithms their [`DiscreteEnv`].
pub trait Tabular: Env {
    /// The number of observations: [`Tabular::obs_index`] is below it.
    fn n_obs(p: &Self::Params) -> usize;
    /// The number of actions: the algorithms' actions are `0..n_actions`.
    fn n_actions(p: &Self::Params) -> usize;
    /// The number of the observation of `state`.
    fn obs_index(p: &Self::Params, state: &Self::State) -> usize;
    /// The env's action numbered `a` (below [`Tabular::n_actions`]).
    fn action_of(a: usize) -> Self::Action;
    /// A new episode with the default reset options (which every env accepts).
    fn reset_default(p: &Self::Params, rng: &mut Generator) -> Self::State;
}

/// A [`Tabular`] env with its parameters: what the tabular algorithms take.
pub struct Task<E: Tabular> {
    pub params: E::Params,
    env: std::marker::PhantomData<fn() -> E>,
}

impl<E: Tabular> Task<E> {
    pub fn new(params: E::Params) -> Self {
        Task { params, env: std::marker::PhantomData }
    }
}

impl<E: Tabular> Clone for Task<E> {
    fn clone(&self) -> Self {
        Task::new(self.params.clone())
    }
}

impl<E: Tabular> DiscreteEnv for Task<E>
where
    E::State: Copy,
{
    type State = E::State;

    fn n_obs(&self) -> usize {
        E::n_obs(&self.params)
    }

    fn n_actions(&self) -> usize {
        E::n_actions(&self.params)
    }

    #[inline(always)]
    fn reset(&self, rng: &mut Generator) -> E::State {
        E::reset_default(&self.params, rng)
    }

    #[inline(always)]
    fn step_in_place(&self, state: &mut E::State, action: usize, rng: &mut Generator) -> Outcome {
        E::step(&self.params, state, E::action_of(action), rng).0
    }

    #[inline(always)]
    fn obs_index(&self, state: &E::State) -> usize {
        E::obs_index(&self.params, state)
    }
}

/// The [`Env`] items of a toy-text env whose observation is its state's number `s` (FrozenLake,
/// CliffWalking, Taxi), written inside its `impl Env`: `u8` actions, one `i64` observation,
/// no reset options.
#[macro_export]
macro_rules! toy_text_env_items {
    () => {
        type Action = u8;
        type Obs = i64;
        type Options = ();
        const OBS_LEN: usize = 1;

        #[inline(always)]
        fn write_obs(_p: &Self::Params, state: &Self::State, out: &mut [i64]) {
            out[0] = i64::from(state.s);
        }
    };
}

/// The [`Tabular`] impl of a toy-text env `$env` whose observation is its state's number
/// `s` and whose actions are `u8`s (FrozenLake, CliffWalking, Taxi): the number of states
/// and the default reset are given as expressions of the parameters `$p` (and generator
/// `$rng`), as `n_obs = |p| ..., n_actions = N, reset = |p, rng| ...`.
#[macro_export]
macro_rules! toy_text_tabular {
    ($env:ty, n_obs = |$p:ident| $n_obs:expr, n_actions = $n_actions:expr, reset = |$rp:ident, $rng:ident| $reset:expr) => {
        impl $crate::envs::Tabular for $env {
            fn n_obs($p: &<$env as $crate::envs::Env>::Params) -> usize {
                $n_obs
            }

            fn n_actions(_p: &<$env as $crate::envs::Env>::Params) -> usize {
                $n_actions
            }

            #[inline(always)]
            fn obs_index(_p: &<$env as $crate::envs::Env>::Params, s: &<$env as $crate::envs::Env>::State) -> usize {
                s.s as usize
            }

            #[inline(always)]
            fn action_of(a: usize) -> u8 {
                a as u8
            }

            #[inline(always)]
            fn reset_default(
                $rp: &<$env as $crate::envs::Env>::Params,
                $rng: &mut $crate::rng::Generator,
            ) -> <$env as $crate::envs::Env>::State {
                $reset
            }
        }
    };
}

/// An environment as pure functions of its parameters, its state and a generator: what the
/// single env, the batch and the tabular algorithms share. The type implementing it is a
/// marker; [`Env::Params`] is the data (one value per sub-env in a batch).
pub trait Env: 'static {
    /// The task: physical constants, reward scheme, map, ... (`PartialEq` to tell whether
    /// the sub-envs of a batch all share one).
    type Params: Clone + PartialEq + Send + Sync;
    /// The state of one episode (`Default` only fills the rows of sub-envs not yet reset).
    /// `Clone`, not `Copy`: a state may own storage that is empty in most episodes
    /// (LunarLander's particles, which only a render mode makes).
    type State: Clone + Default + Send + Sync;
    /// The action of one step, already checked against the action space.
    type Action: Copy + Send + Sync;
    /// The element type of the observation (`f32` for boxes, `i64` for discrete).
    type Obs: Copy + Default + Send + Sync;
    /// What a step or reset reports besides the observation (Gymnasium's `info`).
    type Info: Copy + Default + Send + Sync;
    /// The options of an explicit reset (autoresets use the default).
    type Options: Copy + Default + Send + Sync;
    /// Number of observation elements.
    const OBS_LEN: usize;
    /// The fewest sub-envs a thread of a split batch step is given (a batch smaller than
    /// twice this is stepped by one thread): a part must take far longer to step than to
    /// hand to a thread. The default suits steps of tens of nanoseconds; an env whose step
    /// takes microseconds (the Box2D envs) sets a few.
    const PARALLEL_CHUNK: usize = crate::vector::MIN_CHUNK;
    /// How a split batch step is cut into parts. `None` (the default): one part of whole
    /// [`crate::vector::BLOCK`]s per thread, each thread stepping the same sub-envs from one
    /// step to the next (their data stays in its core's cache). `Some(k)`: parts of `k`
    /// sub-envs, each claimed by whichever thread is free, for an env whose sub-env step
    /// takes milliseconds (CarRacing's frame): the threads share the work however the
    /// machine's load delays one of them, and even a batch of 8 uses every thread.
    const PARALLEL_PART: Option<usize> = None;

    /// Whether `reset` would accept `options`, drawing nothing (the default options always pass).
    fn check_options(_p: &Self::Params, _options: &Self::Options) -> Result<()> {
        Ok(())
    }
    /// A new episode. Refuses (drawing nothing) what [`Env::check_options`] refuses.
    fn reset(p: &Self::Params, rng: &mut Generator, options: &Self::Options) -> Result<(Self::State, Self::Info)>;
    /// A new episode after `previous`, the env's last state (None before its first episode):
    /// [`Env::reset`], unless the env carries something from one episode into the next as
    /// Gymnasium's does (BipedalWalker keeps its Box2D world, whose broad phase numbers
    /// the new bodies from the nodes the last episode's freed).
    fn reset_after(
        p: &Self::Params,
        _previous: Option<&Self::State>,
        rng: &mut Generator,
        options: &Self::Options,
    ) -> Result<(Self::State, Self::Info)> {
        Self::reset(p, rng, options)
    }
    /// The pure step, writing the next state over `state`.
    fn step(
        p: &Self::Params,
        state: &mut Self::State,
        action: Self::Action,
        rng: &mut Generator,
    ) -> (Outcome, Self::Info);
    /// Writes the observation of `state` into `out` (`OBS_LEN` elements).
    fn write_obs(p: &Self::Params, state: &Self::State, out: &mut [Self::Obs]);

    /// Steps the sub-envs of a block (at most [`crate::vector::BLOCK`]) where `live` is true,
    /// `params[j]` being sub-env `j`'s (all equal when `uniform`), writing each one's outcome.
    /// The default steps them one by one; an env whose step draws nothing can compute the
    /// whole block at once, so that the arithmetic of several sub-envs runs side by side.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn step_block(
        params: &[Self::Params],
        _uniform: bool,
        states: &mut [Self::State],
        actions: &[Self::Action],
        live: &[bool],
        rngs: &mut [Option<Generator>],
        out: &mut [(Outcome, Self::Info)],
    ) {
        for i in 0..states.len() {
            if let (true, Some(rng)) = (live[i], rngs[i].as_mut()) {
                out[i] = Self::step(&params[i], &mut states[i], actions[i], rng);
            }
        }
    }
}
