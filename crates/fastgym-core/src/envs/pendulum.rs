//! Pendulum-v1, as Gymnasium 1.4 computes it: swing a pendulum up and keep it upright.
//!
//! The state is the angle `th` (0 upright, counter-clockwise positive) and the angular
//! velocity `thdot`; the action is a torque clipped to `[-max_torque, max_torque]`. Each
//! step costs `angle_normalize(th)² + 0.1 thdot² + 0.001 u²` (the reward is minus that) and
//! integrates `thdot += (3g/(2l) sin th + 3/(m l²) u) dt`, clipped to `±max_speed`, then
//! `th += thdot dt` (semi-implicit Euler). There is no termination: the registered id
//! truncates after 200 steps.
//!
//! ## Precision
//! The state is a float64 array (`np_random.uniform` with array bounds, then
//! `np.array([newth, newthdot])`), so everything that touches only the state is float64.
//! The torque keeps the action's dtype through `np.clip(u, -max_torque, max_torque)[0]`:
//! - a float32 action stays float32, and under NumPy 2's promotion rules (NEP 50) a Python
//!   float meeting it is rounded to float32 first, so `0.001 * (u**2)` and
//!   `3.0 / (m * l**2) * u` are float32 arithmetic (with float32 `powf(u, 2)`), promoted to
//!   float64 only when they meet the float64 terms;
//! - a float64 action, and an integer one (which `np.clip` with float bounds makes
//!   float64), is float64 throughout.
//!
//! `np.sin`/`np.cos` on float64 scalars, `x**2` and Python's `l**2` are the C library's
//! `sin`, `cos` and `pow(x, 2.0)`, which [`f64::sin`], [`f64::cos`] and [`py_square`] call
//! too. `angle_normalize` is NumPy's floored remainder ([`floored_rem`]).
//!
//! The step is written once ([`Pendulum::step_in`]) over [`Real`]: `f64` (with an `f32`
//! torque for a float32 action) for a float64 state, [`Num`] for any other (a float32 or
//! float16 state assigned by hand, a float16 action), each value then of its NumPy type.
//!
//! Randomness: `reset` draws two doubles (angle, then velocity); `step` draws nothing.

use super::libm::Trig;
#[cfg(doc)]
use super::num::floored_rem;
use super::num::{Num, Real, Ty};
use super::{ActionSpace, Described, Env, Field, ObsSpace, Outcome, RawAction, Transition, Value};
use crate::error::{Error, Result};
use crate::num_field;
use crate::render::pendulum::{frame, MAX_SCREEN_DIM, SCREEN_DIM};
use crate::render::Canvas;
use crate::rng::Generator;
use std::f64::consts::{PI, TAU};

/// Largest angular speed, in rad/s (`max_speed = 8`, an int in Gymnasium).
pub const MAX_SPEED: f64 = 8.0;
/// Largest torque, in N m: actions are clipped to `[-MAX_TORQUE, MAX_TORQUE]`.
pub const MAX_TORQUE: f64 = 2.0;
/// Time step, in seconds.
pub const DT: f64 = 0.05;
/// Default gravity, in m/s² (the `g` keyword).
pub const GRAVITY: f64 = 10.0;
/// Mass of the pendulum, in kg, and its length, in m.
pub const MASS: f64 = 1.0;
pub const LENGTH: f64 = 1.0;
/// Weight of the squared angular velocity in the cost.
pub const SPEED_COST: f64 = 0.1;
/// Weight of the squared torque in the cost.
pub const TORQUE_COST: f64 = 0.001;
/// Default half-widths of the uniform reset draws: angle in `[-pi, pi]`, velocity in
/// `[-1, 1]` (the `x_init` and `y_init` reset options).
pub const DEFAULT_X: f64 = PI;
pub const DEFAULT_Y: f64 = 1.0;
/// Observation length: `cos th, sin th, thdot`.
pub const OBS_DIM: usize = 3;

pub use super::libm::py_square;

/// Gymnasium's `angle_normalize`: `((x + pi) % (2 pi)) - pi`, in `[-pi, pi)`, in the
/// precision of `x` (`np.pi` and `2 * np.pi` are Python floats, which a float32 angle
/// rounds to float32).
#[inline(always)]
pub fn angle_normalize<T: Real>(x: T) -> T {
    (x + T::py(PI)).remainder(T::py(TAU)) - T::py(PI)
}

/// `[th, thdot]`, the dtype of Gymnasium's state array, and the last clipped torque with
/// its NumPy type (Gymnasium's `last_u`, None after a reset), which the picture shows.
///
/// The dtype is float64 after a reset. A float32 or float16 array assigned by hand keeps
/// its dtype ([`Ty::F32`], [`Ty::F16`]; `th` and `thdot` then hold its values exactly), and
/// so does every step from it whose arithmetic stays in that precision (a float32 state
/// stepped with float32 actions stays float32 for the whole episode, as in Gymnasium); a
/// float64 action or parameter makes the next state float64.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct State {
    pub th: f64,
    pub thdot: f64,
    pub ty: Ty,
    pub last_u: Option<Num>,
}

impl State {
    /// `np.array([np.cos(th), np.sin(th), thdot], dtype=np.float32)`, the cosine and sine
    /// in the state's precision (NumPy's own float32 ones for a float32 state).
    #[inline]
    pub fn obs(&self) -> [f32; OBS_DIM] {
        if self.ty != Ty::F64 {
            let th = Num::new(self.th, self.ty);
            return [th.np_trig(Trig::Cos).value as f32, th.np_trig(Trig::Sin).value as f32, self.thdot as f32];
        }
        [self.th.cos() as f32, self.th.sin() as f32, self.thdot as f32]
    }
}

/// Why NumPy's `uniform` refuses the reset bounds (it raises before drawing anything).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum UniformError {
    /// Some `high - low` is infinite or NaN: NumPy's `OverflowError`.
    NotFinite { x: f64, y: f64 },
    /// Some `high - low` is negative (or -0.0): NumPy's `ValueError`.
    Negative { x: f64, y: f64 },
}

impl std::fmt::Display for UniformError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            UniformError::NotFinite { x, y } => {
                write!(f, "Range exceeds valid bounds (x_init={x}, y_init={y}: high - low = 2 * bound must be finite)")
            }
            UniformError::Negative { x, y } => {
                write!(f, "high - low < 0 (x_init={x}, y_init={y}: the bounds must not be negative)")
            }
        }
    }
}

impl std::error::Error for UniformError {}

impl From<UniformError> for Error {
    /// NumPy's `OverflowError` and `ValueError`.
    fn from(e: UniformError) -> Error {
        match e {
            UniformError::NotFinite { .. } => Error::Overflow(e.to_string()),
            UniformError::Negative { .. } => Error::Value(e.to_string()),
        }
    }
}

/// What Gymnasium lets a user change on a `PendulumEnv` (its instance attributes), each
/// with the type it was given (`max_speed` is an int in Gymnasium, the others floats), and
/// the side of the picture.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Params {
    pub max_speed: Num,
    pub max_torque: Num,
    pub dt: Num,
    pub g: Num,
    pub m: Num,
    pub l: Num,
    pub screen_dim: usize,
}

impl Default for Params {
    fn default() -> Self {
        Params {
            max_speed: Num::new(MAX_SPEED, Ty::PyInt),
            max_torque: Num::py(MAX_TORQUE),
            dt: Num::py(DT),
            g: Num::py(GRAVITY),
            m: Num::py(MASS),
            l: Num::py(LENGTH),
            screen_dim: SCREEN_DIM,
        }
    }
}

/// The pendulum under one set of [`Params`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Pendulum {
    pub params: Params,
}

impl Pendulum {
    pub fn new(params: Params) -> Self {
        Pendulum { params }
    }

    /// A new episode: `np_random.uniform(low=-high, high=high)` with `high = [x, y]`, so the
    /// angle is uniform in `[-x, x)` and the velocity in `[-y, y)`. Refuses (drawing
    /// nothing) the bounds NumPy refuses: an infinite or NaN range first, then a negative
    /// one.
    pub fn reset(&self, rng: &mut Generator, x: f64, y: f64) -> std::result::Result<State, UniformError> {
        let range = Self::check_bounds(x, y)?;
        let th = -x + range[0] * rng.random();
        let thdot = -y + range[1] * rng.random();
        Ok(State { th, thdot, ty: Ty::F64, last_u: None })
    }

    /// The ranges `high - low` of the reset's draws, or what NumPy refuses of them.
    fn check_bounds(x: f64, y: f64) -> std::result::Result<[f64; 2], UniformError> {
        let range = [x - -x, y - -y];
        if !range.iter().all(|r| r.is_finite()) {
            return Err(UniformError::NotFinite { x, y });
        }
        if range.iter().any(|r| r.is_sign_negative()) {
            return Err(UniformError::Negative { x, y });
        }
        Ok(range)
    }

    /// Gymnasium's step from `th`, `thdot` with the action `u`, written once for every
    /// kind of number ([`Real`]): the state's (`T`) and the action's (`U`, which `T`
    /// promotes). `np.clip(u, -max_torque, max_torque)` is in the action's precision, and
    /// so are `0.001 * (u**2)` and `3.0 / (m * l**2) * u`, promoted where they meet the
    /// state's terms; `3 * g / (2 * l)` and `3.0 / (m * l**2)` are in the parameters' own
    /// types (a float32 `g` keeps that coefficient float32). Gives the next `th`, `thdot`,
    /// the costs (minus the reward) and the clipped torque.
    #[inline(always)]
    pub fn step_in<T: Real, U: Real + Into<T>>(&self, th: T, thdot: T, u: U) -> (T, T, T, U) {
        let p = &self.params;
        let max_torque = U::param(p.max_torque);
        let u = u.clip(-max_torque, max_torque);
        let torque_cost: T = (U::py(TORQUE_COST) * u.square()).into();
        let costs = angle_normalize(th).square() + T::py(SPEED_COST) * thdot.square() + torque_cost;
        let gravity_coef = T::param(Num::new(3.0, Ty::PyInt) * p.g / (Num::new(2.0, Ty::PyInt) * p.l));
        let torque_term: T = (U::param(Num::py(3.0) / (p.m * p.l.square())) * u).into();
        let (dt, max_speed) = (T::param(p.dt), T::param(p.max_speed));
        let newthdot = (thdot + (gravity_coef * th.np_sin() + torque_term) * dt).clip(-max_speed, max_speed);
        let newth = th + newthdot * dt;
        (newth, newthdot, costs, u)
    }

    /// Whether a float32 torque's arithmetic stays float32 with these parameters (none of
    /// `max_torque` and `3.0 / (m * l**2)` is a float64 or integer NumPy scalar, which
    /// would promote it to float64).
    #[inline(always)]
    fn float32_torque_stays(&self) -> bool {
        let p = &self.params;
        // `3.0 / (m * l**2)` is of such a type exactly when `m` or `l` is.
        let promotes = |n: Num| matches!(n.ty, Ty::F64 | Ty::Int);
        !(promotes(p.max_torque) || promotes(p.m) || promotes(p.l))
    }

    /// The pure step: the action `u` (in the precision of its type) clipped as Gymnasium
    /// clips it, then the dynamics ([`Pendulum::step_in`]). The next state keeps the
    /// clipped torque as `last_u`, as Gymnasium does for the picture.
    #[inline(always)]
    pub fn step(&self, state: &State, u: Num) -> Transition<State> {
        self.step_with_reward_type(state, u).0
    }

    /// [`Pendulum::step`] and the type of the reward (float64 unless the state's dtype
    /// makes the whole cost float32 or float16). A float64 state computes with `f64` (a
    /// float32 action's torque terms with `f32`); any other state, or a float16 action,
    /// with [`Num`]s.
    #[inline(always)]
    pub fn step_with_reward_type(&self, state: &State, u: Num) -> (Transition<State>, Ty) {
        if state.ty == Ty::F64 {
            match u.ty {
                Ty::F64 => return Self::finish(self.step_in(state.th, state.thdot, u.value)),
                Ty::F32 if self.float32_torque_stays() => {
                    return Self::finish(self.step_in(state.th, state.thdot, u.value as f32))
                }
                _ => {}
            }
        }
        let (th, thdot) = (Num::new(state.th, state.ty), Num::new(state.thdot, state.ty));
        Self::finish(self.step_in(th, thdot, u))
    }

    /// The next state and the reward, and its type, from what [`Pendulum::step_in`] gives:
    /// the state's dtype is the one `np.array([newth, newthdot])` gives.
    #[inline(always)]
    fn finish<T: Real, U: Real>((th, thdot, costs, u): (T, T, T, U)) -> (Transition<State>, Ty) {
        let (th, thdot, costs) = (th.num(), thdot.num(), costs.num());
        let state = State { th: th.value, thdot: thdot.value, ty: Ty::promote(th.ty, thdot.ty), last_u: Some(u.num()) };
        (Transition { state, reward: -costs.value, terminated: false, truncated: false }, costs.ty)
    }
}

/// Pendulum as an [`Env`]: its parameters are a [`Pendulum`], its action the torque with
/// the action's NumPy type, its reset options `(x_init, y_init)` (None: pi and 1).
pub struct PendulumEnv;

impl Env for PendulumEnv {
    type Params = Pendulum;
    type State = State;
    type Action = Num;
    type Obs = f32;
    /// The type of the step's reward.
    type Info = Ty;
    type Options = Option<(f64, f64)>;
    const OBS_LEN: usize = OBS_DIM;

    fn check_options(_p: &Pendulum, o: &Option<(f64, f64)>) -> Result<()> {
        match *o {
            Some((x, y)) => Ok(Pendulum::check_bounds(x, y).map(|_| ())?),
            None => Ok(()),
        }
    }

    fn reset(p: &Pendulum, rng: &mut Generator, o: &Option<(f64, f64)>) -> Result<(State, Ty)> {
        let (x, y) = o.unwrap_or((DEFAULT_X, DEFAULT_Y));
        Ok((p.reset(rng, x, y)?, Ty::F64))
    }

    #[inline(always)]
    fn step(p: &Pendulum, state: &mut State, u: Num, _rng: &mut Generator) -> (Outcome, Ty) {
        let (t, reward_type) = p.step_with_reward_type(state, u);
        *state = t.state;
        (t.outcome(), reward_type)
    }

    #[inline(always)]
    fn write_obs(_p: &Pendulum, state: &State, out: &mut [f32]) {
        out.copy_from_slice(&state.obs());
    }
}

impl Described for PendulumEnv {
    const NAME: &'static str = "Pendulum";
    const PARAMS: &'static [Field<Pendulum>] = &[
        num_field!(Pendulum, "max_speed", params.max_speed),
        num_field!(Pendulum, "max_torque", params.max_torque),
        num_field!(Pendulum, "dt", params.dt),
        num_field!(Pendulum, "g", params.g),
        num_field!(Pendulum, "m", params.m),
        num_field!(Pendulum, "l", params.l),
        crate::screen_dim_field!(Pendulum, "screen_dim", MAX_SCREEN_DIM, params.screen_dim),
    ];
    const STATE: &'static [Field<State>] = &[
        Field {
            name: "state",
            get: |s| Value::floats(&[s.th, s.thdot]),
            set: |s, v| {
                let [th, thdot] = v.to_f64s("state [theta, theta_dot]")?;
                (s.th, s.thdot) = (th, thdot);
                Ok(())
            },
        },
        // The dtype of the state array: float64, or float32/float16 as assigned by hand
        // and kept by the steps (set after `state`, whose values must then be of that dtype).
        Field {
            name: "state_dtype",
            get: |s| s.ty.dtype_value(),
            set: |s, v| {
                s.ty = Ty::state_dtype(v, &[s.th, s.thdot])?;
                Ok(())
            },
        },
        Field {
            name: "last_u",
            get: |s| s.last_u.map_or(Value::None, Num::to_value),
            set: |s, v| {
                s.last_u = match v {
                    Value::None => None,
                    v => Some(Num::from_value(v, "last_u")?),
                };
                Ok(())
            },
        },
    ];
    const INFO: &'static [Field<Ty>] = &[];
    const ACTIONS: ActionSpace = ActionSpace::Box;
    const OBS: ObsSpace = ObsSpace::Box;
    const STEP_DRAWS: bool = false;
    const TYPED: bool = true;

    fn default_params() -> Pendulum {
        Pendulum::default()
    }

    /// The action's value with its type, which `np.clip(u, ...)` keeps.
    #[inline(always)]
    fn action(raw: RawAction) -> Result<Num> {
        match raw {
            RawAction::Box { value } => Ok(value),
            other => Err(Error::Action(format!("Pendulum's actions are a Box of shape (1,), got {other:?}"))),
        }
    }

    fn options(v: &Value) -> Result<Option<(f64, f64)>> {
        match v {
            Value::None => Ok(None),
            v => {
                let [x, y] = v.to_f64s("Pendulum's reset options (x_init, y_init)")?;
                Ok(Some((x, y)))
            }
        }
    }

    /// A NumPy scalar of the reward's type: float64, or float32/float16 from such a state.
    #[inline(always)]
    fn reward_value(_p: &Pendulum, reward_type: &Ty, reward: f64) -> Value {
        Value::Typed(Num::new(reward, *reward_type))
    }

    fn render(p: &Pendulum, s: &State) -> Canvas {
        frame(s.th, s.last_u.map(|u| u.value), p.params.screen_dim)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn angle_normalize_lands_in_minus_pi_to_pi() {
        for i in -1000..1000 {
            let x = f64::from(i) * 0.037;
            let a = angle_normalize(x);
            assert!((-PI..PI).contains(&a), "{x} -> {a}");
            assert!(((x - a) / TAU - ((x - a) / TAU).round()).abs() < 1e-9);
        }
        let a32 = angle_normalize(Num::new(f64::from(7.5f32), Ty::F32));
        assert_eq!(a32, Num::new(f64::from(angle_normalize(7.5f32)), Ty::F32));
    }

    #[test]
    fn the_clipped_torque_keeps_the_actions_precision() {
        let env = Pendulum::default();
        let state = State::default();
        let last_u = |u: Num| env.step(&state, u).state.last_u.unwrap();
        assert_eq!(last_u(Num::new(3.5, Ty::F32)), Num::new(2.0, Ty::F32));
        assert_eq!(last_u(Num::new(-3.5, Ty::F64)), Num::new(-2.0, Ty::F64));
        assert_eq!(last_u(Num::new(0.5, Ty::F64)), Num::new(0.5, Ty::F64));
        let odd = Pendulum::new(Params { max_torque: Num::py(0.1), ..Params::default() });
        assert_eq!(odd.step(&state, Num::new(1.0, Ty::F32)).state.last_u, Some(Num::new(f64::from(0.1f32), Ty::F32)));
        // A float64 bound makes the float32 torque float64, as `np.clip` promotes it.
        let wide = Pendulum::new(Params { max_torque: Num::new(0.1, Ty::F64), ..Params::default() });
        assert_eq!(wide.step(&state, Num::new(1.0, Ty::F32)).state.last_u, Some(Num::new(0.1, Ty::F64)));
    }

    #[test]
    fn upright_and_still_costs_nothing_and_stays() {
        let env = Pendulum::default();
        let t = env.step(&State { th: 0.0, thdot: 0.0, ty: Ty::F64, last_u: None }, Num::new(0.0, Ty::F32));
        assert_eq!(t.reward, 0.0);
        assert_eq!(t.state, State { th: 0.0, thdot: 0.0, ty: Ty::F64, last_u: Some(Num::new(0.0, Ty::F32)) });
        assert!(!t.terminated && !t.truncated);
    }

    #[test]
    fn worst_cost_is_gymnasiums_bound() {
        let env = Pendulum::default();
        let t = env.step(&State { th: PI - 1e-12, thdot: MAX_SPEED, ..State::default() }, Num::new(2.0, Ty::F64));
        assert!((t.reward + 16.273_604_4).abs() < 1e-6, "{}", t.reward);
    }

    #[test]
    fn velocity_is_clipped() {
        let env = Pendulum::default();
        let t = env.step(&State { th: 1.0, thdot: 7.9, ..State::default() }, Num::new(2.0, Ty::F64));
        assert_eq!(t.state.thdot, MAX_SPEED);
        assert_eq!(t.state.th, 1.0 + MAX_SPEED * DT);
    }

    #[test]
    fn reset_draws_within_bounds_and_refuses_what_numpy_refuses() {
        let env = Pendulum::default();
        let mut rng = Generator::from_seed(3);
        for _ in 0..100 {
            let s = env.reset(&mut rng, DEFAULT_X, DEFAULT_Y).unwrap();
            assert!(s.th.abs() <= PI && s.thdot.abs() <= 1.0);
        }
        let before = rng;
        assert!(matches!(env.reset(&mut rng, f64::INFINITY, 1.0), Err(UniformError::NotFinite { .. })));
        assert!(matches!(env.reset(&mut rng, -1.0, f64::NAN), Err(UniformError::NotFinite { .. })));
        assert!(matches!(env.reset(&mut rng, -1.0, 1.0), Err(UniformError::Negative { .. })));
        assert!(matches!(env.reset(&mut rng, -0.0, 1.0), Err(UniformError::Negative { .. })));
        assert_eq!(rng, before);
    }

    #[test]
    fn a_float32_state_stays_float32_with_float32_torques_only() {
        let env = Pendulum::default();
        let s = State { th: f64::from(2.5f32), thdot: f64::from(-3.25f32), ty: Ty::F32, last_u: None };
        let (t, reward_type) = env.step_with_reward_type(&s, Num::new(1.5, Ty::F32));
        assert_eq!((t.state.ty, reward_type), (Ty::F32, Ty::F32));
        assert!([t.state.th, t.state.thdot, t.reward].iter().all(|&v| v == f64::from(v as f32)));
        assert_ne!(t.state.th, env.step(&State { ty: Ty::F64, ..s }, Num::new(1.5, Ty::F32)).state.th);
        // A float64 torque makes the next state float64, and the cost with it.
        let (t, reward_type) = env.step_with_reward_type(&s, Num::new(1.5, Ty::F64));
        assert_eq!((t.state.ty, reward_type), (Ty::F64, Ty::F64));
    }

    #[test]
    fn a_sub_env_of_a_batch_is_the_single_env_in_both_precisions() {
        use crate::vector::{AutoresetMode, Batch};
        let env = Pendulum::default();
        let mut b = Batch::<PendulumEnv>::seeded(env, 2, AutoresetMode::NextStep, Some(200));
        let mut rng = Generator::from_seed(1);
        let mut s = env.reset(&mut rng, DEFAULT_X, DEFAULT_Y).unwrap();
        assert_eq!(b.states[1], s);
        for k in 0..50 {
            let u = (k as f64 * 0.37).sin() * 3.0;
            let a = if k % 2 == 0 { Num::new(f64::from(u as f32), Ty::F32) } else { Num::new(u, Ty::F64) };
            b.step(&[a, a]).unwrap();
            let t = env.step(&s, a);
            s = t.state;
            assert_eq!(b.states[1], s);
            assert_eq!(b.rewards[1].to_bits(), t.reward.to_bits());
            assert_eq!(&b.obs[3..6], &s.obs());
        }
    }
}
