//! Every env with the generic bindings of `env.rs`: one line each, naming the core's env,
//! its single-env class and its batch class (as envpool's `REGISTER`). A line's marks say
//! what else reaches the env through it: `#[tabular]` the native tabular algorithms (the env
//! implements `envs::Tabular`), `#[starts]` those that start episodes at a chosen
//! observation (it implements `tabular::mc::Starts`); see `tabular.rs`. `#[functions]` adds
//! the module functions an env has besides its classes (Gymnasium's functions of its module),
//! which its file under `registry/` defines as its single class's `add_functions`.

use crate::tabular::{seeded, OnStarts, OnTabular};
use fastgym_core::envs::Task;
use pyo3::prelude::*;

/// The classes of each env (`register_env!`), the `register` that adds them all, and
/// [`on_tabular`] / [`on_starts`], which hand an algorithm the env of a marked core.
macro_rules! registry {
    ($($(#[$mark:ident])* $env:ty => $single:ident $name:literal, $many:ident $batch_name:literal;)*) => {
        $(crate::register_env!($env, $single, $name, $many, $batch_name);)*

        pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
            $(
                m.add_class::<$single>()?;
                m.add_class::<$many>()?;
            )*
            $(functions!([$($mark)*] $single, m);)*
            crate::env::DirectStep::register(m.py(), vec![$($single::direct_step(m.py())?),*]);
            Ok(())
        }

        /// Runs `v` on the env of `core`, the core of an env marked `tabular`, with the
        /// core's current generator (which must be seeded).
        pub fn on_tabular<V: OnTabular>(py: Python<'_>, core: &Bound<'_, PyAny>, v: V) -> PyResult<V::Out> {
            let mut known: Vec<&'static str> = Vec::new();
            $(marked!([$($mark)*] tabular, $env, $single, $name, py, core, v, known);)*
            Err(crate::tabular::not_marked(core, "tabular", &known))
        }

        /// Runs `v` on the env of `core`, the core of an env marked `starts`.
        pub fn on_starts<V: OnStarts>(py: Python<'_>, core: &Bound<'_, PyAny>, v: V) -> PyResult<V::Out> {
            let mut known: Vec<&'static str> = Vec::new();
            $(marked!([$($mark)*] starts, $env, $single, $name, py, core, v, known);)*
            Err(crate::tabular::not_marked(core, "starts", &known))
        }
    };
}

/// In `on_tabular` / `on_starts`: hands `$v` the env if the line has the mark `$want` and
/// `$core` is its class.
macro_rules! marked {
    ([] $want:ident, $($rest:tt)*) => {};
    ([tabular $($more:ident)*] tabular, $($rest:tt)*) => { marked!(@hand $($rest)*); };
    ([starts $($more:ident)*] starts, $($rest:tt)*) => { marked!(@hand $($rest)*); };
    ([$other:ident $($more:ident)*] $want:ident, $($rest:tt)*) => { marked!([$($more)*] $want, $($rest)*); };
    (@hand $env:ty, $single:ident, $name:literal, $py:ident, $core:ident, $v:ident, $known:ident) => {
        $known.push($name);
        if let Ok(c) = $core.cast::<$single>() {
            let (params, rng) = {
                let mut c = c.try_borrow_mut()?;
                let rng = seeded($py, &mut c.0.slot)?;
                (c.0.params.clone(), rng)
            };
            return $v.on(Task::<$env>::new(params), rng);
        }
    };
}

/// In `register`: adds `$single`'s module functions if its line has the mark `functions`.
macro_rules! functions {
    ([] $single:ident, $m:ident) => {};
    ([functions $($more:ident)*] $single:ident, $m:ident) => { $single::add_functions($m)?; };
    ([$other:ident $($more:ident)*] $single:ident, $m:ident) => { functions!([$($more)*] $single, $m); };
}

mod frozen_lake;

registry! {
    fastgym_core::envs::cartpole::CartPoleEnv => CartPoleCore "CartPoleCore", CartPoleBatch "CartPoleBatch";
    fastgym_core::envs::mountain_car::MountainCarEnv => MountainCarCore "MountainCarCore", MountainCarBatch "MountainCarBatch";
    fastgym_core::envs::acrobot::AcrobotEnv => AcrobotCore "AcrobotCore", AcrobotBatch "AcrobotBatch";
    fastgym_core::envs::continuous_mountain_car::ContinuousMountainCarEnv => ContinuousMountainCarCore "ContinuousMountainCarCore", ContinuousMountainCarBatch "ContinuousMountainCarBatch";
    fastgym_core::envs::pendulum::PendulumEnv => PendulumCore "PendulumCore", PendulumBatch "PendulumBatch";
    fastgym_core::envs::lunar_lander::LunarLanderEnv<false> => LunarLanderCore "LunarLanderCore", LunarLanderBatch "LunarLanderBatch";
    fastgym_core::envs::lunar_lander::LunarLanderEnv<true> => LunarLanderContinuousCore "LunarLanderContinuousCore", LunarLanderContinuousBatch "LunarLanderContinuousBatch";
    fastgym_core::envs::bipedal_walker::BipedalWalkerEnv => BipedalWalkerCore "BipedalWalkerCore", BipedalWalkerBatch "BipedalWalkerBatch";
    fastgym_core::envs::car_racing::CarRacingEnv<true> => CarRacingCore "CarRacingCore", CarRacingBatch "CarRacingBatch";
    fastgym_core::envs::car_racing::CarRacingEnv<false> => CarRacingDiscreteCore "CarRacingDiscreteCore", CarRacingDiscreteBatch "CarRacingDiscreteBatch";
    #[tabular] #[functions] fastgym_core::envs::frozen_lake::FrozenLakeEnv => FrozenLakeCore "FrozenLakeCore", FrozenLakeBatch "FrozenLakeBatch";
    #[tabular] fastgym_core::envs::cliff_walking::CliffWalkingEnv => CliffWalkingCore "CliffWalkingCore", CliffWalkingBatch "CliffWalkingBatch";
    #[tabular] fastgym_core::envs::taxi::TaxiEnv => TaxiCore "TaxiCore", TaxiBatch "TaxiBatch";
    #[tabular] #[starts] fastgym_core::envs::blackjack::BlackjackEnv => BlackjackCore "BlackjackCore", BlackjackBatch "BlackjackBatch";
    #[tabular] #[starts] fastgym_core::envs::infinite_variance::InfiniteVarianceEnv => InfiniteVarianceCore "InfiniteVarianceCore", InfiniteVarianceBatch "InfiniteVarianceBatch";
}
