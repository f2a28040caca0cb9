//! MountainCar-v0, as Gymnasium 1.4 computes it (Moore, 1990; Sutton & Barto, Example 10.1).
//!
//! A car in a sinusoidal valley, too weak to drive straight up the right hill, must rock
//! back and forth to reach the flag. Gymnasium does all of the arithmetic in float64 (NumPy
//! float64 scalars, Python floats and `math.cos`, which is the C library's `cos`, as
//! [`f64::cos`] is), in the order written below; the observation is the state cast to
//! float32.
//!
//! Randomness: `reset` draws the position with one `np_random.uniform(low, high)`; `step`
//! draws nothing.

use super::Transition;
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

/// The valley's height at `x`, as Gymnasium draws it: `sin(3x) * 0.45 + 0.55`.
#[inline]
pub fn height(x: f64) -> f64 {
    (HILL_FREQUENCY * x).sin() * 0.45 + 0.55
}

/// `(position, velocity)`, in float64.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct State {
    pub position: f64,
    pub velocity: f64,
}

impl State {
    /// The observation, cast to float32.
    #[inline(always)]
    pub fn obs(&self) -> [f32; 2] {
        [self.position as f32, self.velocity as f32]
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
    /// nothing) when `high - low` is not finite, as NumPy's `uniform` does.
    pub fn reset(&self, rng: &mut Generator, low: f64, high: f64) -> crate::Result<State> {
        if !(high - low).is_finite() {
            return Err(crate::Error::Bounds { low, high });
        }
        Ok(State { position: rng.uniform(low, high), velocity: 0.0 })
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
        let mut velocity = state.velocity;
        velocity += push * self.force + (HILL_FREQUENCY * state.position).cos() * (-self.gravity);
        velocity = clip(velocity, -self.max_speed, self.max_speed);
        let mut position = state.position + velocity;
        position = clip(position, self.min_position, self.max_position);
        if position == self.min_position && velocity < 0.0 {
            velocity = 0.0;
        }
        let terminated = position >= self.goal_position && velocity >= self.goal_velocity;
        Transition { state: State { position, velocity }, reward: STEP_REWARD, terminated, truncated: false }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_left_wall_stops_the_car() {
        let env = MountainCar::default();
        let t = env.step(&State { position: MIN_POSITION, velocity: -MAX_SPEED }, 0);
        assert_eq!(t.state, State { position: MIN_POSITION, velocity: 0.0 });
        assert!(!t.terminated);
        assert_eq!(t.reward, -1.0);
    }

    #[test]
    fn speed_is_clipped_and_the_flag_ends_the_episode() {
        let env = MountainCar::default();
        let t = env.step(&State { position: 0.45, velocity: 0.5 }, 2);
        assert_eq!(t.state.velocity, MAX_SPEED);
        assert!(t.terminated);
        let picky = MountainCar::new(0.08);
        assert!(!picky.step(&State { position: 0.45, velocity: 0.5 }, 2).terminated);
    }

    #[test]
    fn doing_nothing_at_the_bottom_stays_put() {
        // At the bottom of the valley (3x = -pi/2) gravity has no pull along the slope.
        let bottom = -std::f64::consts::FRAC_PI_6;
        let t = MountainCar::default().step(&State { position: bottom, velocity: 0.0 }, 1);
        assert!(t.state.velocity.abs() < 1e-15);
    }

    #[test]
    fn the_physics_follow_the_parameters() {
        let s = State { position: -0.5, velocity: 0.01 };
        let strong = MountainCar { force: 0.004, ..MountainCar::default() };
        let (weak, strong) = (MountainCar::default().step(&s, 2), strong.step(&s, 2));
        assert!((strong.state.velocity - weak.state.velocity - 0.003).abs() < 1e-15);
        let near = MountainCar { goal_position: -0.495, ..MountainCar::default() };
        assert!(near.step(&s, 2).terminated && !MountainCar::default().step(&s, 2).terminated);
        let walled = MountainCar { min_position: -0.4, ..MountainCar::default() };
        let t = walled.step(&State { position: -0.4, velocity: -0.01 }, 0);
        assert_eq!(t.state, State { position: -0.4, velocity: 0.0 });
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
    }
}
