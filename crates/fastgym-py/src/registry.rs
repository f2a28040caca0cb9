//! Every env with the generic bindings of `env.rs`: one line each, naming the core's env,
//! its single-env class and its batch class (as envpool's `REGISTER`).

use pyo3::prelude::*;

/// The classes of each env (`register_env!`) and the `register` that adds them all.
macro_rules! registry {
    ($($env:ty => $single:ident $name:literal, $many:ident $batch_name:literal;)*) => {
        $(crate::register_env!($env, $single, $name, $many, $batch_name);)*

        pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
            $(
                m.add_class::<$single>()?;
                m.add_class::<$many>()?;
            )*
            crate::env::DirectStep::register(m.py(), vec![$($single::direct_step(m.py())?),*]);
            Ok(())
        }
    };
}

registry! {
    fastgym_core::envs::cartpole::CartPoleEnv => CartPoleCore "CartPoleCore", CartPoleBatch "CartPoleBatch";
    fastgym_core::envs::mountain_car::MountainCarEnv => MountainCarCore "MountainCarCore", MountainCarBatch "MountainCarBatch";
    fastgym_core::envs::acrobot::AcrobotEnv => AcrobotCore "AcrobotCore", AcrobotBatch "AcrobotBatch";
    fastgym_core::envs::continuous_mountain_car::ContinuousMountainCarEnv => ContinuousMountainCarCore "ContinuousMountainCarCore", ContinuousMountainCarBatch "ContinuousMountainCarBatch";
    fastgym_core::envs::pendulum::PendulumEnv => PendulumCore "PendulumCore", PendulumBatch "PendulumBatch";
    fastgym_core::envs::frozen_lake::FrozenLakeEnv => FrozenLakeCore "FrozenLakeCore", FrozenLakeBatch "FrozenLakeBatch";
    fastgym_core::envs::cliff_walking::CliffWalkingEnv => CliffWalkingCore "CliffWalkingCore", CliffWalkingBatch "CliffWalkingBatch";
    fastgym_core::envs::taxi::TaxiEnv => TaxiCore "TaxiCore", TaxiBatch "TaxiBatch";
}
