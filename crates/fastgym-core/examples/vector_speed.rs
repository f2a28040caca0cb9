//! Nanoseconds per sub-env step of the core batches, without Python: CartPole-v1 (500-step
//! limit, next-step autoreset) at several batch sizes, and the pieces of one CartPole step
//! (the physics alone, and the libm `sin` and `cos` it calls, one at a time and eight lanes
//! at a time) for the hardware estimate.
//! `cargo run --release -p fastgym-core --example vector_speed [repeats] [sizes, e.g. 1,1024]`

use fastgym_core::envs::cartpole::{CartPole, CartPoleEnv, State};
use fastgym_core::rng::Generator;
use fastgym_core::vector::{AutoresetMode, Batch};
use std::hint::black_box;
use std::time::Instant;

mod common;
use common::median;

/// The median ns per sub-env step of a CartPole batch of `n`, over `repeats` runs.
fn batch_ns(n: usize, repeats: usize) -> f64 {
    let mut b = Batch::<CartPoleEnv>::new(CartPole::default(), n, AutoresetMode::NextStep, Some(500));
    for (i, r) in b.rngs.iter_mut().enumerate() {
        *r = Some(Generator::from_seed(i as u128));
    }
    b.reset(None, &None).unwrap();
    let mut a = Generator::from_seed(7);
    let actions: Vec<Vec<u8>> = (0..64).map(|_| (0..n).map(|_| (a.uniform(0.0, 1.0) < 0.5) as u8).collect()).collect();
    let steps = (20_000_000 / n).max(8);
    let mut runs = Vec::new();
    for _ in 0..repeats {
        let t = Instant::now();
        for k in 0..steps {
            b.step(&actions[k % 64]).unwrap();
        }
        runs.push(t.elapsed().as_nanos() as f64 / (steps * n) as f64);
        black_box(&b.obs);
    }
    median(runs)
}

fn main() {
    let repeats: usize = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(5);
    let sizes: Vec<usize> = match std::env::args().nth(2) {
        Some(list) => list.split(',').filter_map(|v| v.parse().ok()).collect(),
        None => vec![1, 16, 256, 1024, 4096, 16384, 65536],
    };
    if std::env::args().nth(2).is_none() {
        pieces(repeats);
    }
    for n in sizes {
        println!("batch N={n:>6}: {:6.2} ns per sub-env step", batch_ns(n, repeats));
    }
}

/// The pieces of one step, for the estimate of the hardware limit.
fn pieces(repeats: usize) {
    let env = CartPole::default();
    let iters = 20_000_000u64;
    // The physics alone on a state that stays in the usual range.
    let mut runs = Vec::new();
    for _ in 0..repeats {
        let mut s = State { physics: [0.01, 0.02, 0.03, 0.04], ..State::default() };
        let t = Instant::now();
        for k in 0..iters {
            let next = env.step(black_box(&s), (k & 1) as usize);
            s = if next.terminated {
                State { physics: [0.01, 0.02, 0.03, 0.04], ..State::default() }
            } else {
                next.state
            };
        }
        runs.push(t.elapsed().as_nanos() as f64 / iters as f64);
        black_box(s);
    }
    println!("CartPole physics step alone: {:6.2} ns", median(runs));
    let mut runs = Vec::new();
    for _ in 0..repeats {
        let mut acc = 0.0;
        let t = Instant::now();
        for k in 0..iters {
            let x = black_box(0.05 + (k & 255) as f64 * 1e-4);
            acc += x.sin() + x.cos();
        }
        runs.push(t.elapsed().as_nanos() as f64 / iters as f64);
        black_box(acc);
    }
    println!("libm sin + cos of a small angle: {:6.2} ns", median(runs));
    // Throughput of eight lanes at a time, as the block step computes them.
    let mut rng = Generator::from_seed(3);
    let angles: Vec<f64> = (0..1024).map(|_| rng.uniform(-0.15, 0.15)).collect();
    let sweeps = 20_000;
    let mut runs = Vec::new();
    for _ in 0..repeats {
        let mut acc = [0.0f64; 8];
        let t = Instant::now();
        for _ in 0..sweeps {
            for c in angles.chunks_exact(8) {
                let x: &[f64; 8] = black_box(c.try_into().unwrap());
                for i in 0..8 {
                    acc[i] += x[i].sin() + x[i].cos();
                }
            }
        }
        runs.push(t.elapsed().as_nanos() as f64 / (sweeps * angles.len()) as f64);
        black_box(acc);
    }
    println!("libm sin + cos, 8 lanes, per angle in [-0.15, 0.15]: {:6.2} ns", median(runs));
}
