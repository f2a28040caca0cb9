//! Episodes per second, on one core, of the book's chapter-5 algorithms on Blackjack:
//! Monte Carlo ES, on-policy first-visit control, off-policy prediction and control.
//! `cargo run --release -p fastgym-core --example mc_chapter_speed [episodes] [repeats] [only]`
//! (`only`: run just the algorithms whose name contains it, e.g. `on-policy`, for profiling).

use fastgym_core::envs::blackjack::{self, Blackjack, BlackjackEnv};
use fastgym_core::envs::Task;
use fastgym_core::rng::{Generator, SeedSequence};
use fastgym_core::tabular::blackjack_dp;
use fastgym_core::tabular::mc::{
    Behavior, Common, EpsilonGreedy, ExploringStarts, OffPolicyMc, OnPolicyControl, StepSize, Target, Weighting,
};
use std::time::Instant;

/// The settings of a run.
struct Settings {
    /// Episodes per timed run.
    episodes: u64,
    /// Timed runs per algorithm; the median is reported.
    repeats: usize,
    /// Run only the algorithms whose name contains this (all when empty).
    only: String,
}

/// The 200 states of the book's figures, as exploring starts draw them.
fn book_states() -> Vec<usize> {
    let mut out = Vec::new();
    for usable in [false, true] {
        for sum in 12..=21 {
            for dealer in 1..=10 {
                out.push(blackjack::obs_index(sum, dealer, usable));
            }
        }
    }
    out
}

/// Nanoseconds this thread has run on a CPU (Linux's `/proc/thread-self/schedstat`), so a
/// rate is not diluted by time other processes took the core; None elsewhere.
fn cpu_ns() -> Option<u64> {
    std::fs::read_to_string("/proc/thread-self/schedstat").ok()?.split_whitespace().next()?.parse().ok()
}

/// The median rates (wall clock, on-CPU) of `repeats` runs of `episodes` each.
fn median_rate(s: &Settings, run: &mut dyn FnMut(u128, u64)) -> (f64, Option<f64>) {
    let mut wall = Vec::new();
    let mut cpu = Vec::new();
    for r in 0..s.repeats {
        let (start, cpu_start) = (Instant::now(), cpu_ns());
        run(r as u128, s.episodes);
        wall.push(s.episodes as f64 / start.elapsed().as_secs_f64());
        if let (Some(a), Some(b)) = (cpu_start, cpu_ns()) {
            cpu.push(s.episodes as f64 / ((b - a) as f64 * 1e-9));
        }
    }
    let median = |mut v: Vec<f64>| {
        v.sort_by(|a, b| a.total_cmp(b));
        v[v.len() / 2]
    };
    let cpu = (cpu.len() == s.repeats).then(|| median(cpu));
    (median(wall), cpu)
}

fn rngs(seed: u128) -> (Generator, Generator) {
    let seq = SeedSequence::from_u128(seed);
    (Generator::from_seed_sequence(&seq), Generator::from_seed_sequence(&seq.child(0)))
}

fn main() {
    let mut args = std::env::args().skip(1);
    let settings = Settings {
        episodes: args.next().and_then(|a| a.parse().ok()).unwrap_or(20_000_000),
        repeats: args.next().and_then(|a| a.parse().ok()).unwrap_or(5),
        only: args.next().unwrap_or_default(),
    };
    let game = || Task::<BlackjackEnv>::new(Blackjack::new(false, true));
    let common = Common { gamma: 1.0, max_steps: None };
    println!("{:<46} {:>10} {:>10}   (million episodes/s, median of {})", "", "wall", "on-CPU", settings.repeats);
    let bench = |name: &str, run: &mut dyn FnMut(u128, u64)| {
        if !name.contains(settings.only.as_str()) {
            return;
        }
        let (wall, cpu) = median_rate(&settings, run);
        let cpu = cpu.map_or("-".to_string(), |c| format!("{:.1}", c / 1e6));
        println!("{name:<46} {:>10.1} {cpu:>10}", wall / 1e6);
    };

    for (name, first_visit) in [("exploring starts (first visit)", true), ("exploring starts (every visit)", false)] {
        bench(name, &mut |seed, n| {
            let (e, a) = rngs(seed);
            let mut algo =
                ExploringStarts::new(game(), common, StepSize::SampleAverage, first_visit, 0.0, book_states(), e, a)
                    .expect("valid settings");
            algo.run(n);
            std::hint::black_box(&algo.values);
        });
    }
    bench("on-policy control (first visit, epsilon 0.1)", &mut |seed, n| {
        let (e, a) = rngs(seed);
        let mut algo = OnPolicyControl::new(game(), common, StepSize::SampleAverage, true, 0.0, 0.1, e, a)
            .expect("valid settings");
        algo.run(n);
        std::hint::black_box(&algo.values);
    });
    bench("off-policy prediction (weighted, stick at 20)", &mut |seed, n| {
        let (e, a) = rngs(seed);
        let target = Target::Probs(blackjack_dp::stick_at(20));
        let mut algo =
            OffPolicyMc::new(game(), common, target, Behavior::Uniform, Weighting::Weighted, false, 0.0, e, a)
                .expect("valid settings");
        algo.run(n);
        std::hint::black_box(&algo.q);
    });
    bench("off-policy control (weighted, epsilon 0.1)", &mut |seed, n| {
        let (e, a) = rngs(seed);
        let behavior = Behavior::EpsilonGreedy(EpsilonGreedy::new(0.1, 2));
        let mut algo =
            OffPolicyMc::new(game(), common, Target::Greedy, behavior, Weighting::Weighted, false, 0.0, e, a)
                .expect("valid settings");
        algo.run(n);
        std::hint::black_box(&algo.q);
    });
}
