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
//!   library's `cosf`/`sinf`): [`np_cos_f32`] and [`np_sin_f32`] compute them the same way;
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
use super::libm::py_square;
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
    /// Whether Gymnasium's array is float32 (straight after `reset`) rather than float64
    /// (after a step): its `cos` and `sin` are then NumPy's float32 ones.
    pub float32: bool,
}

impl State {
    /// The observation `[cos θ1, sin θ1, cos θ2, sin θ2, θ1', θ2']` as float32, computed as
    /// Gymnasium's `_get_ob` does in the state's own precision.
    #[inline]
    pub fn obs(&self) -> [f32; OBS_DIM] {
        let [t1, t2, v1, v2] = self.values;
        if self.float32 {
            let (t1, t2) = (t1 as f32, t2 as f32);
            [np_cos_f32(t1), np_sin_f32(t1), np_cos_f32(t2), np_sin_f32(t2), v1 as f32, v2 as f32]
        } else {
            [t1.cos() as f32, t1.sin() as f32, t2.cos() as f32, t2.sin() as f32, v1 as f32, v2 as f32]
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
        Ok(State { values: values.map(|v| f64::from(v as f32)), float32: true })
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
            float32: false,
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
                let n = v.to_f64("torque_noise_max")?;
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
        // An assigned state is float64 until `float32` says otherwise.
        Field {
            name: "state",
            get: |s| Value::floats(&s.values),
            set: |s, v| {
                *s = State { values: v.to_f64s("state")?, float32: false };
                Ok(())
            },
        },
        // Whether Gymnasium's state array is float32 (its values are then rounded to it).
        Field {
            name: "float32",
            get: |s| Value::Bool(s.float32),
            set: |s, v| {
                s.float32 = v.to_bool("float32")?;
                if s.float32 {
                    s.values = s.values.map(|x| f64::from(x as f32));
                }
                Ok(())
            },
        },
    ];
    const INFO: &'static [Field<()>] = &[];
    const ACTIONS: ActionSpace = ActionSpace::Discrete { n: N_ACTIONS, strict: false };
    const OBS: ObsSpace = ObsSpace::Box;
    const STEP_DRAWS: bool = true;
    const NEGATIVE_ACTIONS: bool = true;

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

// ---------------------------------------------------------------------------------------
// NumPy's float32 sine and cosine.
//
// On x86-64 with AVX2 and FMA (and on AVX-512), and on AArch64, NumPy 2 computes float32
// `np.sin`/`np.cos` with its own vectorised algorithm: Cody-Waite reduction of `x` by a
// multiple of pi/2 in three fused multiply-adds, then a minimax polynomial for sine or
// cosine on [-pi/4, pi/4] chosen (and negated) by the quadrant. Arguments beyond the range
// where the reduction is accurate go to the C library's `sinf`/`cosf`. The functions below
// do that arithmetic one element at a time, with `mul_add` as the fused multiply-add, and so
// give NumPy's bits. Without FMA NumPy calls `sinf`/`cosf` for everything, as these do too.

/// `2 / pi` rounded to float32 (`0x1.45f306p-1`).
const TWO_OVER_PI: f32 = f32::from_bits(0x3f22_f983);
/// `-pi/2` split in three float32 parts for the reduction (`-0x1.921fb0p+0`,
/// `-0x1.5110b4p-22`, `-0x1.846988p-48`).
const PIO2_HIGH: f32 = f32::from_bits(0xbfc9_0fd8);
const PIO2_MED: f32 = f32::from_bits(0xb4a8_885a);
const PIO2_LOW: f32 = f32::from_bits(0xa7c2_34c4);
/// Adding and subtracting `1.5 * 2^23` rounds a float32 to the nearest integer.
const RINT_MAGIC: f32 = 12_582_912.0;
/// Largest `|x|` the reduction serves: 71476.0625 for cosine, 117435.992 for sine (NumPy's
/// literals, kept as written).
#[allow(clippy::excessive_precision)]
const MAX_REDUCED_COS: f32 = 71_476.062_5;
#[allow(clippy::excessive_precision)]
const MAX_REDUCED_SIN: f32 = 117_435.992;
/// Cosine on [-pi/4, pi/4]: `1 + c2 x² + c4 x⁴ + c6 x⁶ + c8 x⁸` (`0x1.98e616p-16`,
/// `-0x1.6c06dcp-10`, `0x1.55553cp-5`, `-0x1p-1`, `0x1p+0`).
const COS_C8: f32 = f32::from_bits(0x37cc_730b);
const COS_C6: f32 = f32::from_bits(0xbab6_036e);
const COS_C4: f32 = f32::from_bits(0x3d2a_aa9e);
const COS_C2: f32 = -0.5;
const COS_C0: f32 = 1.0;
/// Sine on [-pi/4, pi/4]: `x + s3 x³ + s5 x⁵ + s7 x⁷ + s9 x⁹` (`0x1.7d3bbcp-19`,
/// `-0x1.a06bbap-13`, `0x1.11119ap-7`, `-0x1.555556p-3`).
const SIN_S9: f32 = f32::from_bits(0x363e_9dde);
const SIN_S7: f32 = f32::from_bits(0xb950_35dd);
const SIN_S5: f32 = f32::from_bits(0x3c08_88cd);
const SIN_S3: f32 = f32::from_bits(0xbe2a_aaab);

/// Whether NumPy's vectorised float32 sine/cosine runs on this machine (it needs fused
/// multiply-add: NumPy's AVX2/FMA3 or AVX-512 builds on x86-64, NEON on AArch64).
fn numpy_uses_simd_trig() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        crate::has_avx2_fma()
    }
    #[cfg(target_arch = "aarch64")]
    {
        true
    }
    #[cfg(not(any(target_arch = "x86_64", target_arch = "aarch64")))]
    {
        false
    }
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Trig {
    Sin,
    Cos,
}

#[inline]
fn np_trig_f32(x: f32, op: Trig) -> f32 {
    if x.is_nan() {
        return f32::NAN;
    }
    let max = if op == Trig::Cos { MAX_REDUCED_COS } else { MAX_REDUCED_SIN };
    if !numpy_uses_simd_trig() || x.abs() > max {
        return if op == Trig::Cos { x.cos() } else { x.sin() };
    }
    // NumPy's `x * (2/pi)` then `+ magic` is compiled into one fused multiply-add.
    let quadrant = x.mul_add(TWO_OVER_PI, RINT_MAGIC) - RINT_MAGIC;
    let mut r = quadrant.mul_add(PIO2_HIGH, x);
    r = quadrant.mul_add(PIO2_MED, r);
    r = quadrant.mul_add(PIO2_LOW, r);
    let r2 = r * r;
    let cos = COS_C8.mul_add(r2, COS_C6).mul_add(r2, COS_C4).mul_add(r2, COS_C2).mul_add(r2, COS_C0);
    let sin = SIN_S9.mul_add(r2, SIN_S7).mul_add(r2, SIN_S5).mul_add(r2, SIN_S3).mul_add(r2, 0.0).mul_add(r, r);
    let q = quadrant as i32 + i32::from(op == Trig::Cos);
    let v = if q & 1 == 0 { sin } else { cos };
    if q & 2 == 2 {
        0.0 - v
    } else {
        v
    }
}

/// `np.cos` on a float32 scalar or array, bit for bit (see the notes above).
#[inline]
pub fn np_cos_f32(x: f32) -> f32 {
    np_trig_f32(x, Trig::Cos)
}

/// `np.sin` on a float32 scalar or array, bit for bit.
#[inline]
pub fn np_sin_f32(x: f32) -> f32 {
    np_trig_f32(x, Trig::Sin)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `m * 2^e` for an integer mantissa, exactly.
    fn hex(m: u32, e: i32) -> f32 {
        (f64::from(m) * 2f64.powi(e)) as f32
    }

    #[test]
    fn numpy_trig_constants_are_the_hex_floats() {
        assert_eq!(TWO_OVER_PI, hex(0x145f306, -25));
        assert_eq!(PIO2_HIGH, -hex(0x1921fb0, -24));
        assert_eq!(PIO2_MED, -hex(0x15110b4, -46));
        assert_eq!(PIO2_LOW, -hex(0x1846988, -72));
        assert_eq!(COS_C8, hex(0x198e616, -40));
        assert_eq!(COS_C6, -hex(0x16c06dc, -34));
        assert_eq!(COS_C4, hex(0x155553c, -29));
        assert_eq!(SIN_S9, hex(0x17d3bbc, -43));
        assert_eq!(SIN_S7, -hex(0x1a06bba, -37));
        assert_eq!(SIN_S5, hex(0x111119a, -31));
        assert_eq!(SIN_S3, -hex(0x1555556, -27));
    }

    #[test]
    fn numpy_trig_is_close_to_the_true_values() {
        let mut x = -100.0f32;
        while x < 100.0 {
            let (c, s) = (f64::from(x).cos(), f64::from(x).sin());
            assert!((f64::from(np_cos_f32(x)) - c).abs() < 3e-7, "cos {x}");
            assert!((f64::from(np_sin_f32(x)) - s).abs() < 3e-7, "sin {x}");
            x += 0.0137;
        }
        assert_eq!(np_sin_f32(-0.0).to_bits(), (-0.0f32).to_bits());
        assert_eq!(np_cos_f32(0.0), 1.0);
        assert!(np_cos_f32(f32::NAN).is_nan() && np_sin_f32(f32::INFINITY).is_nan());
    }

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
            assert!(s.float32);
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
        let rest = State { values: [0.0; 4], float32: false };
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
