//! Episodes per second of native constant-alpha MC control on Blackjack, on one core.
//! `cargo run --release -p fastgym-core --example mc_speed [episodes] [repeats]`

use fastgym_core::envs::blackjack::{Blackjack, BlackjackEnv};
use fastgym_core::envs::Task;
use fastgym_core::rng::{Generator, SeedSequence};
use fastgym_core::tabular::mc::{Common, ConstantAlphaControl};
use std::time::Instant;

fn main() {
    let mut args = std::env::args().skip(1);
    let episodes: u64 = args.next().and_then(|a| a.parse().ok()).unwrap_or(20_000_000);
    let repeats: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(5);
    let mut rates = Vec::new();
    for r in 0..repeats {
        let seq = SeedSequence::from_u128(r as u128);
        let mut algo = ConstantAlphaControl::new(
            Task::<BlackjackEnv>::new(Blackjack::new(false, true)),
            Common { gamma: 1.0, max_steps: None },
            0.01,
            1.0,
            0.9999,
            0.05,
            Generator::from_seed_sequence(&seq),
            Generator::from_seed_sequence(&seq.child(0)),
        );
        let start = Instant::now();
        algo.run(episodes);
        let secs = start.elapsed().as_secs_f64();
        rates.push(episodes as f64 / secs);
        std::hint::black_box(&algo.q);
    }
    rates.sort_by(|a, b| a.partial_cmp(b).unwrap());
    println!("median {:.1} million episodes/s over {repeats} runs of {episodes}", rates[repeats / 2] / 1e6);
}
