//! CartPole-v0/v1, as Gymnasium 1.4 computes it (Barto, Sutton & Anderson, 1983).
//!
//! A pole is hinged on a cart that a force of [`FORCE_MAG`] pushes left or right along a
//! frictionless track. The dynamics are Florian's corrected equations (2007), integrated by
//! one Euler step of [`TAU`] seconds. Gymnasium keeps the state as a float64 array and does
//! the arithmetic on NumPy float64 scalars in the order written below, with no fused
//! multiply-adds; the observation is that state cast to float32. `np.cos`/`np.sin` of a
//! float64 scalar give exactly the C library's `cos`/`sin` (measured: no difference on
//! millions of inputs), which is what [`f64::cos`] and [`f64::sin`] call.
//!
//! Randomness: `reset` draws the four state variables with one
//! `np_random.uniform(low, high, size=(4,))`; `step` draws nothing.

use super::num::{Num, Real, Ty};
use super::{ActionSpace, Described, Env, Field, ObsSpace, Outcome, RawAction, Transition, Value};
use crate::error::{Error, Result};
use crate::render::cartpole::cartpole_frame;
use crate::render::Canvas;
use crate::rng::Generator;
use crate::vector::BLOCK;
use crate::{bool_field, num_field};

/// Gravitational acceleration, m/s².
pub const GRAVITY: f64 = 9.8;
/// Mass of the cart, kg.
pub const MASS_CART: f64 = 1.0;
/// Mass of the pole, kg.
pub const MASS_POLE: f64 = 0.1;
/// Mass of cart and pole together (Gymnasium's `masspole + masscart`, in that order).
pub const TOTAL_MASS: f64 = MASS_POLE + MASS_CART;
/// Half the pole's length, m (Gymnasium's `length`).
pub const HALF_LENGTH: f64 = 0.5;
/// The pole's mass times its half length (Gymnasium's `polemass_length`).
pub const POLE_MASS_LENGTH: f64 = MASS_POLE * HALF_LENGTH;
/// The force an action pushes the cart with, N.
pub const FORCE_MAG: f64 = 10.0;
/// Seconds between state updates.
pub const TAU: f64 = 0.02;
/// Twelve degrees: the episode terminates once the pole leans further
/// (Gymnasium computes `12 * 2 * math.pi / 360`, in that order).
pub const THETA_THRESHOLD_RADIANS: f64 = 12.0 * 2.0 * std::f64::consts::PI / 360.0;
/// The episode terminates once the cart's centre is further than this from the middle, m.
pub const X_THRESHOLD: f64 = 2.4;
/// Default bounds of the uniform draw of each state variable at reset.
pub const RESET_LOW: f64 = -0.05;
pub const RESET_HIGH: f64 = 0.05;
/// Action 0 pushes the cart left, action 1 right.
pub const PUSH_LEFT: usize = 0;
pub const PUSH_RIGHT: usize = 1;
pub const N_ACTIONS: usize = 2;

/// The observation bounds Gymnasium gives its `Box`: twice the termination thresholds, so
/// the observation at termination is still inside; velocities unbounded.
pub fn observation_high() -> [f32; 4] {
    [(X_THRESHOLD * 2.0) as f32, f32::INFINITY, (THETA_THRESHOLD_RADIANS * 2.0) as f32, f32::INFINITY]
}

/// How the state is advanced (Gymnasium's `kinematics_integrator`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Integrator {
    /// Positions move with the old velocities (`"euler"`, the default).
    #[default]
    Euler,
    /// Velocities first, then positions with the new velocities (any other string).
    SemiImplicitEuler,
}

/// The physical parameters, one field per attribute of Gymnasium's env, each with the type
/// it was given (a Python float by default; a NumPy scalar such as `np.float64(9.8)` or
/// `np.float32(9.8)` keeps its type, which decides the precision of a step from a float32
/// or float16 state, as NumPy 2 promotes). They are separate fields, derived ones
/// included: as in Gymnasium, changing `masspole` after construction does not change
/// `total_mass` or `polemass_length`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Params {
    pub gravity: Num,
    pub masscart: Num,
    pub masspole: Num,
    pub total_mass: Num,
    pub length: Num,
    pub polemass_length: Num,
    pub force_mag: Num,
    pub tau: Num,
    pub kinematics_integrator: Integrator,
    pub theta_threshold_radians: Num,
    pub x_threshold: Num,
}

impl Default for Params {
    fn default() -> Self {
        Params {
            gravity: Num::py(GRAVITY),
            masscart: Num::py(MASS_CART),
            masspole: Num::py(MASS_POLE),
            total_mass: Num::py(TOTAL_MASS),
            length: Num::py(HALF_LENGTH),
            polemass_length: Num::py(POLE_MASS_LENGTH),
            force_mag: Num::py(FORCE_MAG),
            tau: Num::py(TAU),
            kinematics_integrator: Integrator::Euler,
            theta_threshold_radians: Num::py(THETA_THRESHOLD_RADIANS),
            x_threshold: Num::py(X_THRESHOLD),
        }
    }
}

/// An episode's state: `(x, x_dot, theta, theta_dot)`, the dtype of Gymnasium's state
/// array, and how many steps have been taken since the episode terminated (`None` until it
/// does), which decides the reward and the warning of steps taken after the end.
///
/// The dtype is float64 after every reset and step. A float32 or float16 array assigned by
/// hand keeps its dtype ([`Ty::F32`], [`Ty::F16`]; `physics` then holds its values
/// exactly) until the next step, which computes in that precision as Gymnasium's does
/// (NumPy's float32 `np.cos`/`np.sin` included) and stores float64 again
/// (`np.array(..., dtype=np.float64)`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct State {
    pub physics: [f64; 4],
    pub ty: Ty,
    pub steps_beyond_terminated: Option<u64>,
}

impl State {
    /// The observation: the state cast to float32 (`np.array(state, dtype=np.float32)`).
    #[inline(always)]
    pub fn obs(&self) -> [f32; 4] {
        self.physics.map(|v| v as f32)
    }

    /// Whether stepping from this state makes Gymnasium warn that `step()` is being called
    /// after `terminated = True` (once, on the first step after the terminating one, if
    /// that step ends terminated too).
    #[inline(always)]
    pub fn warns_if_terminated(&self) -> bool {
        self.steps_beyond_terminated == Some(0)
    }
}

/// The message Gymnasium's `logger.warn` gives on the first step after termination.
pub const STEP_AFTER_TERMINATED_WARNING: &str = "You are calling 'step()' even though this environment has already returned terminated = True. You should always call 'reset()' once you receive 'terminated = True' -- any further steps are undefined behavior.";

/// The task: parameters and reward scheme.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CartPole {
    pub params: Params,
    /// Sutton & Barto's rewards: 0 per step, -1 on termination (instead of +1 per step).
    pub sutton_barto_reward: bool,
}

impl CartPole {
    pub fn new(sutton_barto_reward: bool) -> Self {
        CartPole { params: Params::default(), sutton_barto_reward }
    }

    /// A new episode: each state variable uniform in `[low, high)`, drawn in one
    /// `uniform(low, high, size=(4,))`. Refuses (drawing nothing) when `high - low` is not
    /// finite, as NumPy does ([`Error::Bounds`]); `low <= high` is the caller's check
    /// (Gymnasium's `maybe_parse_reset_bounds`).
    pub fn reset(&self, rng: &mut Generator, low: f64, high: f64) -> Result<State> {
        if !(high - low).is_finite() {
            return Err(Error::Bounds { low, high });
        }
        let mut physics = [0.0; 4];
        rng.uniform_fill(low, high, &mut physics);
        Ok(State { physics, ty: Ty::F64, steps_beyond_terminated: None })
    }

    /// One integration step of the physics with the cart pushed right (action 1) or left
    /// (any other action).
    #[inline(always)]
    pub fn physics_step(&self, s: [f64; 4], action: usize) -> [f64; 4] {
        let theta = s[2];
        self.integrate(s, action == PUSH_RIGHT, theta.sin(), theta.cos())
    }

    /// [`CartPole::step`] from a state of another dtype than float64 (a float32 or float16
    /// array assigned by hand): the same equations with each value a [`Num`] of that
    /// dtype, so that every operation has the precision Gymnasium's has (a parameter that
    /// is a Python float takes the state's precision, a NumPy one promotes it as NumPy 2
    /// does: a float64 or integer one to float64, a float32 one a float16 state to
    /// float32), and termination compared in it; the next state is float64, as Gymnasium
    /// stores it.
    #[inline(never)]
    pub fn step_typed(&self, state: &State, action: usize) -> Transition<State> {
        let s = state.physics.map(|v| Num::new(v, state.ty));
        let theta = s[2];
        let next = self.integrate(s, action == PUSH_RIGHT, theta.np_sin(), theta.np_cos());
        let terminated = self.is_terminal(&next);
        self.finish_with(state, next.map(Num::value), terminated)
    }

    /// [`CartPole::physics_step`] of a block of states at once: first every pole angle's
    /// sine and cosine, then the arithmetic of all of them, which the compiler runs side
    /// by side in vector registers. Each row is exactly the single step's result.
    #[inline(always)]
    pub fn physics_block<const B: usize>(&self, s: &mut [[f64; 4]; B], actions: &[u8; B]) {
        let mut sin = [0.0; B];
        let mut cos = [0.0; B];
        for i in 0..B {
            let theta = s[i][2];
            sin[i] = theta.sin();
            cos[i] = theta.cos();
        }
        for i in 0..B {
            s[i] = self.integrate(s[i], usize::from(actions[i]) == PUSH_RIGHT, sin[i], cos[i]);
        }
    }

    /// The equations of motion and the integrator, given the pole angle's sine and cosine.
    /// Written once for both kinds of number ([`Real`]): `f64` for a float64 state, [`Num`]
    /// for a state of another dtype (each parameter entering with its type).
    #[inline(always)]
    fn integrate<T: Real>(&self, s: [T; 4], push_right: bool, sintheta: T, costheta: T) -> [T; 4] {
        let p = &self.params;
        let param = T::param;
        let [x, x_dot, theta, theta_dot] = s;
        let force = if push_right { param(p.force_mag) } else { -param(p.force_mag) };
        let (polemass_length, total_mass, tau) = (param(p.polemass_length), param(p.total_mass), param(p.tau));
        let temp = (force + polemass_length * (theta_dot * theta_dot) * sintheta) / total_mass;
        let thetaacc = (param(p.gravity) * sintheta - costheta * temp)
            / (param(p.length) * (T::py(4.0 / 3.0) - param(p.masspole) * (costheta * costheta) / total_mass));
        let xacc = temp - polemass_length * thetaacc * costheta / total_mass;
        match p.kinematics_integrator {
            Integrator::Euler => {
                [x + tau * x_dot, x_dot + tau * xacc, theta + tau * theta_dot, theta_dot + tau * thetaacc]
            }
            Integrator::SemiImplicitEuler => {
                let x_dot = x_dot + tau * xacc;
                let theta_dot = theta_dot + tau * thetaacc;
                [x + tau * x_dot, x_dot, theta + tau * theta_dot, theta_dot]
            }
        }
    }

    /// Whether the cart has left the track or the pole has fallen (NaN counts as neither,
    /// as in Gymnasium's comparisons, which are in the state's precision).
    #[inline(always)]
    pub fn is_terminal<T: Real>(&self, s: &[T; 4]) -> bool {
        let p = &self.params;
        let [x, _, theta, _] = *s;
        let (x_max, theta_max) = (T::param(p.x_threshold), T::param(p.theta_threshold_radians));
        x.less(-x_max) || x_max.less(x) || theta.less(-theta_max) || theta_max.less(theta)
    }

    /// The pure step. Stepping on after termination goes on integrating, as Gymnasium does:
    /// the reward is then 0 (-1 with Sutton & Barto's rewards) and
    /// [`State::warns_if_terminated`] tells when Gymnasium would warn.
    #[inline(always)]
    pub fn step(&self, state: &State, action: usize) -> Transition<State> {
        if state.ty != Ty::F64 {
            return self.step_typed(state, action);
        }
        self.finish(state, self.physics_step(state.physics, action))
    }

    /// The rest of a step once the physics has given the next `physics`: termination,
    /// the reward, and the count of steps since termination.
    #[inline(always)]
    pub fn finish(&self, state: &State, physics: [f64; 4]) -> Transition<State> {
        self.finish_with(state, physics, self.is_terminal(&physics))
    }

    /// [`CartPole::finish`] once termination is known.
    #[inline(always)]
    fn finish_with(&self, state: &State, physics: [f64; 4], terminated: bool) -> Transition<State> {
        let sb = self.sutton_barto_reward;
        let mut steps_beyond_terminated = state.steps_beyond_terminated;
        let reward = if !terminated {
            if sb {
                0.0
            } else {
                1.0
            }
        } else if let Some(n) = steps_beyond_terminated {
            steps_beyond_terminated = Some(n.saturating_add(1));
            if sb {
                -1.0
            } else {
                0.0
            }
        } else {
            steps_beyond_terminated = Some(0);
            if sb {
                -1.0
            } else {
                1.0
            }
        };
        Transition {
            state: State { physics, ty: Ty::F64, steps_beyond_terminated },
            reward,
            terminated,
            truncated: false,
        }
    }
}

/// CartPole as an [`Env`]: its parameters are a [`CartPole`], its reset options the
/// `(low, high)` of the uniform start (None: Gymnasium's defaults).
pub struct CartPoleEnv;

impl Env for CartPoleEnv {
    type Params = CartPole;
    type State = State;
    type Action = u8;
    type Obs = f32;
    type Info = ();
    type Options = Option<(f64, f64)>;
    const OBS_LEN: usize = 4;

    fn check_options(_p: &CartPole, o: &Option<(f64, f64)>) -> Result<()> {
        match *o {
            Some((low, high)) if !(high - low).is_finite() => Err(Error::Bounds { low, high }),
            _ => Ok(()),
        }
    }

    #[inline(always)]
    fn reset(p: &CartPole, rng: &mut Generator, o: &Option<(f64, f64)>) -> Result<(State, ())> {
        let (low, high) = o.unwrap_or((RESET_LOW, RESET_HIGH));
        Ok((p.reset(rng, low, high)?, ()))
    }

    #[inline(always)]
    fn step(p: &CartPole, state: &mut State, action: u8, _rng: &mut Generator) -> (Outcome, ()) {
        let t = p.step(state, usize::from(action));
        *state = t.state;
        (t.outcome(), ())
    }

    /// The physics of a whole block at once ([`CartPole::physics_block`]) when the block's
    /// sub-envs share their parameters; the step draws nothing, so sub-envs that are not
    /// live are computed and thrown away.
    #[inline(always)]
    fn step_block(
        params: &[CartPole],
        uniform: bool,
        states: &mut [State],
        actions: &[u8],
        live: &[bool],
        _rngs: &mut [Option<Generator>],
        out: &mut [(Outcome, ())],
    ) {
        let (true, Ok(actions), true) =
            (uniform, <&[u8; BLOCK]>::try_from(actions), states.iter().all(|s| s.ty == Ty::F64))
        else {
            // A short last block, sub-envs with parameters of their own, or a state of
            // another dtype: one by one.
            for j in 0..states.len() {
                if live[j] {
                    let t = params[j].step(&states[j], usize::from(actions[j]));
                    states[j] = t.state;
                    out[j] = (t.outcome(), ());
                }
            }
            return;
        };
        let p = &params[0];
        let mut physics = [[0.0; 4]; BLOCK];
        for j in 0..BLOCK {
            physics[j] = states[j].physics;
        }
        p.physics_block(&mut physics, actions);
        for j in 0..BLOCK {
            if live[j] {
                let t = p.finish(&states[j], physics[j]);
                states[j] = t.state;
                out[j] = (t.outcome(), ());
            }
        }
    }

    #[inline(always)]
    fn write_obs(_p: &CartPole, state: &State, out: &mut [f32]) {
        out.copy_from_slice(&state.obs());
    }
}

impl Described for CartPoleEnv {
    const NAME: &'static str = "CartPole";
    const PARAMS: &'static [Field<CartPole>] = &[
        num_field!(CartPole, "gravity", params.gravity),
        num_field!(CartPole, "masscart", params.masscart),
        num_field!(CartPole, "masspole", params.masspole),
        num_field!(CartPole, "total_mass", params.total_mass),
        num_field!(CartPole, "length", params.length),
        num_field!(CartPole, "polemass_length", params.polemass_length),
        num_field!(CartPole, "force_mag", params.force_mag),
        num_field!(CartPole, "tau", params.tau),
        num_field!(CartPole, "theta_threshold_radians", params.theta_threshold_radians),
        num_field!(CartPole, "x_threshold", params.x_threshold),
        bool_field!(CartPole, "sutton_barto_reward", sutton_barto_reward),
        // Any `kinematics_integrator` other than "euler".
        Field {
            name: "semi_implicit",
            get: |p| Value::Bool(p.params.kinematics_integrator == Integrator::SemiImplicitEuler),
            set: |p, v| {
                let semi = v.to_bool("semi_implicit")?;
                p.params.kinematics_integrator = if semi { Integrator::SemiImplicitEuler } else { Integrator::Euler };
                Ok(())
            },
        },
    ];
    const STATE: &'static [Field<State>] = &[
        Field {
            name: "state",
            get: |s| Value::floats(&s.physics),
            set: |s, v| {
                s.physics = v.to_f64s("state")?;
                Ok(())
            },
        },
        // The dtype of the state array: float64, or float32/float16 as assigned by hand
        // (set after `state`, whose values must then be of that dtype).
        Field {
            name: "state_dtype",
            get: |s| s.ty.dtype_value(),
            set: |s, v| {
                s.ty = Ty::state_dtype(v, &s.physics)?;
                Ok(())
            },
        },
        Field {
            name: "steps_beyond_terminated",
            get: |s| Value::opt_u64(s.steps_beyond_terminated),
            set: |s, v| {
                s.steps_beyond_terminated = v.to_opt_u64("steps_beyond_terminated")?;
                Ok(())
            },
        },
    ];
    const INFO: &'static [Field<()>] = &[];
    const ACTIONS: ActionSpace = ActionSpace::Discrete { n: N_ACTIONS, strict: true };
    const OBS: ObsSpace = ObsSpace::Box;
    const STEP_DRAWS: bool = false;
    const TYPED: bool = true;

    fn default_params() -> CartPole {
        CartPole::default()
    }

    #[inline(always)]
    fn action(raw: RawAction) -> Result<u8> {
        super::describe::discrete_u8(Self::NAME, raw)
    }

    fn options(v: &Value) -> Result<Option<(f64, f64)>> {
        match v {
            Value::None => Ok(None),
            v => {
                let [low, high] = v.to_f64s("CartPole's reset bounds (low, high)")?;
                Ok(Some((low, high)))
            }
        }
    }

    fn render(p: &CartPole, s: &State) -> Canvas {
        cartpole_frame(s.physics[0], s.physics[2], p.params.x_threshold.value, p.params.length.value)
    }

    fn may_warn(_p: &CartPole, before: &State) -> bool {
        before.warns_if_terminated()
    }

    /// Gymnasium warns on the first step after the terminating one, if it ends terminated
    /// too, having stored the new state but not yet counted the step.
    fn step_warning(_p: &CartPole, before: &State, after: &State, terminated: bool) -> Option<(&'static str, State)> {
        (terminated && before.warns_if_terminated()).then_some((
            STEP_AFTER_TERMINATED_WARNING,
            State { steps_beyond_terminated: before.steps_beyond_terminated, ..*after },
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derived_constants_come_from_their_parts() {
        assert_eq!(TOTAL_MASS, 0.1 + 1.0);
        assert_eq!(POLE_MASS_LENGTH, 0.1 * 0.5);
        assert_eq!(THETA_THRESHOLD_RADIANS, 24.0 * std::f64::consts::PI / 360.0);
        assert_eq!(observation_high()[0], 4.8f32);
    }

    #[test]
    fn reset_draws_inside_the_bounds_and_refuses_infinite_ranges() {
        let env = CartPole::default();
        let mut rng = Generator::from_seed(0);
        for _ in 0..100 {
            let s = env.reset(&mut rng, RESET_LOW, RESET_HIGH).unwrap();
            assert!(s.physics.iter().all(|v| (RESET_LOW..RESET_HIGH).contains(v)));
        }
        let before = rng;
        assert!(env.reset(&mut rng, f64::NAN, 1.0).is_err());
        assert!(env.reset(&mut rng, -f64::MAX, f64::MAX).is_err());
        assert_eq!(rng, before);
    }

    #[test]
    fn pushing_right_accelerates_right() {
        let env = CartPole::default();
        let s = State { physics: [0.0; 4], ..State::default() };
        let right = env.step(&s, PUSH_RIGHT);
        let right2 = env.step(&right.state, PUSH_RIGHT);
        assert!(right2.state.physics[1] > 0.0 && right2.state.physics[0] > 0.0);
        assert!(right2.state.physics[3] < 0.0, "the pole falls back as the cart pushes right");
        assert_eq!(right.reward, 1.0);
    }

    #[test]
    fn steps_after_termination_count_and_pay_nothing() {
        let env = CartPole::default();
        let mut s = State { physics: [0.0, 0.0, 0.3, 0.0], ..State::default() };
        let mut rewards = vec![];
        for _ in 0..4 {
            let t = env.step(&s, PUSH_LEFT);
            assert!(t.terminated);
            rewards.push(t.reward);
            s = t.state;
        }
        assert_eq!(rewards, [1.0, 0.0, 0.0, 0.0]);
        assert_eq!(s.steps_beyond_terminated, Some(3));
        let sb = CartPole::new(true);
        let t = sb.step(&State { physics: [0.0, 0.0, 0.3, 0.0], ..State::default() }, 0);
        assert_eq!(t.reward, -1.0);
        assert!(t.state.warns_if_terminated());
    }

    #[test]
    fn a_float32_state_steps_in_float32_and_is_stored_in_float64() {
        let env = CartPole::default();
        let physics = [0.3f32, -1.1, 0.17, 2.3].map(f64::from);
        let typed = env.step(&State { physics, ty: Ty::F32, ..State::default() }, 1);
        let plain = env.step(&State { physics, ..State::default() }, 1);
        assert_eq!(typed.state.ty, Ty::F64);
        assert!(typed.state.physics.iter().all(|&v| v == f64::from(v as f32)), "float32 values");
        assert_ne!(typed.state.physics, plain.state.physics);
        // The next step is float64 again.
        assert_eq!(env.step(&typed.state, 0), env.step(&State { ty: Ty::F64, ..typed.state }, 0));
        // A block holding such a state steps it as the single env does.
        use crate::vector::{AutoresetMode, Batch};
        let mut b = Batch::<CartPoleEnv>::seeded(env, BLOCK, AutoresetMode::NextStep, Some(1));
        b.states[3] = State { physics, ty: Ty::F32, ..State::default() };
        b.step(&[1; BLOCK]).unwrap();
        assert_eq!(b.states[3], typed.state);
    }

    #[test]
    fn the_block_physics_is_the_single_step_bit_for_bit() {
        let mut rng = Generator::from_seed(5);
        for integrator in [Integrator::Euler, Integrator::SemiImplicitEuler] {
            let mut env = CartPole::default();
            env.params.kinematics_integrator = integrator;
            for k in 0..2000 {
                // Angles a pole has before it falls, and far beyond.
                let scale = if k % 2 == 0 { 0.21 } else { 3.0 };
                let mut block = [[0.0; 4]; 8];
                for row in block.iter_mut() {
                    rng.uniform_fill(-scale, scale, row);
                }
                let actions: [u8; 8] = std::array::from_fn(|_| (rng.uniform(0.0, 1.0) < 0.5) as u8);
                let singles: Vec<[f64; 4]> =
                    (0..8).map(|i| env.physics_step(block[i], usize::from(actions[i]))).collect();
                env.physics_block(&mut block, &actions);
                for i in 0..8 {
                    assert_eq!(block[i].map(f64::to_bits), singles[i].map(f64::to_bits));
                }
            }
        }
    }

    #[test]
    fn nan_state_is_not_terminal() {
        let env = CartPole::default();
        assert!(!env.is_terminal(&[f64::NAN; 4]));
    }
}
