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
//! too. `angle_normalize` is NumPy's floored remainder ([`np_remainder`]).
//!
//! Randomness: `reset` draws two doubles (angle, then velocity); `step` draws nothing.

use super::libm::Trig;
use super::num::{f16_round, floored_rem, Num, Ty};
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

/// `np.float32 ** 2`: the C library's `powf(x, 2.0f)`.
pub use super::num::powf_2 as py_square_f32;

/// NumPy's `a % b` on floats: the C `fmod`, moved into the sign of `b` (a zero takes the
/// sign of `b`).
#[inline(always)]
pub fn np_remainder(a: f64, b: f64) -> f64 {
    floored_rem(a, b)
}

/// Gymnasium's `angle_normalize`: `((x + pi) % (2 pi)) - pi`, in `[-pi, pi)`.
#[inline(always)]
pub fn angle_normalize(x: f64) -> f64 {
    np_remainder(x + PI, TAU) - PI
}

/// [`angle_normalize`] of a value of any type, in its precision (`np.pi` and `2 * np.pi`
/// are Python floats, which a float32 angle rounds to float32).
#[inline]
pub fn angle_normalize_num(x: Num) -> Num {
    (x + Num::py(PI)).remainder(Num::py(TAU)) - Num::py(PI)
}

/// `np.clip(x, low, high)` on one value, as NumPy's float loop computes it:
/// `min(max(x, low), high)` where `max(a, b)` is `a` if `a` is NaN or `a > b`, else `b`
/// (and `min` likewise), so NaN passes through and `high` wins when `low > high`.
#[inline(always)]
pub fn np_clip(x: f64, low: f64, high: f64) -> f64 {
    let v = if x.is_nan() || x > low { x } else { low };
    if v.is_nan() || v < high {
        v
    } else {
        high
    }
}

/// The torque in the precision Gymnasium computes with it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Torque {
    /// From a float16 action: `np.float16` (held exactly in an `f32`).
    F16(f32),
    /// From a float32 action: `np.float32`.
    F32(f32),
    /// From a float64 or integer action: `np.float64`.
    F64(f64),
}

impl Torque {
    /// The value, exactly.
    pub fn value(self) -> f64 {
        match self {
            Torque::F16(u) | Torque::F32(u) => f64::from(u),
            Torque::F64(u) => u,
        }
    }

    /// The torque as the NumPy scalar Gymnasium holds.
    pub fn num(self) -> Num {
        match self {
            Torque::F16(u) => Num::new(f64::from(u), Ty::F16),
            Torque::F32(u) => Num::new(f64::from(u), Ty::F32),
            Torque::F64(u) => Num::new(u, Ty::F64),
        }
    }
}

/// `[th, thdot]`, the dtype of Gymnasium's state array, and the last clipped torque
/// (Gymnasium's `last_u`, None after a reset), which the picture shows.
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
    pub last_u: Option<Torque>,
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

impl Params {
    /// Whether a parameter other than `g` is a NumPy scalar, whose type Gymnasium's
    /// arithmetic keeps (the float64 step takes those as Python floats):
    /// [`Pendulum::step_typed`] then computes the step.
    #[inline(always)]
    pub fn has_numpy_types(&self) -> bool {
        // Python ints and floats are the two smallest `Ty`s.
        let any =
            self.max_speed.ty as u8 | self.max_torque.ty as u8 | self.dt.ty as u8 | self.m.ty as u8 | self.l.ty as u8;
        any > Ty::PyFloat as u8
    }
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

    /// `np.clip(u, -max_torque, max_torque)[0]` for an action of one value: a float32
    /// action is clipped in float32 against the bounds rounded to float32 (a float16 one in
    /// float16).
    #[inline(always)]
    pub fn clip(&self, u: f64, float32: bool) -> Torque {
        let bound = self.params.max_torque.value;
        if float32 {
            let (low, high) = ((-bound) as f32, bound as f32);
            Torque::F32(np_clip(u, f64::from(low), f64::from(high)) as f32)
        } else {
            Torque::F64(np_clip(u, -bound, bound))
        }
    }

    /// [`Pendulum::clip`] of a torque, in its precision.
    #[inline(always)]
    pub fn clip_torque(&self, u: Torque) -> Torque {
        match u {
            Torque::F16(v) => {
                let bound = self.params.max_torque.value;
                Torque::F16(np_clip(f64::from(v), f16_round(-bound), f16_round(bound)) as f32)
            }
            Torque::F32(v) => self.clip(f64::from(v), true),
            Torque::F64(v) => self.clip(v, false),
        }
    }

    /// The pure step for a torque already clipped by [`Pendulum::clip`], from a float64
    /// state (one of another dtype: [`Pendulum::step_typed`]).
    #[inline(always)]
    pub fn step_clipped(&self, state: &State, u: Torque) -> Transition<State> {
        let p = &self.params;
        let State { th, thdot, .. } = *state;
        let (m, l, dt) = (p.m.value, p.l.value, p.dt.value);
        // `3 * g / (2 * l)` in the precision of `g`'s type (a float32 `g` keeps it float32),
        // promoted to float64 where it meets `np.sin(th)`.
        let int = |v: f64| Num::new(v, Ty::PyInt);
        let gravity_coef = ((int(3.0) * p.g) / (int(2.0) * p.l)).value;
        let torque_coef = 3.0 / (m * py_square(l));
        // `0.001 * (u**2)` and `3.0 / (m * l**2) * u` in the torque's precision.
        let (torque_cost, torque_term) = match u {
            // NumPy's half arithmetic: each operation in float32, rounded to half.
            Torque::F16(u) => {
                let half = |x: f32| f16_round(f64::from(x)) as f32;
                let square = half(py_square_f32(u));
                let cost = half(f16_round(TORQUE_COST) as f32 * square);
                (f64::from(cost), f64::from(half(f16_round(torque_coef) as f32 * u)))
            }
            Torque::F32(u) => (f64::from(TORQUE_COST as f32 * py_square_f32(u)), f64::from(torque_coef as f32 * u)),
            Torque::F64(u) => (TORQUE_COST * py_square(u), torque_coef * u),
        };
        let costs = py_square(angle_normalize(th)) + SPEED_COST * py_square(thdot) + torque_cost;
        let newthdot = thdot + (gravity_coef * th.sin() + torque_term) * dt;
        let newthdot = np_clip(newthdot, -p.max_speed.value, p.max_speed.value);
        let newth = th + newthdot * dt;
        let state = State { th: newth, thdot: newthdot, ty: Ty::F64, last_u: Some(u) };
        Transition { state, reward: -costs, terminated: false, truncated: false }
    }

    /// [`Pendulum::step_clipped`] from a state of another dtype than float64 (a float32 or
    /// float16 array assigned by hand, or kept by the steps since), or with parameters that
    /// are NumPy scalars ([`Params::has_numpy_types`]): Gymnasium's step with
    /// each value a [`Num`] of its type (the state's dtype, the torque's, the parameters'
    /// as given), so every operation has NumPy 2's precision; also the reward's type
    /// (`-costs`: a `np.float32` where all of the cost is float32).
    #[inline(never)]
    pub fn step_typed(&self, state: &State, u: Torque) -> (Transition<State>, Ty) {
        let p = &self.params;
        let (th, thdot, torque) = (Num::new(state.th, state.ty), Num::new(state.thdot, state.ty), u.num());
        let (py, int) = (Num::py, |v: f64| Num::new(v, Ty::PyInt));
        let costs =
            angle_normalize_num(th).square() + py(SPEED_COST) * thdot.square() + py(TORQUE_COST) * torque.square();
        let gravity_term = int(3.0) * p.g / (int(2.0) * p.l) * th.np_trig(Trig::Sin);
        let torque_term = py(3.0) / (p.m * p.l.square()) * torque;
        let newthdot = (thdot + (gravity_term + torque_term) * p.dt).clip(-p.max_speed, p.max_speed);
        let newth = th + newthdot * p.dt;
        // `np.array([newth, newthdot])`: the dtype both promote to.
        let ty = Ty::promote(newth.ty, newthdot.ty);
        let state = State { th: newth.value, thdot: newthdot.value, ty, last_u: Some(u) };
        (Transition { state, reward: -costs.value, terminated: false, truncated: false }, costs.ty)
    }

    /// The pure step: the action `u` (in the precision of its dtype) clipped as Gymnasium
    /// clips it, then [`Pendulum::step_clipped`]. The next state keeps the clipped torque
    /// as `last_u`, as Gymnasium does for the picture.
    #[inline(always)]
    pub fn step(&self, state: &State, u: Torque) -> Transition<State> {
        self.step_with_reward_type(state, u).0
    }

    /// [`Pendulum::step`] and the type of the reward (float64 unless the state's dtype
    /// makes the whole cost float32 or float16). A state of another dtype than float64, or
    /// NumPy parameters, take [`Pendulum::step_typed`], the clip of the action then in the
    /// type the action and `max_torque` promote to, as `np.clip` computes it.
    #[inline(always)]
    pub fn step_with_reward_type(&self, state: &State, u: Torque) -> (Transition<State>, Ty) {
        if state.ty != Ty::F64 || self.params.has_numpy_types() {
            let bound = self.params.max_torque;
            return self.step_typed(state, torque_of(u.num().clip(-bound, bound)));
        }
        (self.step_clipped(state, self.clip_torque(u)), Ty::F64)
    }
}

/// Pendulum as an [`Env`]: its parameters are a [`Pendulum`], its action the torque in the
/// precision of the action's dtype, its reset options `(x_init, y_init)` (None: pi and 1).
pub struct PendulumEnv;

impl Env for PendulumEnv {
    type Params = Pendulum;
    type State = State;
    type Action = Torque;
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
    fn step(p: &Pendulum, state: &mut State, u: Torque, _rng: &mut Generator) -> (Outcome, Ty) {
        let (t, reward_type) = p.step_with_reward_type(state, u);
        *state = t.state;
        (t.outcome(), reward_type)
    }

    #[inline(always)]
    fn write_obs(_p: &Pendulum, state: &State, out: &mut [f32]) {
        out.copy_from_slice(&state.obs());
    }
}

/// The torque of a value: `np.float32` stays float32, anything else is float64.
fn torque_of(n: Num) -> Torque {
    match n.ty {
        Ty::F16 => Torque::F16(f16_round(n.value) as f32),
        Ty::F32 => Torque::F32(n.value as f32),
        _ => Torque::F64(n.value),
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
            get: |s| match s.last_u {
                None => Value::None,
                Some(Torque::F16(u)) => Value::Typed(Num::new(f64::from(u), Ty::F16)),
                Some(Torque::F32(u)) => Value::Typed(Num::new(f64::from(u), Ty::F32)),
                Some(Torque::F64(u)) => Value::Typed(Num::new(u, Ty::F64)),
            },
            set: |s, v| {
                s.last_u = match v {
                    Value::None => None,
                    v => Some(torque_of(Num::from_value(v, "last_u")?)),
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

    /// `np.clip(u, ...)` keeps a float32 action float32 and makes anything else float64.
    #[inline(always)]
    fn action(raw: RawAction) -> Result<Torque> {
        match raw {
            RawAction::Box { value } => Ok(torque_of(value)),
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
        frame(s.th, s.last_u.map(Torque::value), p.params.screen_dim)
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
        assert_eq!(np_remainder(-1.0, 3.0), 2.0);
        assert_eq!(np_remainder(1.0, -3.0), -2.0);
        assert_eq!(np_remainder(-3.0, 3.0).to_bits(), 0.0f64.to_bits());
    }

    #[test]
    fn clip_keeps_the_precision() {
        let env = Pendulum::default();
        assert_eq!(env.clip(3.5, true), Torque::F32(2.0));
        assert_eq!(env.clip(-3.5, false), Torque::F64(-2.0));
        assert_eq!(env.clip(0.5, false), Torque::F64(0.5));
        let odd = Pendulum::new(Params { max_torque: Num::py(0.1), ..Params::default() });
        assert_eq!(odd.clip(1.0, true), Torque::F32(0.1f32));
    }

    #[test]
    fn upright_and_still_costs_nothing_and_stays() {
        let env = Pendulum::default();
        let t = env.step(&State { th: 0.0, thdot: 0.0, ty: Ty::F64, last_u: None }, Torque::F32(0.0));
        assert_eq!(t.reward, 0.0);
        assert_eq!(t.state, State { th: 0.0, thdot: 0.0, ty: Ty::F64, last_u: Some(Torque::F32(0.0)) });
        assert!(!t.terminated && !t.truncated);
    }

    #[test]
    fn worst_cost_is_gymnasiums_bound() {
        let env = Pendulum::default();
        let t = env.step(&State { th: PI - 1e-12, thdot: MAX_SPEED, ..State::default() }, Torque::F64(2.0));
        assert!((t.reward + 16.273_604_4).abs() < 1e-6, "{}", t.reward);
    }

    #[test]
    fn velocity_is_clipped() {
        let env = Pendulum::default();
        let t = env.step(&State { th: 1.0, thdot: 7.9, ..State::default() }, Torque::F64(2.0));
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
        let (t, reward_type) = env.step_with_reward_type(&s, Torque::F32(1.5));
        assert_eq!((t.state.ty, reward_type), (Ty::F32, Ty::F32));
        assert!([t.state.th, t.state.thdot, t.reward].iter().all(|&v| v == f64::from(v as f32)));
        assert_ne!(t.state.th, env.step(&State { ty: Ty::F64, ..s }, Torque::F32(1.5)).state.th);
        // A float64 torque makes the next state float64, and the cost with it.
        let (t, reward_type) = env.step_with_reward_type(&s, Torque::F64(1.5));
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
            let a = if k % 2 == 0 { Torque::F32(u as f32) } else { Torque::F64(u) };
            b.step(&[a, a]).unwrap();
            let t = env.step(&s, a);
            s = t.state;
            assert_eq!(b.states[1], s);
            assert_eq!(b.rewards[1].to_bits(), t.reward.to_bits());
            assert_eq!(&b.obs[3..6], &s.obs());
        }
    }
}
