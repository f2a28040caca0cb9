//! The Box2D envs' cores without Python: `steps` steps of seeded random actions (resetting at
//! each episode's end and at Gymnasium's time limit), printing a checksum of every
//! observation and reward (bit for bit: two builds that print the same checksum stepped the
//! same) and the thread CPU nanoseconds per step and per observation (`write_obs`, for
//! CarRacing the 96x96 frame) (so a loaded machine's waits for a core are not counted).
//! Small enough to run under callgrind.
//! `cargo run --release -p fastgym-core --example box2d_speed [env] [steps] [repeats] [mode]`
//! (env: lunar, lunarcont, bipedal, hardcore, car or all; mode: `single`, the default, one env;
//! `block`, a batch's block of eight sub-envs stepped together by `Env::step_block`, `steps`
//! steps of each; `serial`, the same eight sub-envs stepped one by one by `Env::step`, which
//! must print `block`'s checksum). In the batch modes the times are per sub-env step.

use fastgym_core::envs::bipedal_walker::{self, BipedalWalker, BipedalWalkerEnv};
use fastgym_core::envs::car_racing::{self, CarRacing, CarRacingEnv};
use fastgym_core::envs::lunar_lander::{self, LunarLander, LunarLanderEnv};
use fastgym_core::envs::Env;
use fastgym_core::rng::Generator;
use fastgym_core::vector::BLOCK;

mod common;
use common::{median, thread_ns, Sum};

/// An observation's element as the word the checksum adds.
trait Word: Copy + Default {
    fn word(self) -> u64;
}

impl Word for f32 {
    fn word(self) -> u64 {
        u64::from(self.to_bits())
    }
}

impl Word for u8 {
    fn word(self) -> u64 {
        u64::from(self)
    }
}

/// [`run`] or [`run_block`], as `mode` says.
fn run_mode<E: Env>(
    mode: &str,
    p: &E::Params,
    steps: usize,
    limit: usize,
    action: &mut dyn FnMut(&mut Generator) -> E::Action,
) -> (u64, f64, f64)
where
    E::Obs: Word,
{
    match mode {
        "single" => run::<E>(p, steps, limit, action),
        _ => run_block::<E>(p, steps, limit, mode == "block", action),
    }
}

/// Runs `steps` steps of `E`; returns the checksum and the nanoseconds spent in steps and
/// in writing observations, per step.
fn run<E: Env>(
    p: &E::Params,
    steps: usize,
    limit: usize,
    action: &mut dyn FnMut(&mut Generator) -> E::Action,
) -> (u64, f64, f64)
where
    E::Obs: Word,
{
    let mut rng = Generator::from_seed(0);
    let mut actions = Generator::from_seed(1);
    let (mut s, _) = E::reset(p, &mut rng, &Default::default()).expect("reset");
    let mut obs = vec![E::Obs::default(); E::OBS_LEN];
    let mut sum = Sum::new();
    let mut spent = 0.0;
    let mut spent_obs = 0.0;
    let mut t = 0;
    for _ in 0..steps {
        let a = action(&mut actions);
        let start = thread_ns();
        let (out, _) = E::step(p, &mut s, a, &mut rng);
        let mid = thread_ns();
        spent += mid - start;
        E::write_obs(p, &s, &mut obs);
        spent_obs += thread_ns() - mid;
        for &o in &obs {
            sum.add(o.word());
        }
        sum.add(out.reward.to_bits());
        t += 1;
        if out.terminated || t == limit {
            sum.add(u64::from(out.terminated));
            let (next, _) = E::reset_after(p, Some(&s), &mut rng, &Default::default()).expect("reset");
            s = next;
            t = 0;
        }
    }
    (sum.0, spent / steps as f64, spent_obs / steps as f64)
}

/// [`run`] for a block of [`BLOCK`] sub-envs (sub-env `j` seeded `j`, its actions from a
/// generator seeded `100 + j`), stepped together by `Env::step_block` (`together`) or one by
/// one by `Env::step`; the nanoseconds (steps, observations) are per sub-env step.
fn run_block<E: Env>(
    p: &E::Params,
    steps: usize,
    limit: usize,
    together: bool,
    action: &mut dyn FnMut(&mut Generator) -> E::Action,
) -> (u64, f64, f64)
where
    E::Obs: Word,
{
    let params = vec![p.clone(); BLOCK];
    let mut rngs: Vec<Option<Generator>> = (0..BLOCK as u128).map(|j| Some(Generator::from_seed(j))).collect();
    let mut action_rngs: Vec<Generator> = (0..BLOCK as u128).map(|j| Generator::from_seed(100 + j)).collect();
    let mut states: Vec<E::State> = rngs
        .iter_mut()
        .map(|r| E::reset(p, r.as_mut().expect("seeded"), &Default::default()).expect("reset").0)
        .collect();
    let live = [true; BLOCK];
    let mut out =
        vec![
            (fastgym_core::envs::Outcome { reward: 0.0, terminated: false, truncated: false }, Default::default());
            BLOCK
        ];
    let mut obs = vec![E::Obs::default(); E::OBS_LEN];
    let mut sum = Sum::new();
    let mut spent = 0.0;
    let mut spent_obs = 0.0;
    let mut t = [0usize; BLOCK];
    for _ in 0..steps {
        let actions: Vec<E::Action> = action_rngs.iter_mut().map(&mut *action).collect();
        let start = thread_ns();
        if together {
            E::step_block(&params, true, &mut states, &actions, &live, &mut rngs, &mut out);
        } else {
            for j in 0..BLOCK {
                out[j] = E::step(p, &mut states[j], actions[j], rngs[j].as_mut().expect("seeded"));
            }
        }
        spent += thread_ns() - start;
        for j in 0..BLOCK {
            let (o, _) = out[j];
            let mid = thread_ns();
            E::write_obs(p, &states[j], &mut obs);
            spent_obs += thread_ns() - mid;
            for &x in &obs {
                sum.add(x.word());
            }
            sum.add(o.reward.to_bits());
            t[j] += 1;
            if o.terminated || t[j] == limit {
                sum.add(u64::from(o.terminated));
                let rng = rngs[j].as_mut().expect("seeded");
                states[j] = E::reset_after(p, Some(&states[j]), rng, &Default::default()).expect("reset").0;
                t[j] = 0;
            }
        }
    }
    (sum.0, spent / (steps * BLOCK) as f64, spent_obs / (steps * BLOCK) as f64)
}

fn main() {
    let which = std::env::args().nth(1).unwrap_or_else(|| "all".into());
    let steps: usize = std::env::args().nth(2).and_then(|s| s.parse().ok()).unwrap_or(2000);
    let repeats: usize = std::env::args().nth(3).and_then(|s| s.parse().ok()).unwrap_or(1);
    let mode = std::env::args().nth(4).unwrap_or_else(|| "single".into());
    assert!(["single", "block", "serial"].contains(&mode.as_str()), "mode: single, block or serial");
    for name in ["lunar", "lunarcont", "bipedal", "hardcore", "car"] {
        if which != "all" && which != name {
            continue;
        }
        let mut sums = Vec::new();
        let mut times = Vec::new();
        let mut obs_times = Vec::new();
        for _ in 0..repeats {
            let (sum, ns, obs_ns) = match name {
                "lunar" => run_mode::<LunarLanderEnv<false>>(&mode, &LunarLander::default(), steps, 1000, &mut |g| {
                    lunar_lander::Action::Discrete(g.integers(0, 4) as u8, None)
                }),
                "lunarcont" => {
                    let p = LunarLander { continuous: true, ..LunarLander::default() };
                    run_mode::<LunarLanderEnv<true>>(&mode, &p, steps, 1000, &mut |g| {
                        lunar_lander::Action::Continuous([g.uniform(-1.0, 1.0), g.uniform(-1.0, 1.0)])
                    })
                }
                "car" => run_mode::<CarRacingEnv<true>>(&mode, &CarRacing::default(), steps, 1000, &mut |g| {
                    car_racing::Action::Continuous([g.uniform(-1.0, 1.0), g.uniform(0.0, 1.0), g.uniform(0.0, 1.0)])
                }),
                _ => {
                    let p = BipedalWalker { hardcore: name == "hardcore" };
                    let limit = if p.hardcore { 2000 } else { 1600 };
                    run_mode::<BipedalWalkerEnv>(&mode, &p, steps, limit, &mut |g| bipedal_walker::Action {
                        a: std::array::from_fn(|_| g.uniform(-1.0, 1.0) as f32 as f64),
                        ty: fastgym_core::envs::num::Ty::F32,
                    })
                }
            };
            sums.push(sum);
            times.push(ns);
            obs_times.push(obs_ns);
        }
        assert!(sums.iter().all(|&s| s == sums[0]), "the runs differ");
        println!(
            "{name:<10} {mode:<6} {steps} steps  checksum {:016x}  {:8.0} ns/step  {:8.0} ns/obs",
            sums[0],
            median(times),
            median(obs_times)
        );
    }
}
