//! MountainCar-v0, as Gymnasium 1.4 computes it (Moore, 1990; Sutton & Barto, Example 10.1).
//!
//! A car in a sinusoidal valley, too weak to drive straight up the right hill, must rock
//! back and forth to reach the flag. Gymnasium does all of the arithmetic in float64 (NumPy
//! float64 scalars, Python floats and `math.cos`, which is the C library's `cos`, as
//! [`f64::cos`] is), in the order written below; the observation is the state cast to
//! float32.
//!
//! A float32 or float16 state assigned by hand keeps its type, as Gymnasium's does, and
//! the step from it computes as NumPy 2 does (the one step, [`MountainCar::step_in`], with
//! [`Num`]s): the type of `(action - 1) * force` then matters, a Python int action being
//! weak (the velocity update stays float32) and a NumPy one strong (float64, and the state
//! float64 from then on). The action is that push, `action - 1` with its type ([`Num`]).
//!
//! Randomness: `reset` draws the position with one `np_random.uniform(low, high)`; `step`
//! draws nothing.

use super::describe::{bounds, check_uniform};
use super::num::{Num, Real, Ty};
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
/// The largest start position whose `3 * position` is finite: from further out Gymnasium's
/// step fails (`math.cos` of an infinite argument: `ValueError: math domain error`).
pub const MAX_START: f64 = f64::MAX / HILL_FREQUENCY;

/// The valley's height at `x`, as Gymnasium draws it: `sin(3x) * 0.45 + 0.55`.
#[inline]
pub fn height(x: f64) -> f64 {
    (HILL_FREQUENCY * x).sin() * 0.45 + 0.55
}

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

    /// The pure step for a Python int `action` in `0..3`.
    #[inline(always)]
    pub fn step(&self, state: &State, action: usize) -> Transition<State> {
        self.step_push(state, Num::new(action as f64 - 1.0, Ty::PyInt))
    }

    /// The step for a push of `push` units: Gymnasium's `action - 1`, with its type (a
    /// Python int's weak, a NumPy integer's strong; an unsigned NumPy zero's wrapped round,
    /// `np.uint8(0) - 1` pushing 255 units right). A float64 state (its velocity possibly
    /// the wall's int 0) computes with `f64`, any other with [`Num`]s.
    #[inline(always)]
    pub fn step_push(&self, state: &State, push: Num) -> Transition<State> {
        if state.is_float64() {
            self.step_in(state.position, state.velocity, push.value)
        } else {
            let position = Num::new(state.position, state.ty[0]);
            self.step_in(position, Num::new(state.velocity, state.ty[1]), push)
        }
    }

    /// Gymnasium's step, written once for every kind of number ([`Real`]), the attributes
    /// Python floats: `3 * position` is in the position's precision, `math.cos` of it a
    /// Python float; `np.clip` makes a NumPy scalar of a Python number; at the left wall
    /// the velocity becomes the Python int 0.
    #[inline(always)]
    pub fn step_in<T: Real>(&self, position: T, velocity: T, push: T) -> Transition<State> {
        let py = T::py;
        let slope = py((T::int(HILL_FREQUENCY) * position).value().cos());
        let velocity = velocity + (push * py(self.force) + slope * -py(self.gravity));
        let mut velocity = velocity.clip(-py(self.max_speed), py(self.max_speed));
        let position = (position + velocity).clip(py(self.min_position), py(self.max_position));
        let walled = position.equals(py(self.min_position)) && velocity.less(T::int(0.0));
        if walled {
            velocity = T::int(0.0);
        }
        let terminated = position.at_least(py(self.goal_position)) && velocity.at_least(py(self.goal_velocity));
        let (position, velocity) = (position.num(), velocity.num());
        let ty = [position.ty, if walled { Ty::PyInt } else { velocity.ty }];
        Transition {
            state: State { position: position.value, velocity: velocity.value, from_step: true, ty },
            reward: STEP_REWARD,
            terminated,
            truncated: false,
        }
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

/// A number of an assigned state with the type it keeps: a NumPy float's, a Python float
/// as float64 (what an array of it holds), a Python int only if integral (the wall's 0).
fn state_number(v: &Value) -> Result<Num> {
    let n = Num::from_value(v, "state")?;
    match n.ty {
        Ty::F64 | Ty::F32 | Ty::F16 => Ok(n),
        Ty::PyFloat => Ok(Num::new(n.value, Ty::F64)),
        Ty::PyInt if n.value.fract() == 0.0 => Ok(n),
        _ => Err(Error::Value(format!(
            "state: {v} is not a float64, float32 or float16 value, nor an integral Python int"
        ))),
    }
}

/// MountainCar-v0 as an [`Env`]: its parameters are a [`MountainCar`], its action the push
/// `action - 1` with its type, its reset options the `(low, high)` of the uniform start
/// position (None: Gymnasium's defaults).
pub struct MountainCarEnv;

impl Env for MountainCarEnv {
    type Params = MountainCar;
    type State = State;
    type Action = Num;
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
    fn step(p: &MountainCar, state: &mut State, push: Num, _rng: &mut Generator) -> (Outcome, ()) {
        let t = p.step_push(state, push);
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
        // `(position, velocity)`, each with its type: a NumPy float (float64, or float32 or
        // float16 as assigned by hand and kept by the steps), or the Python int 0 the left
        // wall sets the velocity to. An assigned state is held as an array, as after a reset.
        Field {
            name: "state",
            get: |s| {
                Value::List(vec![Num::new(s.position, s.ty[0]).to_value(), Num::new(s.velocity, s.ty[1]).to_value()])
            },
            set: |s, v| {
                let [position, velocity] = match v {
                    Value::List(items) if items.len() == 2 => [state_number(&items[0])?, state_number(&items[1])?],
                    _ => return Err(Error::Value(format!("state: expected (position, velocity), got {v}"))),
                };
                if position.value.abs() > MAX_START {
                    return Err(Error::Value(format!(
                        "state position {:e}: beyond ±{MAX_START:e} the step's cos(3 * position) is \
                         undefined (Gymnasium's step raises ValueError: math domain error)",
                        position.value
                    )));
                }
                let ty = [position.ty, velocity.ty];
                *s = State { position: position.value, velocity: velocity.value, from_step: false, ty };
                Ok(())
            },
        },
        // Set after `state` (which makes the state an assigned array).
        crate::bool_field!(State, "from_step", from_step),
    ];
    const INFO: &'static [Field<()>] = &[];
    const ACTIONS: ActionSpace = ActionSpace::Discrete { n: N_ACTIONS, strict: true };
    const OBS: ObsSpace = ObsSpace::Box;
    const STEP_DRAWS: bool = false;
    const ACTION_MINUS: Option<usize> = Some(1);
    const TYPED: bool = true;
    /// 2: the state's types are carried by its values (version 1 had `state_dtype` and
    /// `state_types` fields).
    const PICKLE_VERSION: i64 = 2;

    fn default_params() -> MountainCar {
        MountainCar::default()
    }

    /// The push `action - 1` in the action's type: a NumPy integer's strong ([`Ty::Int`]),
    /// a Python int's weak; a NumPy unsigned zero's wraps round to the type's largest value.
    #[inline(always)]
    fn action(raw: RawAction) -> Result<Num> {
        let RawAction::Discrete { value, unsigned_bytes, numpy } = raw else {
            return Err(Error::Action(format!("MountainCar's actions are Discrete(3), got {raw:?}")));
        };
        let push = match unsigned_bytes {
            Some(bytes) if value == 0 => 2f64.powi(8 * i32::from(bytes)) - 1.0,
            _ => value as f64 - 1.0,
        };
        Ok(Num::new(push, if numpy || unsigned_bytes.is_some() { Ty::Int } else { Ty::PyInt }))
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
        let push = |value, unsigned_bytes, numpy| {
            MountainCarEnv::action(RawAction::Discrete { value, unsigned_bytes, numpy }).unwrap()
        };
        for (bytes, wrapped) in [(1, 255.0), (2, 65535.0), (4, 4294967295.0), (8, u64::MAX as f64)] {
            assert_eq!(push(0, Some(bytes), true), Num::new(wrapped, Ty::Int));
        }
        for a in 0..3 {
            let unsigned = if a == 0 { None } else { Some(1) }; // an unsigned 1 or 2 does not wrap
            assert_eq!(push(a, unsigned, true), Num::new(a as f64 - 1.0, Ty::Int));
            assert_eq!(push(a, None, false), Num::new(a as f64 - 1.0, Ty::PyInt));
        }
        // A float32 state: a Python int's push keeps the velocity float32, a NumPy one's not.
        let env = MountainCar::default();
        let s =
            State { position: f64::from(-0.52f32), velocity: f64::from(0.0123f32), ty: [Ty::F32; 2], from_step: false };
        assert_eq!(env.step_push(&s, push(2, None, false)).state.ty, [Ty::F32; 2]);
        assert_eq!(env.step_push(&s, push(2, None, true)).state.ty, [Ty::F64; 2]);
    }
}
