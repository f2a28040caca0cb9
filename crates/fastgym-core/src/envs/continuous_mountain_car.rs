//! MountainCarContinuous-v0, as Gymnasium 1.4 computes it.
//!
//! The valley of [`super::mountain_car`], with a continuous force in `[-1, 1]` scaled by
//! [`POWER`], a cost of `0.1 * action²` per step and [`GOAL_REWARD`] at the flag.
//!
//! ## Precision
//! Gymnasium's step is plain Python over NumPy scalars, and under NumPy 2's promotion rules
//! (NEP 50) the precision of each operation depends on the types that meet in it:
//! - its state is a float64 array after `reset` but a float32 array after every `step`
//!   (`np.array([position, velocity], dtype=np.float32)`), so from the second step on
//!   `3 * position`, and the velocity and position updates, are float32 arithmetic;
//! - the force is `action[0]` in the action's own dtype when it lies in `[-1, 1]`, and a
//!   Python float (`-1.0` or `1.0`) when clipped: a float32 action keeps the velocity update
//!   in float32, a float64 (or integer) action promotes it to float64, a Python float is
//!   "weak" and takes the other operand's precision;
//! - a Python float meeting a float32 (in arithmetic and in comparisons, such as
//!   `velocity > 0.07`) is first rounded to float32.
//!
//! [`Num`] carries each value with the type Gymnasium's value would have, and its
//! operations follow those rules, so the step below reads as Gymnasium's does and gives the
//! same bits for every action dtype. `math.cos` and `math.pow` are the C library's, as
//! [`f64::cos`] and [`f64::powf`] are.
//!
//! Randomness: `reset` draws the position with one `np_random.uniform(low, high)`; `step`
//! draws nothing.

pub use super::mountain_car::{HILL_FREQUENCY, MAX_POSITION, MAX_SPEED, MIN_POSITION, RESET_HIGH, RESET_LOW};
use super::Transition;
use crate::rng::Generator;

/// The action is clipped to `[MIN_ACTION, MAX_ACTION]` before it pushes.
pub const MIN_ACTION: f64 = -1.0;
pub const MAX_ACTION: f64 = 1.0;
/// Where the flag is (0.45 here; 0.5 in the discrete MountainCar).
pub const GOAL_POSITION: f64 = 0.45;
/// What a unit of (clipped) action adds to the velocity per step.
pub const POWER: f64 = 0.0015;
/// Gravity's pull along the slope is `-GRAVITY * cos(HILL_FREQUENCY * position)`.
pub const GRAVITY: f64 = 0.0025;
/// The reward for reaching the flag, on top of the action's cost.
pub const GOAL_REWARD: f64 = 100.0;
/// Each step costs `ACTION_COST * action²`, with the action unclipped.
pub const ACTION_COST: f64 = 0.1;

/// The type a value has in Gymnasium's step, which decides the precision of what it meets.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Ty {
    /// A Python int: "weak", takes the other operand's type.
    PyInt,
    /// A Python float: weak, but makes a float of an integer.
    PyFloat,
    /// A NumPy integer scalar (an element of an integer array).
    Int,
    /// `np.float32`.
    F32,
    /// `np.float64`.
    #[default]
    F64,
}

impl Ty {
    /// The type NumPy 2 computes `a op b` (and compares `a` with `b`) in.
    pub fn promote(a: Ty, b: Ty) -> Ty {
        use Ty::*;
        match (a, b) {
            _ if a == b => a,
            (PyInt, PyFloat) | (PyFloat, PyInt) => PyFloat,
            // An integer scalar with a Python float: NumPy's default float.
            (PyFloat, Int) | (Int, PyFloat) => F64,
            // A Python number takes the NumPy scalar's type.
            (PyInt | PyFloat, strong) | (strong, PyInt | PyFloat) => strong,
            // Two different NumPy types (int64, float32, float64): float64.
            _ => F64,
        }
    }
}

/// A value as Gymnasium's step holds it: the number (exactly, as f64) and its type.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Num {
    pub value: f64,
    pub ty: Ty,
}

impl Num {
    pub const fn new(value: f64, ty: Ty) -> Num {
        Num { value, ty }
    }

    /// A Python float literal.
    pub const fn py(value: f64) -> Num {
        Num { value, ty: Ty::PyFloat }
    }

    /// The value rounded to the type: float32 values are rounded to float32.
    #[inline(always)]
    fn in_ty(value: f64, ty: Ty) -> f64 {
        if ty == Ty::F32 {
            value as f32 as f64
        } else {
            value
        }
    }

    #[inline(always)]
    fn binary(self, other: Num, f32_op: fn(f32, f32) -> f32, f64_op: fn(f64, f64) -> f64) -> Num {
        let ty = Ty::promote(self.ty, other.ty);
        let value = if ty == Ty::F32 {
            f64::from(f32_op(self.value as f32, other.value as f32))
        } else {
            f64_op(self.value, other.value)
        };
        Num { value, ty }
    }

    /// Both operands in the type they are compared in.
    #[inline(always)]
    fn pair(self, other: Num) -> (f64, f64) {
        let ty = Ty::promote(self.ty, other.ty);
        (Num::in_ty(self.value, ty), Num::in_ty(other.value, ty))
    }

    #[inline(always)]
    pub fn gt(self, other: Num) -> bool {
        let (a, b) = self.pair(other);
        a > b
    }

    #[inline(always)]
    pub fn lt(self, other: Num) -> bool {
        let (a, b) = self.pair(other);
        a < b
    }

    #[inline(always)]
    pub fn ge(self, other: Num) -> bool {
        let (a, b) = self.pair(other);
        a >= b
    }

    #[inline(always)]
    pub fn equals(self, other: Num) -> bool {
        let (a, b) = self.pair(other);
        a == b
    }
}

impl std::ops::Add for Num {
    type Output = Num;
    #[inline(always)]
    fn add(self, other: Num) -> Num {
        self.binary(other, |a, b| a + b, |a, b| a + b)
    }
}

impl std::ops::Sub for Num {
    type Output = Num;
    #[inline(always)]
    fn sub(self, other: Num) -> Num {
        self.binary(other, |a, b| a - b, |a, b| a - b)
    }
}

impl std::ops::Neg for Num {
    type Output = Num;
    /// Python's `-x`, which keeps the type.
    #[inline(always)]
    fn neg(self) -> Num {
        Num { value: -self.value, ty: self.ty }
    }
}

impl std::ops::Mul for Num {
    type Output = Num;
    #[inline(always)]
    fn mul(self, other: Num) -> Num {
        self.binary(other, |a, b| a * b, |a, b| a * b)
    }
}

/// `(position, velocity)` as Gymnasium holds them: float64 after `reset`, float32 after a
/// step (other types if a caller sets the state so).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct State {
    pub position: Num,
    pub velocity: Num,
}

impl State {
    /// The observation, cast to float32.
    #[inline(always)]
    pub fn obs(&self) -> [f32; 2] {
        [self.position.value as f32, self.velocity.value as f32]
    }
}

/// Why a step was refused: Gymnasium's `math.pow(action[0], 2)` raises `OverflowError`
/// when the square is beyond float64 (|action| above about 1.34e154).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CostOverflow(pub f64);

impl std::fmt::Display for CostOverflow {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "the action's cost 0.1 * action**2 overflows float64 for action {:e}", self.0)
    }
}

impl std::error::Error for CostOverflow {}

use super::libm::py_square;

/// The task and its physics. The physics are Gymnasium's attributes of the same names,
/// which a user may change (`env.unwrapped.power = 0.003`), each with the type it was given
/// (which decides the precision of the arithmetic it enters, as in Gymnasium); they start
/// as the Python floats above.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContinuousMountainCar {
    /// The episode ends at the flag only if the velocity is at least this, compared as
    /// Gymnasium compares it (a Python number is rounded to float32 when the velocity is).
    pub goal_velocity: Num,
    pub min_action: Num,
    pub max_action: Num,
    pub min_position: Num,
    pub max_position: Num,
    pub max_speed: Num,
    pub goal_position: Num,
    pub power: Num,
}

impl Default for ContinuousMountainCar {
    fn default() -> Self {
        ContinuousMountainCar::new(Num::new(0.0, Ty::PyInt))
    }
}

impl ContinuousMountainCar {
    pub fn new(goal_velocity: Num) -> Self {
        ContinuousMountainCar {
            goal_velocity,
            min_action: Num::py(MIN_ACTION),
            max_action: Num::py(MAX_ACTION),
            min_position: Num::py(MIN_POSITION),
            max_position: Num::py(MAX_POSITION),
            max_speed: Num::py(MAX_SPEED),
            goal_position: Num::py(GOAL_POSITION),
            power: Num::py(POWER),
        }
    }

    /// A new episode: position uniform in `[low, high)`, velocity 0, both float64. Refuses
    /// (drawing nothing) when `high - low` is not finite, as NumPy's `uniform` does.
    pub fn reset(&self, rng: &mut Generator, low: f64, high: f64) -> crate::Result<State> {
        if !(high - low).is_finite() {
            return Err(crate::Error::Bounds { low, high });
        }
        let position = rng.uniform(low, high);
        Ok(State { position: Num::new(position, Ty::F64), velocity: Num::new(0.0, Ty::F64) })
    }

    /// The cost the reward subtracts for `action` (`math.pow(action[0], 2) * 0.1`), refused
    /// where it overflows, as Python's `math.pow` raises.
    #[inline]
    pub fn action_cost(action: Num) -> Result<f64, CostOverflow> {
        let cost = py_square(action.value) * ACTION_COST;
        if cost.is_finite() {
            Ok(cost)
        } else {
            Err(CostOverflow(action.value))
        }
    }

    /// The pure step for `action` (Gymnasium's `action[0]`, with its type). The next state
    /// is float32, as Gymnasium stores it.
    #[inline]
    pub fn step(&self, state: &State, action: Num) -> Result<Transition<State>, CostOverflow> {
        let cost = Self::action_cost(action)?;
        let (min_action, max_action) = (self.min_action, self.max_action);
        // force = min(max(action[0], min_action), max_action): Python's max keeps its first
        // argument unless the second is greater.
        let mut force = action;
        if min_action.gt(force) {
            force = min_action;
        }
        if max_action.lt(force) {
            force = max_action;
        }
        let mut position = state.position;
        let mut velocity = state.velocity;
        let slope = Num::new(HILL_FREQUENCY, Ty::PyInt) * position;
        let pull = Num::py(GRAVITY) * Num::py(slope.value.cos());
        velocity = velocity + (force * self.power - pull);
        let (max_speed, min_speed) = (self.max_speed, -self.max_speed);
        if velocity.gt(max_speed) {
            velocity = max_speed;
        }
        if velocity.lt(min_speed) {
            velocity = min_speed;
        }
        position = position + velocity;
        let (max_position, min_position) = (self.max_position, self.min_position);
        if position.gt(max_position) {
            position = max_position;
        }
        if position.lt(min_position) {
            position = min_position;
        }
        let zero = Num::new(0.0, Ty::PyInt);
        if position.equals(min_position) && velocity.lt(zero) {
            velocity = zero;
        }
        let terminated = position.ge(self.goal_position) && velocity.ge(self.goal_velocity);
        // reward = 0; reward = 100.0 at the flag; reward -= math.pow(action[0], 2) * 0.1
        let reward = (if terminated { GOAL_REWARD } else { 0.0 }) - cost;
        let f32_num = |n: Num| Num::new(n.value as f32 as f64, Ty::F32);
        Ok(Transition {
            state: State { position: f32_num(position), velocity: f32_num(velocity) },
            reward,
            terminated,
            truncated: false,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn promotion_follows_nep_50() {
        use Ty::*;
        assert_eq!(Ty::promote(F32, PyFloat), F32);
        assert_eq!(Ty::promote(PyInt, F32), F32);
        assert_eq!(Ty::promote(F32, F64), F64);
        assert_eq!(Ty::promote(Int, PyFloat), F64);
        assert_eq!(Ty::promote(PyInt, PyFloat), PyFloat);
        assert_eq!(Ty::promote(Int, F32), F64);
        // np.float32(0.1) == 0.1 holds: the Python float is rounded to float32 first.
        assert!(Num::new(0.1f32 as f64, F32).equals(Num::py(0.1)));
        assert!(!Num::new(0.1f32 as f64, F64).equals(Num::py(0.1)));
    }

    #[test]
    fn float32_arithmetic_rounds_each_operation() {
        let a = Num::new(3.0, Ty::F32);
        let p = a * Num::py(0.1);
        assert_eq!(p.ty, Ty::F32);
        assert_eq!(p.value, f64::from(3.0f32 * 0.1f32));
    }

    #[test]
    fn state_is_float32_after_a_step() {
        let env = ContinuousMountainCar::default();
        let mut rng = Generator::from_seed(0);
        let s = env.reset(&mut rng, RESET_LOW, RESET_HIGH).unwrap();
        assert_eq!(s.position.ty, Ty::F64);
        let t = env.step(&s, Num::new(0.5, Ty::F64)).unwrap();
        assert_eq!(t.state.position.ty, Ty::F32);
        assert_eq!(t.state.position.value, t.state.position.value as f32 as f64);
    }

    #[test]
    fn clipped_action_pushes_at_most_power_but_costs_its_square() {
        let env = ContinuousMountainCar::default();
        let s = State { position: Num::new(-0.5, Ty::F64), velocity: Num::new(0.0, Ty::F64) };
        let big = env.step(&s, Num::new(10.0, Ty::F64)).unwrap();
        let one = env.step(&s, Num::new(1.0, Ty::F64)).unwrap();
        assert_eq!(big.state, one.state);
        assert!((big.reward - -10.0).abs() < 1e-12);
        assert_eq!(env.step(&s, Num::new(0.0, Ty::F64)).unwrap().reward, 0.0);
        assert!(env.step(&s, Num::new(1e200, Ty::F64)).is_err());
    }

    #[test]
    fn the_flag_pays_goal_reward() {
        let env = ContinuousMountainCar::default();
        let s = State { position: Num::new(0.44, Ty::F32), velocity: Num::new(0.05, Ty::F32) };
        let t = env.step(&s, Num::new(1.0, Ty::F32)).unwrap();
        assert!(t.terminated);
        assert!((t.reward - (GOAL_REWARD - ACTION_COST)).abs() < 1e-12);
    }

    #[test]
    fn the_left_wall_stops_the_car() {
        let env = ContinuousMountainCar::default();
        let s = State { position: Num::new(-1.19, Ty::F32), velocity: Num::new(-0.07, Ty::F32) };
        let t = env.step(&s, Num::new(-1.0, Ty::F32)).unwrap();
        assert_eq!(t.state.position.value, MIN_POSITION as f32 as f64);
        assert_eq!(t.state.velocity.value, 0.0);
    }
}
