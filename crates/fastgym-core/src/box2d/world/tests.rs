//! The solver's exact shortcuts, the drifts ([`super::IslandSolve::probe`]) and the contacts'
//! fixed bodies ([`super::Fixed`]), against every velocity iteration run in full with every
//! impulse applied to both bodies: the envs' whole states must stay the same bit for bit.

use std::cell::Cell;

use crate::box2d::snapshot::{to_words as words, Words};
use crate::envs::bipedal_walker::{self, BipedalWalker, BipedalWalkerEnv};
use crate::envs::lunar_lander::{self, LunarLander, LunarLanderEnv};
use crate::envs::num::Ty;
use crate::envs::{Env, Outcome};
use crate::rng::Generator;
use crate::vector::BLOCK;

thread_local! {
    /// Set: Box2D's solve as it is written: no island solve looks for drifts, every velocity
    /// iteration runs in full, and no contact's body is taken as fixed.
    pub(super) static LITERAL: Cell<bool> = const { Cell::new(false) };
    /// How many velocity iterations were done as drifts.
    pub(super) static DRIFTS: Cell<u64> = const { Cell::new(0) };
    /// How many of them were drifts of a cycle longer than one iteration.
    pub(super) static CYCLES: Cell<u64> = const { Cell::new(0) };
    /// How many contact constraints were solved with a fixed body.
    pub(super) static FIXED: Cell<u64> = const { Cell::new(0) };
}

/// Steps a block of sub-envs with `Env::step_block` (in lock step, some lanes left out at
/// times, or every third step one by one as for mixed parameters) and copies of them with
/// `Env::step`, both with the shortcuts, and other copies with `Env::step` and Box2D's solve
/// as written ([`LITERAL`]), resetting them all at episode ends (or after `limit` steps):
/// the three states must be the same (as their snapshots' words) after every step, and some
/// iterations must have been drifts (some of them of cycles longer than one iteration) and
/// some contacts solved with a fixed body.
fn check<E: Env>(p: &E::Params, steps: usize, limit: usize, action: fn(&mut Generator) -> E::Action)
where
    E::Params: Clone,
    E::State: Clone + Words,
    E::Info: Default + Clone,
{
    let params = vec![p.clone(); BLOCK];
    let mut rngs: Vec<Option<Generator>> = (0..BLOCK as u128).map(|j| Some(Generator::from_seed(j))).collect();
    let mut block: Vec<E::State> =
        rngs.iter_mut().map(|r| E::reset(p, r.as_mut().unwrap(), &Default::default()).unwrap().0).collect();
    let (mut alone, mut alone_rngs) = (block.clone(), rngs.clone());
    let (mut full, mut full_rngs) = (block.clone(), rngs.clone());
    let mut draw = Generator::from_seed(7);
    let mut out = vec![(Outcome { reward: 0.0, terminated: false, truncated: false }, E::Info::default()); BLOCK];
    let mut t = [0usize; BLOCK];
    let (before, cycles_before, fixed_before) = (DRIFTS.get(), CYCLES.get(), FIXED.get());
    for step in 0..steps {
        let live: [bool; BLOCK] = std::array::from_fn(|j| (step + j) % 11 != 0);
        let actions: Vec<E::Action> = (0..BLOCK).map(|_| action(&mut draw)).collect();
        // Every third step through the fallback for mixed parameters (each sub-env alone).
        E::step_block(&params, step % 3 != 0, &mut block, &actions, &live, &mut rngs, &mut out);
        for j in (0..BLOCK).filter(|&j| live[j]) {
            let (o, _) = E::step(p, &mut alone[j], actions[j], alone_rngs[j].as_mut().unwrap());
            LITERAL.set(true);
            let (f, _) = E::step(p, &mut full[j], actions[j], full_rngs[j].as_mut().unwrap());
            LITERAL.set(false);
            let want = words(&full[j]);
            assert_eq!(words(&alone[j]), want, "step {step}, sub-env {j}: a step with drifts");
            assert_eq!(words(&block[j]), want, "step {step}, sub-env {j}: a lock step with drifts");
            assert_eq!((o.reward.to_bits(), o.terminated), (f.reward.to_bits(), f.terminated));
            assert_eq!((out[j].0.reward.to_bits(), out[j].0.terminated), (f.reward.to_bits(), f.terminated));
            t[j] += 1;
            if f.terminated || t[j] == limit {
                t[j] = 0;
                for (s, r) in [
                    (&mut block[j], &mut rngs[j]),
                    (&mut alone[j], &mut alone_rngs[j]),
                    (&mut full[j], &mut full_rngs[j]),
                ] {
                    *s = E::reset_after(p, Some(s), r.as_mut().unwrap(), &Default::default()).unwrap().0;
                }
            }
        }
    }
    assert!(DRIFTS.get() - before > 1000, "only {} drifts", DRIFTS.get() - before);
    let cycles = CYCLES.get() - cycles_before;
    assert!(cycles > 100, "only {cycles} drifts with a period of more than one iteration");
    assert!(FIXED.get() - fixed_before > 100, "only {} contacts with a fixed body", FIXED.get() - fixed_before);
}

#[test]
fn shortcuts_step_lunar_lander_as_the_literal_solve_does() {
    check::<LunarLanderEnv<false>>(&LunarLander::default(), 300, 1000, |g| {
        lunar_lander::Action::Discrete(g.integers(0, 4) as u8, None)
    });
    // (The particles are islands of one body, without joints or contacts in the air.)
    let particles = LunarLander { make_particles: true, ..LunarLander::default() };
    check::<LunarLanderEnv<false>>(&particles, 200, 1000, |g| {
        lunar_lander::Action::Discrete(g.integers(0, 4) as u8, None)
    });
    let wind = LunarLander { continuous: true, enable_wind: true, ..LunarLander::default() };
    check::<LunarLanderEnv<true>>(&wind, 300, 1000, |g| {
        lunar_lander::Action::Continuous([g.uniform(-1.0, 1.0), g.uniform(-1.0, 1.0)])
    });
}

#[test]
fn shortcuts_step_bipedal_walker_as_the_literal_solve_does() {
    // (BipedalWalker's states are large for an unoptimized build's stack.)
    let run = || {
        for hardcore in [false, true] {
            check::<BipedalWalkerEnv>(&BipedalWalker { hardcore }, 200, 1600, |g| bipedal_walker::Action {
                a: std::array::from_fn(|_| g.uniform(-1.0, 1.0) as f32 as f64),
                ty: Ty::F32,
            });
        }
    };
    std::thread::Builder::new().stack_size(256 << 20).spawn(run).unwrap().join().unwrap();
}

/// Runs `iterations` velocity iterations of an island of two bodies and one revolute joint
/// at its limit (`limit`, its impulse starting at `z`), with drifts unless `literal`;
/// returns the velocities' and the impulses' bits.
fn limit_island(limit: super::LimitState, z: f32, iterations: u32, literal: bool) -> Vec<u32> {
    use super::*;
    // Velocities of 1e4 (an ulp: 2^-10): the joint's impulses, about an ulp times a tenth,
    // leave them as they are, bit for bit, while its limit impulse changes by an ulp each
    // iteration and so crosses zero after about `z / 2^-10` iterations.
    let ulp = (-10f32).exp2();
    let sign = if limit == LimitState::AtLower { 1.0 } else { -1.0 };
    let mut velocities =
        [Velocity { v: v2(1e4, 1e4), w: 1e4 }, Velocity { v: v2(1e4 + sign * ulp, 1e4), w: 1e4 + sign * ulp }];
    let mut positions = [Position::default(); 2];
    let mut history = [Velocity::default(); HISTORY * 2];
    let mut phases = [Drift::default(); HISTORY];
    // (A reduce's impulse depends on the limit impulse it starts from through `ez`.)
    let mass = Mat33 { ex: Vec3::new(1.0, 0.0, 0.5), ey: Vec3::new(0.0, 1.0, 0.5), ez: Vec3::new(0.5, 0.5, 1.0) };
    let joint = JointIterate {
        index_a: 0,
        index_b: 1,
        inv_mass_a: 0.1,
        inv_mass_b: 0.1,
        inv_i_a: 0.1,
        inv_i_b: 0.1,
        limit,
        mass: Mat33Solver::new(&mass),
        ez: v2(mass.ez.x, mass.ez.y),
        impulse: Vec3::new(0.0, 0.0, z),
        ..JointIterate::default()
    };
    let mut solve = IslandSolve::<1> {
        positions: &mut positions,
        velocities: &mut velocities,
        solver: ContactSolver { vcs: &mut [], pcs: &mut [] },
        cycle: Cycle { history: &mut history, phases: &mut phases },
        prints: [0; HISTORY],
        iterates: [joint],
        joint_count: 1,
        done: 0,
    };
    LITERAL.set(literal);
    solve.iterate_all(iterations);
    LITERAL.set(false);
    let j = solve.iterates[0];
    let mut bits: Vec<u32> =
        solve.velocities.iter().flat_map(|v| [v.v.x.to_bits(), v.v.y.to_bits(), v.w.to_bits()]).collect();
    bits.extend([j.impulse.x, j.impulse.y, j.impulse.z, j.motor_impulse].map(f32::to_bits));
    bits
}

/// A drift stops where a limit's impulse would cross zero (and its branch change from an
/// addition to a reduce), and a reduce drifts only from the limit impulse it was recorded
/// from, against every iteration run in full, at either limit, the crossing at many points
/// before and inside the iterations' first drift. (The envs' own runs in the tests above
/// never stop a drift there.)
#[test]
fn drifts_stop_where_a_limit_changes_its_branch() {
    for limit in [super::LimitState::AtLower, super::LimitState::AtUpper] {
        for crossing in (1..=48).map(|c| c as f32).chain([100.0, 300.0]) {
            // (Half an ulp more, so that the reduce starts from a non-zero impulse.)
            let sign = if limit == super::LimitState::AtLower { 1.0 } else { -1.0 };
            let z = sign * (crossing + 0.5) * (-10f32).exp2();
            let before = DRIFTS.get();
            let drifted = limit_island(limit, z, 180, false);
            assert!(DRIFTS.get() - before > 100, "only {} drifts", DRIFTS.get() - before);
            assert_eq!(drifted, limit_island(limit, z, 180, true), "{limit:?}, crossing after {crossing} iterations");
        }
    }
}
