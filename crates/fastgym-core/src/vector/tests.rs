//! The batch's tests, on concrete envs (CartPole's block step, and every env's AVX2 step).

use super::*;
use crate::envs::cartpole::{CartPole, CartPoleEnv};

fn run(n: usize, threads: usize, mode: AutoresetMode) -> (Vec<f32>, Vec<f64>, Vec<bool>, Vec<bool>) {
    let pool = Pool::new(threads - 1);
    {
        let mut b = Batch::<CartPoleEnv>::seeded(CartPole::default(), n, mode, Some(50));
        let mut acc = (vec![], vec![], vec![], vec![]);
        let mut a = Generator::from_seed(99);
        for _ in 0..120 {
            let actions: Vec<u8> = (0..n).map(|_| (a.uniform(0.0, 1.0) < 0.5) as u8).collect();
            if mode == AutoresetMode::Disabled {
                let ended: Vec<bool> = b.slots.iter().map(|s| s.ended).collect();
                if ended.iter().any(|&e| e) {
                    b.reset(Some(&ended), &None).unwrap();
                }
            }
            b.step_in(&actions, &pool).unwrap();
            acc.0.extend_from_slice(&b.obs);
            acc.1.extend_from_slice(&b.rewards);
            acc.2.extend_from_slice(&b.terminated);
            acc.3.extend_from_slice(&b.truncated);
        }
        acc
    }
}

/// Steps two copies of a batch 200 times with the same actions, one through the AVX2
/// copy of the step loop and one through the portable one, and compares every buffer.
#[cfg(target_arch = "x86_64")]
fn avx2_step_is_the_portable_step<E: Env>(env: E::Params, action: impl Fn(&mut Generator) -> E::Action)
where
    E::Obs: std::fmt::Debug,
    E::Info: std::fmt::Debug,
{
    for mode in [AutoresetMode::NextStep, AutoresetMode::SameStep, AutoresetMode::Disabled] {
        let n = 37; // four full blocks and a short one
        let mut batches: Vec<Batch<E>> = (0..2).map(|_| Batch::seeded(env.clone(), n, mode, Some(30))).collect();
        let mut a = Generator::from_seed(3);
        for step in 0..200 {
            let actions: Vec<E::Action> = (0..n).map(|_| action(&mut a)).collect();
            let mode = batches[0].mode;
            let limit = batches[0].max_episode_steps;
            let rows0 = batches[0].rows(&actions, None);
            let ended0 = step_rows_body(mode, limit, rows0);
            let rows1 = batches[1].rows(&actions, None);
            // SAFETY: the CPU has the features (checked by the caller).
            let ended1 = unsafe { step_rows_avx2(mode, limit, rows1) };
            // The count `step_into` keeps, which the resets below take back.
            batches[0].ended += ended0;
            batches[1].ended += ended1;
            let [p, q] = &batches[..] else { unreachable!() };
            let show = |b: &Batch<E>| {
                format!(
                    "{:?} {:?} {:?} {:?} {:?} {:?}",
                    b.obs, b.rewards, b.terminated, b.truncated, b.infos, b.final_obs
                )
            };
            assert_eq!(show(p), show(q), "{mode:?}, step {step}");
            if mode == AutoresetMode::Disabled {
                let ended: Vec<bool> = p.slots.iter().map(|s| s.ended).collect();
                for b in &mut batches {
                    b.reset(Some(&ended), &E::Options::default()).unwrap();
                }
            }
        }
    }
}

#[test]
#[cfg(target_arch = "x86_64")]
fn the_avx2_step_loop_gives_the_portable_ones_bits() {
    use crate::envs;
    if !crate::has_avx2_fma() {
        return;
    }
    let coin = |a: &mut Generator, k: u8| (a.uniform(0.0, f64::from(k)) as u8).min(k - 1);
    avx2_step_is_the_portable_step::<CartPoleEnv>(CartPole::default(), |a| coin(a, 2));
    avx2_step_is_the_portable_step::<envs::mountain_car::MountainCarEnv>(Default::default(), |a| {
        envs::num::Num::new(f64::from(coin(a, 3)) - 1.0, envs::num::Ty::PyInt)
    });
    avx2_step_is_the_portable_step::<envs::acrobot::AcrobotEnv>(Default::default(), |a| coin(a, 3));
    avx2_step_is_the_portable_step::<envs::taxi::TaxiEnv>(Default::default(), |a| coin(a, 6));
    let slippery = std::sync::Arc::new(envs::cliff_walking::CliffWalking::new(true));
    avx2_step_is_the_portable_step::<envs::cliff_walking::CliffWalkingEnv>(slippery, |a| coin(a, 4));
    avx2_step_is_the_portable_step::<envs::blackjack::BlackjackEnv>(
        envs::blackjack::Blackjack::new(false, false),
        |a| coin(a, 2),
    );
    avx2_step_is_the_portable_step::<envs::pendulum::PendulumEnv>(Default::default(), |a| {
        envs::num::Num::new(a.uniform(-2.0, 2.0), envs::num::Ty::F64)
    });
    avx2_step_is_the_portable_step::<envs::continuous_mountain_car::ContinuousMountainCarEnv>(
        Default::default(),
        |a| envs::num::Num::new(a.uniform(-1.0, 1.0), envs::num::Ty::F64),
    );
}

#[test]
fn results_do_not_depend_on_the_number_of_threads() {
    for mode in [AutoresetMode::NextStep, AutoresetMode::SameStep, AutoresetMode::Disabled] {
        let one = run(5000, 1, mode);
        let four = run(5000, 4, mode);
        assert_eq!(one, four, "{mode:?}");
        assert!(one.3.iter().any(|&t| t), "the time limit truncates");
    }
}

/// A LunarLander batch of 24 (split across threads from 8 sub-envs: its
/// `PARALLEL_CHUNK` is 4) gives the same bits on one thread and on three, each thread
/// solving its worlds with its own solver scratch.
#[test]
fn a_box2d_batch_does_not_depend_on_the_number_of_threads() {
    use crate::envs::lunar_lander::{Action, LunarLander, LunarLanderEnv};
    let n = 24;
    let run = |threads: usize| {
        let pool = Pool::new(threads - 1);
        let mut b =
            Batch::<LunarLanderEnv<false>>::seeded(LunarLander::default(), n, AutoresetMode::NextStep, Some(40));
        let mut a = Generator::from_seed(5);
        let mut acc = (vec![], vec![], vec![], vec![]);
        for _ in 0..100 {
            let actions: Vec<Action> = (0..n).map(|_| Action::Discrete(a.integers(0, 4) as u8, None)).collect();
            b.step_in(&actions, &pool).unwrap();
            acc.0.extend(b.obs.iter().map(|o| o.to_bits()));
            acc.1.extend(b.rewards.iter().map(|r| r.to_bits()));
            acc.2.extend_from_slice(&b.terminated);
            acc.3.extend_from_slice(&b.truncated);
        }
        acc
    };
    let one = run(1);
    assert_eq!(one, run(3));
    assert!(one.3.iter().any(|&t| t), "the time limit truncates (and the sub-envs reset)");
}

/// A CarRacing batch (`PARALLEL_PART`: parts of one sub-env, claimed by whichever thread
/// is free) gives the same observations and rewards on one thread and on three.
#[test]
fn a_batch_cut_in_parts_of_one_does_not_depend_on_the_number_of_threads() {
    use crate::envs::car_racing::{Action, CarRacing, CarRacingEnv};
    let n = 5;
    let run = |threads: usize| {
        let pool = Pool::new(threads - 1);
        let mut b = Batch::<CarRacingEnv<true>>::seeded(CarRacing::default(), n, AutoresetMode::NextStep, Some(3));
        let mut a = Generator::from_seed(5);
        let mut acc = (vec![], vec![]);
        for _ in 0..4 {
            let actions: Vec<Action> = (0..n)
                .map(|_| Action::Continuous([a.uniform(-1.0, 1.0), a.uniform(0.0, 1.0), a.uniform(0.0, 1.0)]))
                .collect();
            b.step_in(&actions, &pool).unwrap();
            acc.0.extend_from_slice(&b.obs);
            acc.1.extend(b.rewards.iter().map(|r| r.to_bits()));
        }
        acc
    };
    let one = run(1);
    assert!(one.0.iter().any(|&v| v != one.0[0]), "the frames are drawn");
    assert_eq!(one, run(3));
}

#[test]
fn a_sub_env_of_a_batch_is_the_single_env() {
    let env = CartPole::default();
    let mut b = Batch::<CartPoleEnv>::seeded(env, 3, AutoresetMode::NextStep, Some(500));
    let mut rng = Generator::from_seed(1);
    let mut s = env.reset(&mut rng, -0.05, 0.05).unwrap();
    assert_eq!(&b.obs[4..8], &s.obs());
    for _ in 0..5 {
        b.step(&[1, 1, 1]).unwrap();
        s = env.step(&s, 1).state;
        assert_eq!(&b.obs[4..8], &s.obs());
    }
}

#[test]
fn stepping_before_reset_or_after_an_end_is_refused() {
    let mut b = Batch::<CartPoleEnv>::new(CartPole::default(), 2, AutoresetMode::Disabled, Some(1));
    assert_eq!(b.step(&[0, 0]), Err(not_reset(0)));
    b.reset(None, &None).unwrap();
    assert!(matches!(b.step(&[0]), Err(Error::Length { .. })));
    b.step(&[0, 0]).unwrap();
    assert!(b.truncated.iter().all(|&t| t));
    assert_eq!(b.step(&[0, 0]), Err(ended(0)));
    b.reset(Some(&[false, true]), &None).unwrap();
    assert_eq!(b.step(&[0, 0]), Err(ended(0)));
    // Options any sub-env refuses reset none of them.
    let before = b.rngs.clone();
    assert_eq!(b.reset(None, &Some((0.0, f64::INFINITY))), Err(Error::Bounds { low: 0.0, high: f64::INFINITY }));
    assert_eq!(b.rngs, before);
}

#[test]
fn sub_envs_with_their_own_parameters_step_as_alone() {
    let n = 21; // two full blocks and a short one
    for mode in [AutoresetMode::NextStep, AutoresetMode::SameStep, AutoresetMode::Disabled] {
        let mut b = Batch::<CartPoleEnv>::seeded(CartPole::default(), n, mode, Some(40));
        // Odd sub-envs get a lower gravity.
        let mut moon = CartPole::default();
        moon.params.gravity = crate::envs::num::Num::py(1.6);
        for i in (1..n).step_by(2) {
            b.set_params(i, moon);
        }
        assert_eq!(b.distinct_params(), 2);
        let mut alone: Vec<Batch<CartPoleEnv>> = (0..n)
            .map(|i| {
                let mut a = Batch::new(*b.params(i), 1, mode, Some(40));
                a.rngs[0] = Some(Generator::from_seed(i as u128));
                a.reset(None, &None).unwrap();
                a
            })
            .collect();
        for t in 0..100 {
            if mode == AutoresetMode::Disabled {
                let ended: Vec<bool> = b.slots.iter().map(|s| s.ended).collect();
                b.reset(Some(&ended), &None).unwrap();
                for (a, &e) in alone.iter_mut().zip(&ended) {
                    a.reset(Some(&[e]), &None).unwrap();
                }
            }
            let actions: Vec<u8> = (0..n).map(|i| ((t + i) % 2) as u8).collect();
            b.step(&actions).unwrap();
            for (i, a) in alone.iter_mut().enumerate() {
                a.step(&actions[i..=i]).unwrap();
                assert_eq!(&b.obs[i * 4..(i + 1) * 4], &a.obs[..], "sub-env {i}, step {t}");
                assert_eq!(b.rewards[i], a.rewards[0]);
            }
        }
        // Back to one set of parameters: the block step again.
        for i in 0..n {
            b.set_params(i, CartPole::default());
        }
        assert_eq!(b.distinct_params(), 1);
    }
}
