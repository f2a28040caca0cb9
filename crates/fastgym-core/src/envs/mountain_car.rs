//! MountainCar-v0, as Gymnasium 1.4 computes it (Moore, 1990; Sutton & Barto, Example 10.1).
//!
//! A car in a sinusoidal valley, too weak to drive straight up the right hill, must rock
//! back and forth to reach the flag. Gymnasium does all of the arithmetic in float64 (NumPy
//! float64 scalars, Python floats and `math.cos`, which is the C library's `cos`, as
//! [`f64::cos`] is), in the order written below; the observation is the state cast to
//! float32.
//!
//! A float32 or float16 state assigned by hand keeps its type, as Gymnasium's does, and
//! the step from it computes as NumPy 2 does ([`MountainCar::step_typed`]): the type of
//! `(action - 1) * force` then matters, a Python int action being weak (the velocity update
//! stays float32) and a NumPy one strong (float64, and the state float64 from then on).
//!
//! Randomness: `reset` draws the position with one `np_random.uniform(low, high)`; `step`
//! draws nothing.

use super::describe::{bounds, check_uniform};
use super::num::{Num, Ty};
use super::{ActionSpace, Described, Env, Field, ObsSpace, Outcome, RawAction, Transition, Value};
use crate::error::{Error, Result};
use crate::float_field;
use crate::render::mountain_car::mountain_car_frame;
use crate::render::Canvas;
use crate::rng::Generator;

/// The left wall of the valley (positions are clipped to it), m.
pub const MIN_POSITION: f64 = -1.2;
/// The right end of the track, m.
pub const MAX_POSITION: f64 = 0.6;
/// Speeds are clipped to `[-MAX_SPEED, MAX_SPEED]`.
pub const MAX_SPEED: f64 = 0.07;
/// Where the flag is: reaching it (fast enough) ends the episode.
pub const GOAL_POSITION: f64 = 0.5;
/// What one unit of push (action - 1) adds to the velocity per step.
pub const FORCE: f64 = 0.001;
/// Gravity's pull along the slope is `-GRAVITY * cos(HILL_FREQUENCY * position)`.
pub const GRAVITY: f64 = 0.0025;
/// The valley's height is `sin(HILL_FREQUENCY * x)`, its slope `cos(HILL_FREQUENCY * x)`.
pub const HILL_FREQUENCY: f64 = 3.0;
/// Default bounds of the uniform draw of the starting position; the velocity starts at 0.
pub const RESET_LOW: f64 = -0.6;
pub const RESET_HIGH: f64 = -0.4;
/// Every step costs this.
pub const STEP_REWARD: f64 = -1.0;
/// Action 0 accelerates left, 1 does nothing, 2 accelerates right.
pub const N_ACTIONS: usize = 3;
/// The action codes of [`MountainCarEnv`] beyond `0..=2`: a NumPy unsigned zero of 1, 2, 4
/// or 8 bytes, whose `action - 1` Gymnasium computes in the action's own type, so that it
/// wraps round to the type's largest value (a `np.uint8(0)` pushes 255 units right).
pub const UNSIGNED_ZERO: [u8; 4] = [3, 4, 5, 6];
/// The largest start position whose `3 * position` is finite: from further out Gymnasium's
/// step fails (`math.cos` of an infinite argument: `ValueError: math domain error`).
pub const MAX_START: f64 = f64::MAX / HILL_FREQUENCY;

/// The valley's height at `x`, as Gymnasium draws it: `sin(3x) * 0.45 + 0.55`.
#[inline]
pub fn height(x: f64) -> f64 {
    (HILL_FREQUENCY * x).sin() * 0.45 + 0.55
}

/// The flag of a [`MountainCarEnv`] action code that the action was a NumPy integer (not
/// a Python int), which decides the precision of a step from a float32 state.
pub const NUMPY_ACTION: u8 = 0x80;

/// `(position, velocity)`, whether it came from a step (Gymnasium then holds a tuple of
/// NumPy scalars, after a reset an array), and the type of each as Gymnasium holds it.
///
/// The types are float64 after a reset; at the left wall a step sets the velocity to the
/// Python int 0 ([`Ty::PyInt`]). A float32 or float16 array assigned by hand gives both its
/// dtype; the steps from it keep the types NumPy 2's arithmetic gives them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct State {
    pub position: f64,
    pub velocity: f64,
    pub from_step: bool,
    pub ty: [Ty; 2],
}

impl Default for State {
    fn default() -> Self {
        State { position: 0.0, velocity: 0.0, from_step: false, ty: [Ty::F64; 2] }
    }
}

impl State {
    /// The observation, cast to float32.
    #[inline(always)]
    pub fn obs(&self) -> [f32; 2] {
        [self.position as f32, self.velocity as f32]
    }

    /// Whether the step from here is float64 arithmetic throughout (a float64 position,
    /// and a float64 velocity or the wall's int 0, which the step turns into a float64).
    #[inline(always)]
    pub fn is_float64(&self) -> bool {
        self.ty[0] == Ty::F64 && matches!(self.ty[1], Ty::F64 | Ty::PyInt)
    }
}

/// `np.clip(v, lo, hi)` of a float64 scalar (NaN stays NaN).
#[inline(always)]
fn clip(v: f64, lo: f64, hi: f64) -> f64 {
    if v.is_nan() {
        v
    } else {
        v.max(lo).min(hi)
    }
}

/// The task and its physics. The physics are Gymnasium's attributes of the same names,
/// which a user may change (`env.unwrapped.force = 0.002`); they start at the constants above.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MountainCar {
    /// The episode ends at the flag only if the velocity is at least this (default 0).
    pub goal_velocity: f64,
    pub min_position: f64,
    pub max_position: f64,
    pub max_speed: f64,
    pub goal_position: f64,
    pub force: f64,
    pub gravity: f64,
}

impl Default for MountainCar {
    fn default() -> Self {
        MountainCar::new(0.0)
    }
}

impl MountainCar {
    pub fn new(goal_velocity: f64) -> Self {
        MountainCar {
            goal_velocity,
            min_position: MIN_POSITION,
            max_position: MAX_POSITION,
            max_speed: MAX_SPEED,
            goal_position: GOAL_POSITION,
            force: FORCE,
            gravity: GRAVITY,
        }
    }

    /// A new episode: position uniform in `[low, high)`, velocity 0. Refuses (drawing
    /// nothing) the ranges NumPy's `uniform` refuses, and bounds beyond [`MAX_START`], from
    /// which Gymnasium's first step may fail ([`check_start`]).
    pub fn reset(&self, rng: &mut Generator, low: f64, high: f64) -> Result<State> {
        check_uniform(low, high)?;
        check_start(low, high)?;
        Ok(State { position: rng.uniform(low, high), ..State::default() })
    }

    /// The pure step for `action` in `0..3`.
    #[inline(always)]
    pub fn step(&self, state: &State, action: usize) -> Transition<State> {
        self.step_push(state, action as f64 - 1.0)
    }

    /// The step for a push of `push` units (Gymnasium's `action - 1`). Gymnasium computes
    /// `action - 1` in the action's own type, so an unsigned NumPy zero wraps round (a
    /// `np.uint8(0)` pushes 255 units right); callers pass what that gives.
    #[inline(always)]
    pub fn step_push(&self, state: &State, push: f64) -> Transition<State> {
        if !state.is_float64() {
            return self.step_typed(state, Num::new(push, Ty::PyInt));
        }
        let mut velocity = state.velocity;
        velocity += push * self.force + (HILL_FREQUENCY * state.position).cos() * (-self.gravity);
        velocity = clip(velocity, -self.max_speed, self.max_speed);
        let mut position = state.position + velocity;
        position = clip(position, self.min_position, self.max_position);
        let mut ty = [Ty::F64; 2];
        if position == self.min_position && velocity < 0.0 {
            (velocity, ty[1]) = (0.0, Ty::PyInt);
        }
        let terminated = position >= self.goal_position && velocity >= self.goal_velocity;
        Transition {
            state: State { position, velocity, from_step: true, ty },
            reward: STEP_REWARD,
            terminated,
            truncated: false,
        }
    }

    /// [`MountainCar::step_push`] from a state that is not float64 (a float32 or float16
    /// array assigned by hand, or what the steps from one left), `push` being `action - 1`
    /// with the action's type: Gymnasium's step with each value a [`Num`] of its type, the
    /// attributes Python floats. `3 * position` is in the position's precision, `math.cos`
    /// of it a Python float; `np.clip` makes a NumPy scalar of a Python number.
    #[inline(never)]
    pub fn step_typed(&self, state: &State, push: Num) -> Transition<State> {
        let py = Num::py;
        let position = Num::new(state.position, state.ty[0]);
        let velocity = Num::new(state.velocity, state.ty[1]);
        let slope = py((Num::new(HILL_FREQUENCY, Ty::PyInt) * position).value.cos());
        let velocity = velocity + (push * py(self.force) + slope * -py(self.gravity));
        let mut velocity = velocity.clip(-py(self.max_speed), py(self.max_speed));
        let position = (position + velocity).clip(py(self.min_position), py(self.max_position));
        if position.equals(py(self.min_position)) && velocity.lt(Num::new(0.0, Ty::PyInt)) {
            velocity = Num::new(0.0, Ty::PyInt);
        }
        let terminated = position.ge(py(self.goal_position)) && velocity.ge(py(self.goal_velocity));
        Transition {
            state: State {
                position: position.value,
                velocity: velocity.value,
                from_step: true,
                ty: [position.ty, velocity.ty],
            },
            reward: STEP_REWARD,
            terminated,
            truncated: false,
        }
    }

    /// The step for one of [`MountainCarEnv`]'s action codes.
    #[inline(always)]
    pub fn step_code(&self, state: &State, action: u8) -> Transition<State> {
        let push = match action & !NUMPY_ACTION {
            3 => f64::from(u8::MAX),
            4 => f64::from(u16::MAX),
            5 => f64::from(u32::MAX),
            6 => u64::MAX as f64,
            a => f64::from(a) - 1.0,
        };
        if !state.is_float64() {
            // A NumPy integer's `action - 1` is a NumPy integer (strong), a Python int's weak.
            let numpy = action & NUMPY_ACTION != 0 || UNSIGNED_ZERO.contains(&action);
            return self.step_typed(state, Num::new(push, if numpy { Ty::Int } else { Ty::PyInt }));
        }
        self.step_push(state, push)
    }
}

/// Refuses start bounds beyond [`MAX_START`]: a position drawn there makes `3 * position`
/// infinite, whose cosine Gymnasium's step cannot take (`math.cos` raises `ValueError: math
/// domain error`) and fastgym's would give NaN.
pub fn check_start(low: f64, high: f64) -> Result<()> {
    if low.abs() > MAX_START || high.abs() > MAX_START {
        return Err(Error::Value(format!(
            "reset options low={low}, high={high}: a start position beyond ±{MAX_START:e} makes the step's \
             cos(3 * position) undefined (Gymnasium's step raises ValueError: math domain error); \
             expected bounds within ±{MAX_START:e}"
        )));
    }
    Ok(())
}

/// MountainCar-v0 as an [`Env`]: its parameters are a [`MountainCar`], its actions `0..=2`
/// or one of [`UNSIGNED_ZERO`], its reset options the `(low, high)` of the uniform start
/// position (None: Gymnasium's defaults).
pub struct MountainCarEnv;

impl Env for MountainCarEnv {
    type Params = MountainCar;
    type State = State;
    type Action = u8;
    type Obs = f32;
    type Info = ();
    type Options = Option<(f64, f64)>;
    const OBS_LEN: usize = 2;

    fn check_options(_p: &MountainCar, o: &Option<(f64, f64)>) -> Result<()> {
        match *o {
            Some((low, high)) => check_uniform(low, high).and_then(|()| check_start(low, high)),
            None => Ok(()),
        }
    }

    #[inline(always)]
    fn reset(p: &MountainCar, rng: &mut Generator, o: &Option<(f64, f64)>) -> Result<(State, ())> {
        let (low, high) = o.unwrap_or((RESET_LOW, RESET_HIGH));
        Ok((p.reset(rng, low, high)?, ()))
    }

    #[inline(always)]
    fn step(p: &MountainCar, state: &mut State, action: u8, _rng: &mut Generator) -> (Outcome, ()) {
        let t = p.step_code(state, action);
        *state = t.state;
        (t.outcome(), ())
    }

    #[inline(always)]
    fn write_obs(_p: &MountainCar, state: &State, out: &mut [f32]) {
        out.copy_from_slice(&state.obs());
    }
}

impl Described for MountainCarEnv {
    const NAME: &'static str = "MountainCar";
    const PARAMS: &'static [Field<MountainCar>] = &[
        float_field!(MountainCar, "goal_velocity", goal_velocity),
        float_field!(MountainCar, "min_position", min_position),
        float_field!(MountainCar, "max_position", max_position),
        float_field!(MountainCar, "max_speed", max_speed),
        float_field!(MountainCar, "goal_position", goal_position),
        float_field!(MountainCar, "force", force),
        float_field!(MountainCar, "gravity", gravity),
    ];
    const STATE: &'static [Field<State>] = &[
        // An assigned state is held as an array (float64 unless `state_dtype` says
        // otherwise), as after a reset.
        Field {
            name: "state",
            get: |s| Value::floats(&[s.position, s.velocity]),
            set: |s, v| {
                let [position, velocity] = v.to_f64s("state")?;
                if position.abs() > MAX_START {
                    return Err(Error::Value(format!(
                        "state position {position:e}: beyond ±{MAX_START:e} the step's cos(3 * position) is \
                         undefined (Gymnasium's step raises ValueError: math domain error)"
                    )));
                }
                *s = State { position, velocity, ..State::default() };
                Ok(())
            },
        },
        crate::bool_field!(State, "from_step", from_step),
        // The dtype of an assigned state array: float64, or float32/float16 (set after
        // `state`, whose values must then be of that dtype).
        Field {
            name: "state_dtype",
            get: |s| s.ty[0].dtype_value(),
            set: |s, v| {
                let ty = Ty::state_dtype(v, &[s.position, s.velocity])?;
                s.ty = [ty; 2];
                Ok(())
            },
        },
        // The type of each of `(position, velocity)`: a NumPy float's dtype name, or "int"
        // for the Python int 0 the left wall sets the velocity to (set last: it overrides
        // `state_dtype`).
        Field {
            name: "state_types",
            get: |s| {
                let name = |t: Ty| if t == Ty::PyInt { Value::Str("int".into()) } else { t.dtype_value() };
                Value::List(vec![name(s.ty[0]), name(s.ty[1])])
            },
            set: |s, v| {
                let ty = |t: &Value| match t {
                    Value::Str(n) if n == "int" => Ok(Ty::PyInt),
                    t => Ty::state_dtype(t, &[]),
                };
                match v {
                    Value::List(items) if items.len() == 2 => {
                        s.ty = [ty(&items[0])?, ty(&items[1])?];
                        Ok(())
                    }
                    _ => Err(Error::Value(format!("state_types: expected two type names, got {v}"))),
                }
            },
        },
    ];
    const INFO: &'static [Field<()>] = &[];
    const ACTIONS: ActionSpace = ActionSpace::Discrete { n: N_ACTIONS, strict: true };
    const OBS: ObsSpace = ObsSpace::Box;
    const STEP_DRAWS: bool = false;
    const ACTION_MINUS: Option<usize> = Some(1);

    fn default_params() -> MountainCar {
        MountainCar::default()
    }

    /// The action, or for a NumPy unsigned zero the code of its wrapped-round push; a
    /// NumPy integer's code has [`NUMPY_ACTION`] set.
    #[inline(always)]
    fn action(raw: RawAction) -> Result<u8> {
        let RawAction::Discrete { value, unsigned_bytes, numpy } = raw else {
            return Err(Error::Action(format!("MountainCar's actions are Discrete(3), got {raw:?}")));
        };
        Ok(match (value, unsigned_bytes) {
            (0, Some(1)) => UNSIGNED_ZERO[0],
            (0, Some(2)) => UNSIGNED_ZERO[1],
            (0, Some(4)) => UNSIGNED_ZERO[2],
            (0, Some(_)) => UNSIGNED_ZERO[3],
            (v, _) if numpy => v as u8 | NUMPY_ACTION,
            (v, _) => v as u8,
        })
    }

    fn options(v: &Value) -> Result<Option<(f64, f64)>> {
        bounds(v, "MountainCar's reset bounds (low, high)")
    }

    fn render(p: &MountainCar, s: &State) -> Canvas {
        mountain_car_frame(s.position, p.goal_position)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_left_wall_stops_the_car() {
        let env = MountainCar::default();
        let t = env.step(&State { position: MIN_POSITION, velocity: -MAX_SPEED, ..State::default() }, 0);
        assert_eq!(t.state, State { position: MIN_POSITION, velocity: 0.0, from_step: true, ty: [Ty::F64, Ty::PyInt] });
        assert!(!t.terminated);
        assert_eq!(t.reward, -1.0);
    }

    #[test]
    fn speed_is_clipped_and_the_flag_ends_the_episode() {
        let env = MountainCar::default();
        let t = env.step(&State { position: 0.45, velocity: 0.5, ..State::default() }, 2);
        assert_eq!(t.state.velocity, MAX_SPEED);
        assert!(t.terminated);
        let picky = MountainCar::new(0.08);
        assert!(!picky.step(&State { position: 0.45, velocity: 0.5, ..State::default() }, 2).terminated);
    }

    #[test]
    fn doing_nothing_at_the_bottom_stays_put() {
        // At the bottom of the valley (3x = -pi/2) gravity has no pull along the slope.
        let bottom = -std::f64::consts::FRAC_PI_6;
        let t = MountainCar::default().step(&State { position: bottom, velocity: 0.0, ..State::default() }, 1);
        assert!(t.state.velocity.abs() < 1e-15);
    }

    #[test]
    fn the_physics_follow_the_parameters() {
        let s = State { position: -0.5, velocity: 0.01, ..State::default() };
        let strong = MountainCar { force: 0.004, ..MountainCar::default() };
        let (weak, strong) = (MountainCar::default().step(&s, 2), strong.step(&s, 2));
        assert!((strong.state.velocity - weak.state.velocity - 0.003).abs() < 1e-15);
        let near = MountainCar { goal_position: -0.495, ..MountainCar::default() };
        assert!(near.step(&s, 2).terminated && !MountainCar::default().step(&s, 2).terminated);
        let walled = MountainCar { min_position: -0.4, ..MountainCar::default() };
        let t = walled.step(&State { position: -0.4, velocity: -0.01, ..State::default() }, 0);
        assert_eq!(t.state, State { position: -0.4, velocity: 0.0, from_step: true, ty: [Ty::F64, Ty::PyInt] });
    }

    #[test]
    fn reset_starts_at_rest_in_the_valley() {
        let env = MountainCar::default();
        let mut rng = Generator::from_seed(3);
        for _ in 0..100 {
            let s = env.reset(&mut rng, RESET_LOW, RESET_HIGH).unwrap();
            assert!((RESET_LOW..RESET_HIGH).contains(&s.position) && s.velocity == 0.0);
        }
        assert!(env.reset(&mut rng, 0.0, f64::INFINITY).is_err());
        let before = rng;
        assert!(matches!(env.reset(&mut rng, 0.0, -0.0), Err(Error::Value(_))));
        assert!(matches!(env.reset(&mut rng, -0.6, 1e308), Err(Error::Value(m)) if m.contains("math domain")));
        assert_eq!(rng, before, "a refused reset draws nothing");
        assert!(env.reset(&mut rng, -0.6, MAX_START).is_ok());
    }

    #[test]
    fn unsigned_zeros_wrap_round_and_other_actions_push_by_one() {
        let env = MountainCar::default();
        let s = State { position: -0.5, velocity: 0.0, ..State::default() };
        for (bytes, push) in [(1, 255.0), (2, 65535.0), (4, 4294967295.0), (8, u64::MAX as f64)] {
            let code =
                MountainCarEnv::action(RawAction::Discrete { value: 0, unsigned_bytes: Some(bytes), numpy: true })
                    .unwrap();
            assert_eq!(env.step_code(&s, code), env.step_push(&s, push));
        }
        for a in 0..3u8 {
            let unsigned = if a == 0 { None } else { Some(1) }; // an unsigned 1 or 2 does not wrap
            let code =
                MountainCarEnv::action(RawAction::Discrete { value: a.into(), unsigned_bytes: unsigned, numpy: false })
                    .unwrap();
            assert_eq!(code, a);
            assert_eq!(env.step_code(&s, a), env.step(&s, a.into()));
        }
    }
}
