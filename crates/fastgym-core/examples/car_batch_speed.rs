//! CarRacing-v3's batch without Python: a `Batch` of N sub-envs (sub-env `i` seeded `i`,
//! next-step autoreset, the 1000-step limit) stepped with seeded random actions on a pool
//! of `threads` workers, printing for each N the CPU time of all the process's threads and
//! the wall time per sub-env step (medians over `repeats` runs), and a checksum of the last
//! step's observations and of every reward (the same for every thread count).
//! `cargo run --release -p fastgym-core --example car_batch_speed [sizes, e.g. 1,8,32,64] [steps] [repeats] [threads]`

use fastgym_core::envs::car_racing::{Action, CarRacing, CarRacingEnv, State};
use fastgym_core::rng::Generator;
use fastgym_core::vector::{AutoresetMode, Batch, Pool};
use std::time::Instant;

mod common;
use common::{median, process_ns, Sum};

/// One run: (checksum, CPU ns and wall ns per sub-env step).
fn run(n: usize, steps: usize, pool: &Pool) -> (u64, f64, f64) {
    let mut b = Batch::<CarRacingEnv<true>>::new(CarRacing::default(), n, AutoresetMode::NextStep, Some(1000));
    for (i, r) in b.rngs.iter_mut().enumerate() {
        *r = Some(Generator::from_seed(i as u128));
    }
    b.reset(None, &Default::default()).expect("reset");
    let mut g = Generator::from_seed(7);
    let mut sum = Sum::new();
    let mut cpu = 0.0;
    let mut wall = 0.0;
    for _ in 0..steps {
        let actions: Vec<Action> = (0..n)
            .map(|_| Action::Continuous([g.uniform(-1.0, 1.0), g.uniform(0.0, 1.0), g.uniform(0.0, 1.0)]))
            .collect();
        let (c, w) = (process_ns(), Instant::now());
        b.step_in(&actions, pool).expect("step");
        wall += w.elapsed().as_nanos() as f64;
        cpu += process_ns() - c;
        for &r in &b.rewards {
            sum.add(r.to_bits());
        }
    }
    for &o in &b.obs {
        sum.add(u64::from(o));
    }
    let per = (steps * n) as f64;
    (sum.0, cpu / per, wall / per)
}

fn main() {
    let arg = |k: usize| std::env::args().nth(k);
    let sizes: Vec<usize> =
        arg(1).unwrap_or_else(|| "1,8,32,64".into()).split(',').map(|s| s.parse().expect("a size")).collect();
    let steps: usize = arg(2).and_then(|s| s.parse().ok()).unwrap_or(100);
    let repeats: usize = arg(3).and_then(|s| s.parse().ok()).unwrap_or(3);
    let threads: usize = arg(4).and_then(|s| s.parse().ok()).unwrap_or(1);
    let pool = Pool::new(threads.saturating_sub(1));
    println!("State: {} bytes; {} workers", std::mem::size_of::<State>(), pool.threads());
    for &n in &sizes {
        let (mut sums, mut cpus, mut walls) = (Vec::new(), Vec::new(), Vec::new());
        for _ in 0..repeats {
            let (s, c, w) = run(n, steps, &pool);
            sums.push(s);
            cpus.push(c);
            walls.push(w);
        }
        assert!(sums.iter().all(|&s| s == sums[0]), "the runs differ");
        println!(
            "N={n:<5} {steps} steps  checksum {:016x}  cpu {:8.0} ns/sub-env step  wall {:8.0} ns",
            sums[0],
            median(cpus),
            median(walls)
        );
    }
}
