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
pub use super::num::{Num, Ty};
use super::{ActionSpace, Described, Env, Field, ObsSpace, Outcome, RawAction, Transition, Value};
use crate::error::{Error, Result};
use crate::num_field;
use crate::render::mountain_car::{mountain_car_frame, mountain_car_frame_f32};
use crate::render::Canvas;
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
    pub fn reset(&self, rng: &mut Generator, low: f64, high: f64) -> Result<State> {
        if !(high - low).is_finite() {
            return Err(Error::Bounds { low, high });
        }
        let position = rng.uniform(low, high);
        Ok(State { position: Num::new(position, Ty::F64), velocity: Num::new(0.0, Ty::F64) })
    }

    /// The cost the reward subtracts for `action` (`math.pow(action[0], 2) * 0.1`), refused
    /// where it overflows, as Python's `math.pow` raises.
    #[inline]
    pub fn action_cost(action: Num) -> std::result::Result<f64, CostOverflow> {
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
    pub fn step(&self, state: &State, action: Num) -> std::result::Result<Transition<State>, CostOverflow> {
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

/// MountainCarContinuous as an [`Env`]: its parameters are a [`ContinuousMountainCar`] (each
/// physical constant with the type it was given), its action Gymnasium's `action[0]` with
/// its type, its reset options the `(low, high)` of the uniform start (None: the defaults).
pub struct ContinuousMountainCarEnv;

impl Env for ContinuousMountainCarEnv {
    type Params = ContinuousMountainCar;
    type State = State;
    type Action = Num;
    type Obs = f32;
    type Info = ();
    type Options = Option<(f64, f64)>;
    const OBS_LEN: usize = 2;

    fn check_options(_p: &ContinuousMountainCar, o: &Option<(f64, f64)>) -> Result<()> {
        match *o {
            Some((low, high)) if !(high - low).is_finite() => Err(Error::Bounds { low, high }),
            _ => Ok(()),
        }
    }

    fn reset(p: &ContinuousMountainCar, rng: &mut Generator, o: &Option<(f64, f64)>) -> Result<(State, ())> {
        let (low, high) = o.unwrap_or((RESET_LOW, RESET_HIGH));
        Ok((p.reset(rng, low, high)?, ()))
    }

    /// The action was checked by [`Described::action`] (a cost that overflows is refused
    /// there), so the step cannot fail; if it did, the state would be left as it was.
    #[inline(always)]
    fn step(p: &ContinuousMountainCar, state: &mut State, action: Num, _rng: &mut Generator) -> (Outcome, ()) {
        match p.step(state, action) {
            Ok(t) => {
                *state = t.state;
                (t.outcome(), ())
            }
            Err(_) => (Outcome { reward: f64::NAN, terminated: false, truncated: false }, ()),
        }
    }

    #[inline(always)]
    fn write_obs(_p: &ContinuousMountainCar, state: &State, out: &mut [f32]) {
        out.copy_from_slice(&state.obs());
    }
}

impl Described for ContinuousMountainCarEnv {
    const NAME: &'static str = "MountainCarContinuous";
    const PARAMS: &'static [Field<ContinuousMountainCar>] = &[
        num_field!(ContinuousMountainCar, "goal_velocity", goal_velocity),
        num_field!(ContinuousMountainCar, "min_action", min_action),
        num_field!(ContinuousMountainCar, "max_action", max_action),
        num_field!(ContinuousMountainCar, "min_position", min_position),
        num_field!(ContinuousMountainCar, "max_position", max_position),
        num_field!(ContinuousMountainCar, "max_speed", max_speed),
        num_field!(ContinuousMountainCar, "goal_position", goal_position),
        num_field!(ContinuousMountainCar, "power", power),
    ];
    /// `(position, velocity)`, each with its type.
    const STATE: &'static [Field<State>] = &[Field {
        name: "state",
        get: |s| Value::List(vec![s.position.to_value(), s.velocity.to_value()]),
        set: |s, v| match v {
            Value::List(items) if items.len() == 2 => {
                s.position = Num::from_value(&items[0], "state")?;
                s.velocity = Num::from_value(&items[1], "state")?;
                Ok(())
            }
            _ => Err(Error::Value(format!("state: expected (position, velocity), got {v}"))),
        },
    }];
    const INFO: &'static [Field<()>] = &[];
    const ACTIONS: ActionSpace = ActionSpace::Box;
    const OBS: ObsSpace = ObsSpace::Box;
    const STEP_DRAWS: bool = false;
    const TYPED: bool = true;

    fn default_params() -> ContinuousMountainCar {
        ContinuousMountainCar::default()
    }

    /// Refuses an action whose cost overflows, as Gymnasium's `math.pow` raises.
    #[inline(always)]
    fn action(raw: RawAction) -> Result<Num> {
        match raw {
            RawAction::Box { value } => match ContinuousMountainCar::action_cost(value) {
                Ok(_) => Ok(value),
                Err(e) => Err(Error::Action(format!("invalid action {:?}: {e}", value.value))),
            },
            other => {
                Err(Error::Action(format!("MountainCarContinuous's actions are a Box of shape (1,), got {other:?}")))
            }
        }
    }

    fn options(v: &Value) -> Result<Option<(f64, f64)>> {
        match v {
            Value::None => Ok(None),
            v => {
                let [low, high] = v.to_f64s("MountainCarContinuous's reset bounds (low, high)")?;
                Ok(Some((low, high)))
            }
        }
    }

    /// Gymnasium computes the car's place in the state's precision.
    fn render(p: &ContinuousMountainCar, s: &State) -> Canvas {
        match s.position.ty {
            Ty::F32 => mountain_car_frame_f32(s.position.value as f32, p.goal_position.value),
            _ => mountain_car_frame(s.position.value, p.goal_position.value),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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

    #[test]
    fn a_sub_env_of_a_batch_is_the_single_env() {
        use crate::vector::{AutoresetMode, Batch};
        let env = ContinuousMountainCar::default();
        let mut b = Batch::<ContinuousMountainCarEnv>::seeded(env, 2, AutoresetMode::NextStep, Some(999));
        let mut rng = Generator::from_seed(1);
        let mut s = env.reset(&mut rng, RESET_LOW, RESET_HIGH).unwrap();
        for k in 0..200 {
            let ty = [Ty::F32, Ty::F64, Ty::Int][k % 3];
            let v = if ty == Ty::Int { 1.0 } else { ((k as f64 * 0.1).cos() * 1.5) as f32 as f64 };
            let a = Num::new(v, ty);
            b.step(&[a, a]).unwrap();
            let t = env.step(&s, a).unwrap();
            s = t.state;
            assert_eq!(b.states[1], s);
            assert_eq!(b.rewards[1].to_bits(), t.reward.to_bits());
        }
    }

    #[test]
    fn an_action_whose_cost_overflows_is_refused() {
        let e = ContinuousMountainCarEnv::action(RawAction::Box { value: Num::new(1e200, Ty::F64) }).unwrap_err();
        assert!(e.to_string().contains("overflows"), "{e}");
        assert!(ContinuousMountainCarEnv::action(RawAction::Box { value: Num::new(0.5, Ty::F32) }).is_ok());
    }
}
