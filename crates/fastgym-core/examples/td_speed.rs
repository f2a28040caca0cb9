//! Episodes and steps per second of native Q-learning (epsilon 0.1, alpha 0.1, gamma 0.99)
//! on FrozenLake-v1 (slippery, 100-step limit), Taxi-v4 (200-step limit) and
//! CliffWalking-v1, on one core.
//! `cargo run --release -p fastgym-core --example td_speed [episodes] [repeats]`

use fastgym_core::envs::cliff_walking::{CliffWalking, CliffWalkingEnv};
use fastgym_core::envs::frozen_lake::{Config, FrozenLake, FrozenLakeEnv, Map};
use fastgym_core::envs::taxi::{Params, Taxi, TaxiEnv};
use fastgym_core::envs::{DiscreteEnv, Task};
use fastgym_core::rng::{Generator, SeedSequence};
use fastgym_core::tabular::td::{Method, Settings, TdControl};
use std::sync::Arc;
use std::time::Instant;

/// The median episodes/s and steps/s over `repeats` runs of `episodes` from fresh tables.
fn measure<E: DiscreteEnv + Clone>(env: &E, max_steps: Option<u64>, episodes: u64, repeats: usize) -> (f64, f64) {
    let settings = Settings { alpha: 0.1, gamma: 0.99, initial_value: 0.0, max_steps };
    let mut rates = Vec::new();
    for r in 0..repeats {
        let seq = SeedSequence::from_u128(r as u128);
        let mut algo = TdControl::new(
            env.clone(),
            Method::QLearning,
            settings,
            0.1,
            Generator::from_seed_sequence(&seq),
            Generator::from_seed_sequence(&seq.child(0)),
        )
        .expect("valid settings");
        let start = Instant::now();
        algo.run(episodes);
        let secs = start.elapsed().as_secs_f64();
        rates.push((episodes as f64 / secs, algo.steps as f64 / secs));
        std::hint::black_box(&algo.q);
    }
    rates.sort_by(|a, b| a.0.total_cmp(&b.0));
    rates[repeats / 2]
}

fn report(name: &str, (eps, steps): (f64, f64)) {
    println!("{name:<18} {:>8.2} M episodes/s {:>8.1} M steps/s", eps / 1e6, steps / 1e6);
}

fn main() {
    let mut args = std::env::args().skip(1);
    let episodes: u64 = args.next().and_then(|a| a.parse().ok()).unwrap_or(200_000);
    let repeats: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(5).max(1);
    let lake = FrozenLake::new(Map::named("4x4").expect("a predefined map"), Config::default()).expect("valid config");
    let lake = Task::<FrozenLakeEnv>::new(Arc::new(lake));
    let taxi = Task::<TaxiEnv>::new(Arc::new(Taxi::new(Params::default()).expect("valid params")));
    let cliff = Task::<CliffWalkingEnv>::new(Arc::new(CliffWalking::new(false)));
    println!("Q-learning, {episodes} episodes, median of {repeats} runs");
    report("FrozenLake-v1", measure(&lake, Some(100), episodes, repeats));
    report("Taxi-v4", measure(&taxi, Some(200), episodes, repeats));
    report("CliffWalking-v1", measure(&cliff, None, episodes, repeats));
}
