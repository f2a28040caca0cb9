//! Acrobot-v1, as Gymnasium 1.4 computes it (Sutton 1996; Sutton & Barto 2018).
//!
//! Two links hang from a fixed pivot; a torque of -1, 0 or +1 at the joint between them
//! must swing the free end above [`TARGET_HEIGHT`]. The dynamics are integrated over
//! [`DT`] seconds with one step of classic fourth-order Runge-Kutta.
//!
//! ## Precision
//! Gymnasium's step is NumPy arithmetic, reproduced here operation by operation:
//! - `reset` draws `np_random.uniform(low, high, size=(4,))` and casts it to float32, so the
//!   state is a float32 array until the first step, and the first observation's `cos` and
//!   `sin` are NumPy's own float32 `np.cos`/`np.sin` (a SIMD polynomial, not the C
//!   library's `cosf`/`sinf`): [`np_cos_f32`] and [`np_sin_f32`] (in [`super::libm`]) compute them the same way;
//! - `step` appends the torque (`np.append`, which promotes to float64), integrates with
//!   Gymnasium's `rk4` (array arithmetic `y0 + dt2 * k1`, ..., element by element in float64,
//!   in the same order), wraps the angles and bounds the velocities: from then on the state
//!   is float64 and every `cos`/`sin` is the C library's (`np.cos` on float64 scalars calls
//!   it, and so do [`f64::cos`] and [`f64::sin`]);
//! - `x**2` (on Python floats and NumPy float64 scalars alike) is the C library's
//!   `pow(x, 2.0)`, which is not always `x * x`: [`py_square`] calls it too.
//!
//! Randomness: `reset` draws four doubles; `step` draws one `uniform(-n, n)` per step only
//! when the torque noise `n` is positive.

use super::describe::{bounds, check_uniform};
use super::libm::{np_cos_f32, np_sin_f32, py_square, Trig};
use super::num::{Num, Ty};
use super::{ActionSpace, Described, Env, Field, ObsSpace, Outcome, RawAction, Transition, Value};
use crate::error::{Error, Result};
use crate::float_field;
use crate::render::acrobot::{frame, MAX_SCREEN_DIM, SCREEN_DIM};
use crate::render::Canvas;
use crate::rng::Generator;
use std::f64::consts::{FRAC_PI_2, PI};

/// Integration time step, in seconds (`AcrobotEnv.dt`).
pub const DT: f64 = 0.2;
/// Length of the first (upper) link, in metres.
pub const LINK_LENGTH_1: f64 = 1.0;
/// Length of the second link, in metres (only the picture uses it).
pub const LINK_LENGTH_2: f64 = 1.0;
/// Masses of the links, in kilograms.
pub const LINK_MASS_1: f64 = 1.0;
pub const LINK_MASS_2: f64 = 1.0;
/// Distance from each link's pivot to its centre of mass, in metres.
pub const LINK_COM_POS_1: f64 = 0.5;
pub const LINK_COM_POS_2: f64 = 0.5;
/// Moment of inertia of each link.
pub const LINK_MOI: f64 = 1.0;
/// Gravity, in m/s² (a literal inside Gymnasium's `_dsdt`, not an attribute).
pub const GRAVITY: f64 = 9.8;
/// Largest angular speed of the first joint: `4 * pi` rad/s.
pub const MAX_VEL_1: f64 = 4.0 * PI;
/// Largest angular speed of the second joint: `9 * pi` rad/s.
pub const MAX_VEL_2: f64 = 9.0 * PI;
/// Number of actions (`Discrete(3)`).
pub const N_ACTIONS: usize = 3;
/// The torque each action applies to the joint between the links, in N m.
pub const AVAIL_TORQUE: [f64; N_ACTIONS] = [-1.0, 0.0, 1.0];
/// Half-width of the uniform noise added to the torque (none by default).
pub const TORQUE_NOISE_MAX: f64 = 0.0;
/// Default bounds of the uniform draw of each state variable at reset.
pub const RESET_LOW: f64 = -0.1;
pub const RESET_HIGH: f64 = 0.1;
/// The episode ends when `-cos(theta1) - cos(theta1 + theta2)`, the height of the free
/// end in link lengths above the pivot, exceeds this.
pub const TARGET_HEIGHT: f64 = 1.0;
/// The reward of a step that does not reach the target, and of the one that does.
pub const STEP_REWARD: f64 = -1.0;
pub const GOAL_REWARD: f64 = 0.0;
/// Observation length: `cos θ1, sin θ1, cos θ2, sin θ2, θ1', θ2'`.
pub const OBS_DIM: usize = 6;

/// Which equation of motion gives the second joint's acceleration (`book_or_nips`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Dynamics {
    /// Sutton & Barto's book (and the Java implementation): Gymnasium's default.
    #[default]
    Book,
    /// The NeurIPS 1995 paper, which leaves out the `m2 l1 lc2 θ1'² sin θ2` term.
    Nips,
}

/// Everything Gymnasium lets a user change on an `AcrobotEnv` (its class attributes).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Params {
    pub dt: f64,
    pub link_length_1: f64,
    pub link_length_2: f64,
    pub link_mass_1: f64,
    pub link_mass_2: f64,
    pub link_com_pos_1: f64,
    pub link_com_pos_2: f64,
    pub link_moi: f64,
    pub max_vel_1: f64,
    pub max_vel_2: f64,
    pub avail_torque: [f64; N_ACTIONS],
    pub torque_noise_max: f64,
    pub dynamics: Dynamics,
    /// Side of the square picture, in pixels (`SCREEN_DIM`, `1..=MAX_SCREEN_DIM`).
    pub screen_dim: usize,
}

impl Default for Params {
    fn default() -> Self {
        Params {
            dt: DT,
            link_length_1: LINK_LENGTH_1,
            link_length_2: LINK_LENGTH_2,
            link_mass_1: LINK_MASS_1,
            link_mass_2: LINK_MASS_2,
            link_com_pos_1: LINK_COM_POS_1,
            link_com_pos_2: LINK_COM_POS_2,
            link_moi: LINK_MOI,
            max_vel_1: MAX_VEL_1,
            max_vel_2: MAX_VEL_2,
            avail_torque: AVAIL_TORQUE,
            torque_noise_max: TORQUE_NOISE_MAX,
            dynamics: Dynamics::Book,
            screen_dim: SCREEN_DIM,
        }
    }
}

/// `[theta1, theta2, dtheta1, dtheta2]` as Gymnasium holds them.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct State {
    /// The values, exactly (float32 values are held exactly as f64).
    pub values: [f64; 4],
    /// The dtype of Gymnasium's array: float32 straight after `reset`, float64 after a
    /// step, or float16 if assigned so; its `cos` and `sin` are NumPy's ones of that dtype.
    /// The step does not depend on it: `np.append` of the torque (a Python float, which
    /// `np.append` makes a float64 array) promotes any state to float64 first.
    pub ty: Ty,
}

impl State {
    /// The observation `[cos θ1, sin θ1, cos θ2, sin θ2, θ1', θ2']` as float32, computed as
    /// Gymnasium's `_get_ob` does in the state's own precision.
    #[inline]
    pub fn obs(&self) -> [f32; OBS_DIM] {
        let [t1, t2, v1, v2] = self.values;
        match self.ty {
            Ty::F32 => {
                let (t1, t2) = (t1 as f32, t2 as f32);
                [np_cos_f32(t1), np_sin_f32(t1), np_cos_f32(t2), np_sin_f32(t2), v1 as f32, v2 as f32]
            }
            Ty::F16 => {
                let trig = |x: f64, f: Trig| Num::new(x, Ty::F16).np_trig(f).value as f32;
                [
                    trig(t1, Trig::Cos),
                    trig(t1, Trig::Sin),
                    trig(t2, Trig::Cos),
                    trig(t2, Trig::Sin),
                    v1 as f32,
                    v2 as f32,
                ]
            }
            _ => [t1.cos() as f32, t1.sin() as f32, t2.cos() as f32, t2.sin() as f32, v1 as f32, v2 as f32],
        }
    }

    /// Whether the free end is above the target: `-cos(θ1) - cos(θ2 + θ1) > 1`.
    #[inline]
    pub fn is_terminal(&self) -> bool {
        let [t1, t2, _, _] = self.values;
        -t1.cos() - (t2 + t1).cos() > TARGET_HEIGHT
    }
}

/// The most additions or subtractions [`wrap`] makes: far more than any state the
/// dynamics reach from Gymnasium's starting states needs (about 10 s of Gymnasium's Python
/// loop, a tenth of a second here).
pub const WRAP_MAX_STEPS: u32 = 1 << 27;

/// Gymnasium's `wrap(x, m, M)`: adds or subtracts `M - m` until `m <= x <= M`.
///
/// Where Gymnasium's loop would never end (an infinite `x`, or one so large that
/// subtracting `M - m` leaves it unchanged) or would run for more than
/// [`WRAP_MAX_STEPS`] steps, this stops and returns `x` as it is then.
#[inline]
pub fn wrap(mut x: f64, m: f64, big_m: f64) -> f64 {
    let diff = big_m - m;
    let mut steps = 0;
    while x > big_m {
        let next = x - diff;
        if next == x || steps == WRAP_MAX_STEPS {
            return x;
        }
        x = next;
        steps += 1;
    }
    while x < m {
        let next = x + diff;
        if next == x || steps == WRAP_MAX_STEPS {
            return x;
        }
        x = next;
        steps += 1;
    }
    x
}

/// Gymnasium's `bound(x, m, M)`: Python's `min(max(x, m), M)`, NaN passing through.
#[inline(always)]
pub fn bound(x: f64, m: f64, big_m: f64) -> f64 {
    let low = if m > x { m } else { x };
    if big_m < low {
        big_m
    } else {
        low
    }
}

/// The acrobot under one set of [`Params`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Acrobot {
    pub params: Params,
}

impl Acrobot {
    pub fn new(params: Params) -> Self {
        Acrobot { params }
    }

    /// A new episode: each state variable `uniform(low, high)`, drawn in one
    /// `uniform(low, high, size=(4,))` and cast to float32. Refuses (drawing nothing) the
    /// ranges NumPy refuses; `low <= high` is the caller's check (Gymnasium's
    /// `maybe_parse_reset_bounds`).
    pub fn reset(&self, rng: &mut Generator, low: f64, high: f64) -> Result<State> {
        check_uniform(low, high)?;
        let mut values = [0.0; 4];
        rng.uniform_fill(low, high, &mut values);
        Ok(State { values: values.map(|v| f64::from(v as f32)), ty: Ty::F32 })
    }

    /// `_dsdt`: the time derivative of `[θ1, θ2, θ1', θ2', torque]`.
    #[inline(always)]
    pub fn dsdt(&self, y: &[f64; 5]) -> [f64; 5] {
        let p = &self.params;
        let (m1, m2) = (p.link_mass_1, p.link_mass_2);
        let l1 = p.link_length_1;
        let (lc1, lc2) = (p.link_com_pos_1, p.link_com_pos_2);
        let (i1, i2) = (p.link_moi, p.link_moi);
        let g = GRAVITY;
        let [theta1, theta2, dtheta1, dtheta2, a] = *y;
        let (cos2, sin2) = (theta2.cos(), theta2.sin());
        let d1 = m1 * py_square(lc1) + m2 * (py_square(l1) + py_square(lc2) + 2.0 * l1 * lc2 * cos2) + i1 + i2;
        let d2 = m2 * (py_square(lc2) + l1 * lc2 * cos2) + i2;
        let phi2 = m2 * lc2 * g * (theta1 + theta2 - FRAC_PI_2).cos();
        let phi1 = -m2 * l1 * lc2 * py_square(dtheta2) * sin2 - 2.0 * m2 * l1 * lc2 * dtheta2 * dtheta1 * sin2
            + (m1 * lc1 + m2 * l1) * g * (theta1 - FRAC_PI_2).cos()
            + phi2;
        let denominator = m2 * py_square(lc2) + i2 - py_square(d2) / d1;
        let ddtheta2 = match p.dynamics {
            Dynamics::Nips => (a + d2 / d1 * phi1 - phi2) / denominator,
            Dynamics::Book => (a + d2 / d1 * phi1 - m2 * l1 * lc2 * py_square(dtheta1) * sin2 - phi2) / denominator,
        };
        let ddtheta1 = -(d2 * ddtheta2 + phi1) / d1;
        [dtheta1, dtheta2, ddtheta1, ddtheta2, 0.0]
    }

    /// Gymnasium's `rk4(self._dsdt, y0, [0, dt])`: one classic Runge-Kutta step, with each
    /// array operation done element by element in NumPy's order.
    #[inline(always)]
    pub fn rk4(&self, y0: [f64; 5]) -> [f64; 5] {
        let dt = self.params.dt;
        let dt2 = dt / 2.0;
        let along = |k: &[f64; 5], h: f64| -> [f64; 5] { std::array::from_fn(|j| y0[j] + h * k[j]) };
        let k1 = self.dsdt(&y0);
        let k2 = self.dsdt(&along(&k1, dt2));
        let k3 = self.dsdt(&along(&k2, dt2));
        let k4 = self.dsdt(&along(&k3, dt));
        let sixth = dt / 6.0;
        std::array::from_fn(|j| y0[j] + sixth * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]))
    }

    /// The torque an action applies, before any noise. The caller guarantees
    /// `action < N_ACTIONS`.
    #[inline(always)]
    pub fn torque(&self, action: usize) -> f64 {
        self.params.avail_torque[action]
    }

    /// The pure step: torque (plus noise, if any, drawn from `rng`), one RK4 step, angles
    /// wrapped to `[-pi, pi]`, velocities bounded. The caller guarantees
    /// `action < N_ACTIONS`, and that the noise is finite (NumPy refuses an infinite range:
    /// the `torque_noise_max` parameter refuses it). Stepping after the episode ended goes
    /// on, as in Gymnasium.
    #[inline(always)]
    pub fn step(&self, state: &State, action: usize, rng: &mut Generator) -> Transition<State> {
        let p = &self.params;
        let mut torque = self.torque(action);
        if p.torque_noise_max > 0.0 {
            torque += rng.uniform(-p.torque_noise_max, p.torque_noise_max);
        }
        let [t1, t2, v1, v2] = state.values;
        let ns = self.rk4([t1, t2, v1, v2, torque]);
        let next = State {
            values: [
                wrap(ns[0], -PI, PI),
                wrap(ns[1], -PI, PI),
                bound(ns[2], -p.max_vel_1, p.max_vel_1),
                bound(ns[3], -p.max_vel_2, p.max_vel_2),
            ],
            ty: Ty::F64,
        };
        let terminated = next.is_terminal();
        Transition {
            state: next,
            reward: if terminated { GOAL_REWARD } else { STEP_REWARD },
            terminated,
            truncated: false,
        }
    }
}

/// Acrobot-v1 as an [`Env`]: its parameters are an [`Acrobot`], its reset options the
/// `(low, high)` of the uniform start (None: Gymnasium's defaults). Like Gymnasium's, it
/// takes the actions -3..-1 too, indexing `AVAIL_TORQUE` from the end.
pub struct AcrobotEnv;

impl Env for AcrobotEnv {
    type Params = Acrobot;
    type State = State;
    type Action = u8;
    type Obs = f32;
    type Info = ();
    type Options = Option<(f64, f64)>;
    const OBS_LEN: usize = OBS_DIM;

    fn check_options(_p: &Acrobot, o: &Option<(f64, f64)>) -> Result<()> {
        o.map_or(Ok(()), |(low, high)| check_uniform(low, high))
    }

    #[inline(always)]
    fn reset(p: &Acrobot, rng: &mut Generator, o: &Option<(f64, f64)>) -> Result<(State, ())> {
        let (low, high) = o.unwrap_or((RESET_LOW, RESET_HIGH));
        Ok((p.reset(rng, low, high)?, ()))
    }

    #[inline(always)]
    fn step(p: &Acrobot, state: &mut State, action: u8, rng: &mut Generator) -> (Outcome, ()) {
        let t = p.step(state, usize::from(action), rng);
        *state = t.state;
        (t.outcome(), ())
    }

    #[inline(always)]
    fn write_obs(_p: &Acrobot, state: &State, out: &mut [f32]) {
        out.copy_from_slice(&state.obs());
    }
}

/// A float parameter of [`Params`] by Gymnasium's attribute name.
macro_rules! acrobot_param {
    ($name:literal, $field:ident) => {
        float_field!(Acrobot, $name, params.$field)
    };
}

impl Described for AcrobotEnv {
    const NAME: &'static str = "Acrobot";
    const PARAMS: &'static [Field<Acrobot>] = &[
        acrobot_param!("dt", dt),
        acrobot_param!("LINK_LENGTH_1", link_length_1),
        acrobot_param!("LINK_LENGTH_2", link_length_2),
        acrobot_param!("LINK_MASS_1", link_mass_1),
        acrobot_param!("LINK_MASS_2", link_mass_2),
        acrobot_param!("LINK_COM_POS_1", link_com_pos_1),
        acrobot_param!("LINK_COM_POS_2", link_com_pos_2),
        acrobot_param!("LINK_MOI", link_moi),
        acrobot_param!("MAX_VEL_1", max_vel_1),
        acrobot_param!("MAX_VEL_2", max_vel_2),
        Field {
            name: "AVAIL_TORQUE",
            get: |p| Value::floats(&p.params.avail_torque),
            set: |p, v| {
                p.params.avail_torque = v.to_f64s::<N_ACTIONS>("AVAIL_TORQUE").map_err(|_| {
                    Error::Value(format!(
                        "AVAIL_TORQUE={v}: expected {N_ACTIONS} torques, one per action of Discrete({N_ACTIONS})"
                    ))
                })?;
                Ok(())
            },
        },
        // NumPy's uniform(-n, n) refuses an infinite n (Gymnasium's step raises then).
        Field {
            name: "torque_noise_max",
            get: |p| Value::Float(p.params.torque_noise_max),
            set: |p, v| {
                let n = v.to_param_f64("torque_noise_max")?;
                if n == f64::INFINITY {
                    return Err(Error::Value(format!(
                        "torque_noise_max={n}: each step would draw uniform(-{n}, {n}), which NumPy refuses \
                         (Gymnasium's step raises OverflowError); expected a finite number"
                    )));
                }
                p.params.torque_noise_max = n;
                Ok(())
            },
        },
        // As Gymnasium tests it: the paper's equations if `book_or_nips == "nips"`, else the book's.
        Field {
            name: "book_or_nips",
            get: |p| Value::Str(if p.params.dynamics == Dynamics::Nips { "nips" } else { "book" }.into()),
            set: |p, v| {
                let nips = matches!(v, Value::Str(s) if s == "nips");
                p.params.dynamics = if nips { Dynamics::Nips } else { Dynamics::Book };
                Ok(())
            },
        },
        crate::screen_dim_field!(Acrobot, "SCREEN_DIM", MAX_SCREEN_DIM, params.screen_dim),
    ];
    const STATE: &'static [Field<State>] = &[
        // An assigned state is float64 until `state_dtype` says otherwise.
        Field {
            name: "state",
            get: |s| Value::floats(&s.values),
            set: |s, v| {
                *s = State { values: v.to_f64s("state")?, ty: Ty::F64 };
                Ok(())
            },
        },
        // The dtype of Gymnasium's state array: float64, float32 or float16 (set after
        // `state`, whose values must then be of that dtype).
        Field {
            name: "state_dtype",
            get: |s| s.ty.dtype_value(),
            set: |s, v| {
                s.ty = Ty::state_dtype(v, &s.values)?;
                Ok(())
            },
        },
    ];
    const INFO: &'static [Field<()>] = &[];
    const ACTIONS: ActionSpace = ActionSpace::Discrete { n: N_ACTIONS, strict: false };
    const OBS: ObsSpace = ObsSpace::Box;
    const STEP_DRAWS: bool = true;
    const NEGATIVE_ACTIONS: bool = true;
    /// 2: the state's dtype is `state_dtype` (version 1's `float32` said only whether it
    /// was float32).
    const PICKLE_VERSION: i64 = 2;

    /// Only a positive torque noise draws.
    #[inline(always)]
    fn step_draws(p: &Acrobot) -> bool {
        p.params.torque_noise_max > 0.0
    }

    fn default_params() -> Acrobot {
        Acrobot::default()
    }

    #[inline(always)]
    fn action(raw: RawAction) -> Result<u8> {
        super::describe::discrete_u8(Self::NAME, raw)
    }

    fn options(v: &Value) -> Result<Option<(f64, f64)>> {
        bounds(v, "Acrobot's reset bounds (low, high)")
    }

    fn render(p: &Acrobot, s: &State) -> Canvas {
        let p = &p.params;
        frame(s.values[0], s.values[1], p.link_length_1, p.link_length_2, p.screen_dim)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_and_bound_follow_gymnasium() {
        assert_eq!(wrap(4.0, -PI, PI), 4.0 - 2.0 * PI);
        assert_eq!(wrap(-7.0, -PI, PI), -7.0 + 2.0 * PI);
        assert_eq!(wrap(-10.0, -PI, PI), -10.0 + 2.0 * PI + 2.0 * PI);
        assert_eq!(wrap(1.0, -PI, PI), 1.0);
        assert_eq!(wrap(f64::INFINITY, -PI, PI), f64::INFINITY);
        assert_eq!(wrap(1e300, -PI, PI), 1e300);
        assert!(wrap(1e12, -PI, PI) > PI); // gives up after WRAP_MAX_STEPS
        assert_eq!(bound(20.0, -MAX_VEL_1, MAX_VEL_1), MAX_VEL_1);
        assert_eq!(bound(-20.0, -MAX_VEL_1, MAX_VEL_1), -MAX_VEL_1);
        assert!(bound(f64::NAN, -1.0, 1.0).is_nan());
    }

    #[test]
    fn reset_state_is_float32_and_in_bounds() {
        let env = Acrobot::default();
        let mut rng = Generator::from_seed(0);
        for _ in 0..100 {
            let s = env.reset(&mut rng, RESET_LOW, RESET_HIGH).unwrap();
            assert_eq!(s.ty, Ty::F32);
            for v in s.values {
                assert_eq!(v, f64::from(v as f32));
                assert!((-0.1..=0.1).contains(&v));
            }
        }
        assert!(matches!(env.reset(&mut rng, f64::NEG_INFINITY, 0.0), Err(Error::Bounds { .. })));
        assert!(matches!(env.reset(&mut rng, 0.0, -0.0), Err(Error::Value(_))));
    }

    #[test]
    fn hanging_still_stays_still_and_swinging_terminates_eventually() {
        let env = Acrobot::default();
        let mut rng = Generator::from_seed(1);
        let rest = State { values: [0.0; 4], ty: Ty::F64 };
        let t = env.step(&rest, 1, &mut rng);
        // cos(-pi/2) is 6e-17, not 0: the links stay down to within 1e-16.
        assert!(t.state.values.iter().all(|v| v.abs() < 1e-15), "{:?}", t.state.values);
        assert_eq!(t.reward, STEP_REWARD);
        // Pushing the second joint the way it already turns pumps energy in and swings
        // the end above the line within a few hundred steps.
        let mut s = env.reset(&mut rng, RESET_LOW, RESET_HIGH).unwrap();
        let mut done = false;
        for _ in 0..2000 {
            let a = if s.values[3] >= 0.0 { 2 } else { 0 };
            let t = env.step(&s, a, &mut rng);
            s = t.state;
            assert!(s.values[0].abs() <= PI && s.values[2].abs() <= MAX_VEL_1 && s.values[3].abs() <= MAX_VEL_2);
            if t.terminated {
                assert_eq!(t.reward, GOAL_REWARD);
                done = true;
                break;
            }
        }
        assert!(done);
    }

    #[test]
    fn parameters_refuse_what_gymnasium_cannot_use() {
        let mut p = Acrobot::default();
        assert!(AcrobotEnv::set_param(&mut p, "torque_noise_max", &Value::Float(f64::INFINITY)).is_err());
        assert!(AcrobotEnv::set_param(&mut p, "AVAIL_TORQUE", &Value::floats(&[1.0, 2.0])).is_err());
        assert!(AcrobotEnv::set_param(&mut p, "SCREEN_DIM", &Value::Int(0)).is_err());
        assert_eq!(p, Acrobot::default(), "nothing refused was kept");
        AcrobotEnv::set_param(&mut p, "book_or_nips", &Value::Str("nips".into())).unwrap();
        assert_eq!(p.params.dynamics, Dynamics::Nips);
        assert!(!AcrobotEnv::step_draws(&p));
        AcrobotEnv::set_param(&mut p, "torque_noise_max", &Value::Float(0.5)).unwrap();
        assert!(AcrobotEnv::step_draws(&p));
    }

    #[test]
    fn nips_dynamics_differ_from_the_book() {
        let book = Acrobot::default();
        let nips = Acrobot::new(Params { dynamics: Dynamics::Nips, ..Params::default() });
        let y = [0.3, -0.2, 1.0, 2.0, 1.0];
        assert_eq!(book.dsdt(&y)[..2], nips.dsdt(&y)[..2]);
        assert_ne!(book.dsdt(&y)[3], nips.dsdt(&y)[3]);
    }
}
