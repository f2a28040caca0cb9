//! LunarLander-v3 (and LunarLanderContinuous-v3), as Gymnasium 1.4 computes it with
//! pybox2d 2.3.10.
//!
//! Gymnasium's env is Python around a Box2D world: the terrain, the lander and its legs are
//! Box2D bodies, the engines are impulses, and each step is one `world.Step(1/50, 180, 60)`.
//! The world here is [`crate::box2d`], Box2D 2.3.0's float32 physics ported operation for
//! operation; the Python around it is reproduced in float64, as Python computes it, with
//! every value rounded to float32 where pybox2d hands it to Box2D.
//!
//! Randomness, in Gymnasium's order: `reset` draws the 12 terrain heights
//! (`uniform(0, H/2, size=12)`), the initial force (two `uniform(-1000, 1000)`), then, with
//! wind, `wind_idx` and `torque_idx` (`integers(-9999, 9999)` each); every step (the one
//! `reset` ends with included) draws the engines' two `uniform(-1, 1)` dispersions.
//!
//! Particles: Gymnasium adds a decorative Box2D body per engine firing only when a render
//! mode is set (a circle that falls and bounces on the terrain), ages them in `render()`
//! (`ttl -= 0.15`) and destroys the dead ones. Here the param
//! [`LunarLander::make_particles`] (which the Python env sets from its render mode) makes
//! them, and they live in the [`State`] (an empty list, and no storage, without it). A
//! particle's mask is the ground's only (not the lander's, nor another particle's), so in
//! Gymnasium's one world each particle is an island of its own with the static terrain: its
//! contacts with the terrain are made in the order of the terrain's proxies, whatever ids
//! the broad phase gives the particle, and a time-of-impact event of one body moves no other
//! dynamic body. So each particle here runs in a world of its own (a copy of the terrain and
//! the particle), step for step with the lander's world, which is the same with or without
//! particles: the lander's trajectory, its contacts and the generator are the same with or
//! without a render mode, as they are in Gymnasium (tests/envs/test_lunar_lander.py shows
//! both, and frames equal to Gymnasium's with its particles).

use super::{ActionSpace, Described, Env, Field, ObsSpace, Outcome, RawAction, Value};
use crate::box2d::collision::{Polygon, Shape};
use crate::box2d::math::{v2, Vec2};
use crate::box2d::world::{BodyType, FixtureDef, Full, RevoluteDef, World, World as World_};
use crate::error::{Error, Result};
use crate::render::Canvas;
use crate::rng::Generator;

pub const FPS: f64 = 50.0;
/// Pixels per metre.
pub const SCALE: f64 = 30.0;
pub const MAIN_ENGINE_POWER: f64 = 13.0;
pub const SIDE_ENGINE_POWER: f64 = 0.6;
/// The initial force on the lander is uniform in `[-INITIAL_RANDOM, INITIAL_RANDOM]²`.
pub const INITIAL_RANDOM: f64 = 1000.0;
/// The lander's hull, in pixels.
pub const LANDER_POLY: [(f64, f64); 6] =
    [(-14.0, 17.0), (-17.0, 0.0), (-17.0, -10.0), (17.0, -10.0), (17.0, 0.0), (14.0, 17.0)];
pub const LEG_AWAY: f64 = 20.0;
pub const LEG_DOWN: f64 = 18.0;
pub const LEG_W: f64 = 2.0;
pub const LEG_H: f64 = 8.0;
pub const LEG_SPRING_TORQUE: f64 = 40.0;
pub const SIDE_ENGINE_HEIGHT: f64 = 14.0;
pub const SIDE_ENGINE_AWAY: f64 = 12.0;
pub const MAIN_ENGINE_Y_LOCATION: f64 = 4.0;
pub const VIEWPORT_W: f64 = 600.0;
pub const VIEWPORT_H: f64 = 400.0;
/// Terrain chunks.
pub const CHUNKS: usize = 11;

/// Gymnasium's keywords.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LunarLander {
    pub continuous: bool,
    pub gravity: f64,
    pub enable_wind: bool,
    pub wind_power: f64,
    pub turbulence_power: f64,
    /// Whether each engine firing makes a particle (Gymnasium makes them only when a render
    /// mode is set; the Python env sets this from its `render_mode`).
    pub make_particles: bool,
}

impl Default for LunarLander {
    fn default() -> Self {
        LunarLander {
            continuous: false,
            gravity: -10.0,
            enable_wind: false,
            wind_power: 15.0,
            turbulence_power: 1.5,
            make_particles: false,
        }
    }
}

impl LunarLander {
    /// Gymnasium's checks of its keywords (the warnings on the powers are the Python side's),
    /// and finite powers: Gymnasium takes an infinite or NaN one (an infinite one with its
    /// warning) and steps to NaN observations and rewards.
    pub fn check(&self) -> Result<()> {
        if !(-12.0 < self.gravity && self.gravity < 0.0) {
            return Err(Error::Value(format!("gravity (current value: {}) must be between -12 and 0", self.gravity)));
        }
        for (name, power) in [("wind_power", self.wind_power), ("turbulence_power", self.turbulence_power)] {
            if !power.is_finite() {
                return Err(Error::Value(format!(
                    "{name} (current value: {power}) must be finite: an infinite or NaN one makes the lander's state NaN"
                )));
            }
        }
        Ok(())
    }
}

/// An episode: the Box2D world, the Python attributes around it and the particles (none,
/// and no storage for them, unless the params make them).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct State {
    pub world: World,
    pub lander: u8,
    pub legs: [u8; 2],
    pub ground_contact: [bool; 2],
    pub game_over: bool,
    /// `prev_shaping` (None before the first step of `reset`).
    pub prev_shaping: Option<f64>,
    pub wind_idx: i64,
    pub torque_idx: i64,
    pub helipad_x1: f64,
    pub helipad_x2: f64,
    pub helipad_y: f64,
    /// The terrain's smoothed heights (`smooth_y`), for the picture.
    pub smooth_y: [f64; CHUNKS],
    pub obs: [f32; 8],
    /// Gymnasium's `particles`.
    pub particles: Particles,
}

crate::box2d::snapshot::words_struct! {
    State {
        world, lander, legs, ground_contact, game_over, prev_shaping, wind_idx, torque_idx, helipad_x1,
        helipad_x2, helipad_y, smooth_y, obs, particles,
    } where State::ids_fit
}

impl State {
    /// Whether the lander's and legs' body ids point into the world's storage.
    fn ids_fit(&self) -> bool {
        [self.lander, self.legs[0], self.legs[1]].iter().all(|&b| usize::from(b) < crate::box2d::world::MAX_BODIES)
    }

    /// The whole state as a hex string of words (what the state field `snapshot` holds).
    fn snapshot(&self) -> String {
        crate::box2d::snapshot::to_snapshot(self)
    }
}

fn game_over_value(s: &State) -> Value {
    Value::Bool(s.game_over)
}

fn obs_value(s: &State) -> Value {
    Value::floats(&s.obs.map(f64::from))
}

/// The lander's and legs' `(x, y, angle, vx, vy, angular velocity, awake)`, as pybox2d's
/// `position`, `angle`, `linearVelocity`, `angularVelocity`, `awake`.
fn bodies_value(s: &State) -> Value {
    let body = |b: u8| {
        let b = &s.world.bodies[usize::from(b)];
        let mut v: Vec<Value> =
            [b.xf.p.x, b.xf.p.y, b.sweep.a, b.linear_velocity.x, b.linear_velocity.y, b.angular_velocity]
                .iter()
                .map(|&x| Value::Float(f64::from(x)))
                .collect();
        v.push(Value::Bool(b.awake));
        Value::List(v)
    };
    Value::List([s.lander, s.legs[0], s.legs[1]].map(body).to_vec())
}

/// A state field's getter.
type Getter = fn(&State) -> Value;

/// The state fields that are views of the state, by name.
const VIEWS: [(&str, Getter); 5] = [
    ("game_over", game_over_value),
    ("state", obs_value),
    ("bodies", bodies_value),
    ("particles", particles_value),
    ("particles_dropped", dropped_value),
];

/// The setter of view `K` ([`crate::box2d::snapshot::keep_view`]).
fn set_view<const K: usize>(s: &mut State, v: &Value) -> Result<()> {
    let (name, get) = VIEWS[K];
    crate::box2d::snapshot::keep_view(s, v, name, get)
}

/// Takes a snapshot, or one of an earlier plain core's, which ended before the particles
/// (it had none: read as none, none dropped).
fn set_snapshot(s: &mut State, v: &Value) -> Result<()> {
    use crate::box2d::snapshot::{from_hex, from_snapshot, from_words};
    let without_particles = |hex: &str| {
        let mut words = from_hex(hex)?;
        words.extend([0, 0]);
        from_words::<State>(&words)
    };
    *s = match (from_snapshot(v, "LunarLander"), v) {
        (Ok(state), _) => state,
        (Err(e), Value::Str(hex)) => without_particles(hex).ok_or(e)?,
        (Err(e), _) => return Err(e),
    };
    Ok(())
}

/// The action: Discrete's 0..3, or the continuous pair clipped to `[-1, 1]` in float64.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Action {
    /// The action and, for a NumPy unsigned integer, its byte size: Gymnasium's
    /// `direction = action - 2` then wraps round for action 1, and `direction * 12` with it.
    Discrete(u8, Option<u8>),
    Continuous([f64; 2]),
}

/// What a step reports besides the observation: nothing in Gymnasium's info, but whether the
/// reward is Gymnasium's int (`-100` or `+100` at the end) rather than a NumPy float64.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Info {
    pub int_reward: bool,
}

const W: f64 = VIEWPORT_W / SCALE;
const H: f64 = VIEWPORT_H / SCALE;

fn vec(x: f64, y: f64) -> Vec2 {
    v2(x as f32, y as f32)
}

/// The terrain's x coordinates (`chunk_x`).
pub fn chunk_x() -> [f64; CHUNKS] {
    std::array::from_fn(|i| W / (CHUNKS - 1) as f64 * i as f64)
}

/// Gymnasium's `moon`: the static body with the bottom edge and the terrain's edges, in
/// their order (the first body of a world, so its proxies are the same in any world).
fn create_moon<const NB: usize, const NF: usize, const NC: usize, const NJ: usize, const NP: usize>(
    world: &mut World_<NB, NF, NC, NJ, NP>,
    smooth_y: &[f64; CHUNKS],
) -> std::result::Result<u8, Full> {
    let chunk_x = chunk_x();
    let moon = world.create_body(BodyType::Static, Vec2::ZERO, 0.0)?;
    world.create_fixture(moon, FixtureDef::new(Shape::Edge { v1: Vec2::ZERO, v2: vec(W, 0.0) }))?;
    for i in 0..CHUNKS - 1 {
        let edge = Shape::Edge { v1: vec(chunk_x[i], smooth_y[i]), v2: vec(chunk_x[i + 1], smooth_y[i + 1]) };
        world.create_fixture(moon, FixtureDef { friction: 0.1, ..FixtureDef::new(edge) })?;
    }
    Ok(moon)
}

/// `world.Step(1/FPS, 6*30, 2*30)`'s arguments.
const WORLD_STEP: (f32, u32, u32) = ((1.0 / FPS) as f32, 6 * 30, 2 * 30);

/// What a step's engines did: their powers, and the firings that make particles.
#[derive(Clone, Copy, Default)]
struct Fired {
    m_power: f64,
    s_power: f64,
    firings: [Option<Firing>; 2],
    count: usize,
}

/// An engine's firing, as Gymnasium's `_create_particle` gets it: the particle's density
/// (`mass`), where it starts (the impulse's point), its `ttl` (the engine's power) and the
/// impulse it gets (the opposite of the lander's).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Firing {
    pub mass: f64,
    pub pos: (f64, f64),
    pub ttl: f64,
    pub impulse: (f64, f64),
}

/// An engine's firing: `fire` gets the particle's (Gymnasium's `p.ApplyLinearImpulse`), and
/// the lander gets the opposite impulse at the same point (`-ox * POWER * power` is the
/// negation of `ox * POWER * power`, bit for bit).
#[inline(always)]
fn fire_engine<F: FnMut(Firing)>(world: &mut World, lander: u8, f: Firing, fire: &mut F) {
    fire(f);
    world.apply_linear_impulse(lander, vec(-f.impulse.0, -f.impulse.1), vec(f.pos.0, f.pos.1));
}

impl LunarLander {
    /// Gymnasium's reset up to (not including) its closing step.
    fn build(&self, rng: &mut Generator) -> State {
        let mut world = World::new(v2(0.0, self.gravity as f32));
        let mut height = [0.0f64; CHUNKS + 1];
        rng.uniform_fill(0.0, H / 2.0, &mut height);
        let chunk_x = chunk_x();
        let helipad_x1 = chunk_x[CHUNKS / 2 - 1];
        let helipad_x2 = chunk_x[CHUNKS / 2 + 1];
        let helipad_y = H / 4.0;
        for h in &mut height[CHUNKS / 2 - 2..=CHUNKS / 2 + 2] {
            *h = helipad_y;
        }
        let smooth_y: [f64; CHUNKS] = std::array::from_fn(|i| {
            let prev = if i == 0 { height[CHUNKS] } else { height[i - 1] };
            0.33 * (prev + height[i] + height[i + 1])
        });
        let expect = "the LunarLander world fits its storage";
        create_moon(&mut world, &smooth_y).expect(expect);
        let initial_y = VIEWPORT_H / SCALE;
        let initial_x = VIEWPORT_W / SCALE / 2.0;
        let lander = world.create_body(BodyType::Dynamic, vec(initial_x, initial_y), 0.0).expect(expect);
        let hull: Vec<Vec2> = LANDER_POLY.iter().map(|&(x, y)| vec(x / SCALE, y / SCALE)).collect();
        let lander_fixture = FixtureDef {
            density: 5.0,
            friction: 0.1,
            category_bits: 0x0010,
            mask_bits: 0x001,
            restitution: 0.0,
            ..FixtureDef::new(Shape::Polygon(Polygon::hull(&hull)))
        };
        world.create_fixture(lander, lander_fixture).expect(expect);
        let fx = rng.uniform(-INITIAL_RANDOM, INITIAL_RANDOM);
        let fy = rng.uniform(-INITIAL_RANDOM, INITIAL_RANDOM);
        world.apply_force_to_center(lander, vec(fx, fy));
        let (mut wind_idx, mut torque_idx) = (0, 0);
        if self.enable_wind {
            wind_idx = rng.integers(-9999, 9999);
            torque_idx = rng.integers(-9999, 9999);
        }
        let mut legs = [0u8; 2];
        for (k, i) in [-1.0f64, 1.0].into_iter().enumerate() {
            let leg = world
                .create_body(BodyType::Dynamic, vec(initial_x - i * LEG_AWAY / SCALE, initial_y), (i * 0.05) as f32)
                .expect(expect);
            let box_ = Polygon::boxed((LEG_W / SCALE) as f32, (LEG_H / SCALE) as f32);
            let def = FixtureDef {
                density: 1.0,
                restitution: 0.0,
                category_bits: 0x0020,
                mask_bits: 0x001,
                ..FixtureDef::new(Shape::Polygon(box_))
            };
            world.create_fixture(leg, def).expect(expect);
            let (lower, upper) = if i < 0.0 { (0.9 - 0.5, 0.9) } else { (-0.9, -0.9 + 0.5) };
            world
                .create_revolute(RevoluteDef {
                    body_a: lander,
                    body_b: leg,
                    local_anchor_a: Vec2::ZERO,
                    local_anchor_b: vec(i * LEG_AWAY / SCALE, LEG_DOWN / SCALE),
                    // pybox2d's revoluteJointDef sets it to bodyB.angle - bodyA.angle.
                    reference_angle: (f64::from(world.bodies[usize::from(leg)].sweep.a)
                        - f64::from(world.bodies[usize::from(lander)].sweep.a))
                        as f32,
                    lower_angle: lower as f32,
                    upper_angle: upper as f32,
                    max_motor_torque: LEG_SPRING_TORQUE as f32,
                    motor_speed: (0.3 * i) as f32,
                    enable_limit: true,
                    enable_motor: true,
                })
                .expect(expect);
            legs[k] = leg;
        }
        State {
            world,
            lander,
            legs,
            ground_contact: [false; 2],
            game_over: false,
            prev_shaping: None,
            wind_idx,
            torque_idx,
            helipad_x1,
            helipad_x2,
            helipad_y,
            smooth_y,
            obs: [0.0; 8],
            particles: Particles::default(),
        }
    }

    /// One step of Gymnasium's `step(action)`: the reward and `terminated`, and whether the
    /// reward is Gymnasium's int. With [`LunarLander::make_particles`], each engine firing
    /// makes a particle, and the particles step with the lander's world.
    #[inline(always)]
    pub fn step(&self, s: &mut State, action: Action, rng: &mut Generator) -> (f64, bool, bool) {
        let fired = self.step_engines(s, action, rng);
        // Cannot fail: the world's storage is sized for this env.
        let _ = s.world.step(WORLD_STEP.0, WORLD_STEP.1, WORLD_STEP.2);
        self.step_end(s, &fired)
    }

    /// The part of a step before the world's: wind and engines (their particles' firings
    /// kept, main engine first, if particles are made).
    #[inline(always)]
    fn step_engines(&self, s: &mut State, action: Action, rng: &mut Generator) -> Fired {
        let mut fired = Fired::default();
        let make = self.make_particles;
        let (m_power, s_power) = self.engines(s, action, rng, |f| {
            if make {
                fired.firings[fired.count] = Some(f);
                fired.count += 1;
            }
        });
        fired.m_power = m_power;
        fired.s_power = s_power;
        fired
    }

    /// The part of a step after the world's: contacts, observation and reward, then the
    /// particles.
    #[inline(always)]
    fn step_end(&self, s: &mut State, fired: &Fired) -> (f64, bool, bool) {
        let out = self.landed(s, fired.m_power, fired.s_power);
        for f in fired.firings.into_iter().flatten() {
            s.particles.fire(self.gravity as f32, &s.smooth_y, f);
        }
        if !s.particles.is_empty() {
            s.particles.step();
        }
        out
    }

    /// The lander's part of a step before the world's, handing each engine's firing to
    /// `fire` (main engine first), where Gymnasium creates its particles when it renders:
    /// the main and side engines' powers.
    #[inline(always)]
    fn engines<F: FnMut(Firing)>(&self, s: &mut State, action: Action, rng: &mut Generator, mut fire: F) -> (f64, f64) {
        let lander = s.lander;
        if self.enable_wind && !(s.ground_contact[0] || s.ground_contact[1]) {
            let wave = |k: i64| ((0.02 * k as f64).sin() + (std::f64::consts::PI * 0.01 * k as f64).sin()).tanh();
            let wind_mag = wave(s.wind_idx) * self.wind_power;
            s.wind_idx += 1;
            s.world.apply_force_to_center(lander, vec(wind_mag, 0.0));
            let torque_mag = wave(s.torque_idx) * self.turbulence_power;
            s.torque_idx += 1;
            s.world.apply_torque(lander, torque_mag as f32);
        }
        let body = &s.world.bodies[usize::from(lander)];
        let angle = f64::from(body.sweep.a);
        let tip = (angle.sin(), angle.cos());
        let side = (-tip.1, tip.0);
        let dispersion = [rng.uniform(-1.0, 1.0) / SCALE, rng.uniform(-1.0, 1.0) / SCALE];
        let mut m_power = 0.0;
        let main = match action {
            Action::Continuous(a) => a[0] > 0.0,
            Action::Discrete(a, _) => a == 2,
        };
        if main {
            m_power = match action {
                Action::Continuous(a) => (a[0].clamp(0.0, 1.0) + 1.0) * 0.5,
                Action::Discrete(..) => 1.0,
            };
            let ox = tip.0 * (MAIN_ENGINE_Y_LOCATION / SCALE + 2.0 * dispersion[0]) + side.0 * dispersion[1];
            let oy = -tip.1 * (MAIN_ENGINE_Y_LOCATION / SCALE + 2.0 * dispersion[0]) - side.1 * dispersion[1];
            let pos = s.world.bodies[usize::from(lander)].xf.p;
            let impulse_pos = (f64::from(pos.x) + ox, f64::from(pos.y) + oy);
            let impulse = (ox * MAIN_ENGINE_POWER * m_power, oy * MAIN_ENGINE_POWER * m_power);
            let firing = Firing { mass: 3.5, pos: impulse_pos, ttl: m_power, impulse };
            fire_engine(&mut s.world, lander, firing, &mut fire);
        }
        let mut s_power = 0.0;
        let side_engine = match action {
            Action::Continuous(a) => a[1].abs() > 0.5,
            Action::Discrete(a, _) => a == 1 || a == 3,
        };
        if side_engine {
            // `direction * SIDE_ENGINE_AWAY`, in the type Gymnasium computes it in.
            let away = match action {
                Action::Continuous(a) => {
                    s_power = a[1].abs().clamp(0.5, 1.0);
                    // np.sign (a[1] is neither 0 nor NaN here)
                    (if a[1] > 0.0 { 1.0 } else { -1.0 }) * SIDE_ENGINE_AWAY
                }
                Action::Discrete(a, unsigned) => {
                    s_power = 1.0;
                    match unsigned {
                        // NumPy: (1 - 2) wraps to 2**bits - 1, and times 12 to 2**bits - 12.
                        Some(bytes) if a < 2 => 2f64.powi(8 * i32::from(bytes)) - 12.0,
                        _ => (f64::from(a) - 2.0) * SIDE_ENGINE_AWAY,
                    }
                }
            };
            let ox = tip.0 * dispersion[0] + side.0 * (3.0 * dispersion[1] + away / SCALE);
            let oy = -tip.1 * dispersion[0] - side.1 * (3.0 * dispersion[1] + away / SCALE);
            let pos = s.world.bodies[usize::from(lander)].xf.p;
            let impulse_pos = (
                f64::from(pos.x) + ox - tip.0 * 17.0 / SCALE,
                f64::from(pos.y) + oy + tip.1 * SIDE_ENGINE_HEIGHT / SCALE,
            );
            let impulse = (ox * SIDE_ENGINE_POWER * s_power, oy * SIDE_ENGINE_POWER * s_power);
            let firing = Firing { mass: 0.7, pos: impulse_pos, ttl: s_power, impulse };
            fire_engine(&mut s.world, lander, firing, &mut fire);
        }
        (m_power, s_power)
    }

    /// The lander's part of a step after the world's, given the engines' powers.
    #[inline(always)]
    fn landed(&self, s: &mut State, m_power: f64, s_power: f64) -> (f64, bool, bool) {
        let lander = s.lander;
        for e in s.world.events() {
            if e.begin && (e.body_a == lander || e.body_b == lander) {
                s.game_over = true;
            }
            for i in 0..2 {
                if e.body_a == s.legs[i] || e.body_b == s.legs[i] {
                    s.ground_contact[i] = e.begin;
                }
            }
        }
        let body = &s.world.bodies[usize::from(lander)];
        let (pos, vel) = (body.xf.p, body.linear_velocity);
        let state = [
            (f64::from(pos.x) - VIEWPORT_W / SCALE / 2.0) / (VIEWPORT_W / SCALE / 2.0),
            (f64::from(pos.y) - (s.helipad_y + LEG_DOWN / SCALE)) / (VIEWPORT_H / SCALE / 2.0),
            f64::from(vel.x) * (VIEWPORT_W / SCALE / 2.0) / FPS,
            f64::from(vel.y) * (VIEWPORT_H / SCALE / 2.0) / FPS,
            f64::from(body.sweep.a),
            20.0 * f64::from(body.angular_velocity) / FPS,
            if s.ground_contact[0] { 1.0 } else { 0.0 },
            if s.ground_contact[1] { 1.0 } else { 0.0 },
        ];
        let shaping = -100.0 * (state[0] * state[0] + state[1] * state[1]).sqrt()
            - 100.0 * (state[2] * state[2] + state[3] * state[3]).sqrt()
            - 100.0 * state[4].abs()
            + 10.0 * state[6]
            + 10.0 * state[7];
        let mut reward = match s.prev_shaping {
            Some(prev) => shaping - prev,
            None => 0.0,
        };
        s.prev_shaping = Some(shaping);
        reward -= m_power * 0.30;
        reward -= s_power * 0.03;
        let mut terminated = false;
        let mut int_reward = false;
        if s.game_over || state[0].abs() >= 1.0 {
            terminated = true;
            reward = -100.0;
            int_reward = true;
        }
        if !body.awake {
            terminated = true;
            reward = 100.0;
            int_reward = true;
        }
        s.obs = state.map(|v| v as f32);
        (reward, terminated, int_reward)
    }
}

/// LunarLander as an [`Env`]: `LunarLanderEnv<false>` with `Discrete(4)` actions,
/// `LunarLanderEnv<true>` (`continuous=True`) with `Box(-1, 1, (2,))` actions.
pub struct LunarLanderEnv<const CONTINUOUS: bool>;

impl<const CONTINUOUS: bool> Env for LunarLanderEnv<CONTINUOUS> {
    type Params = LunarLander;
    type State = State;
    type Action = Action;
    type Obs = f32;
    type Info = Info;
    type Options = ();
    const OBS_LEN: usize = 8;
    /// A step is a Box2D world step (tens of microseconds): a few sub-envs pay for a thread.
    const PARALLEL_CHUNK: usize = 4;

    fn reset(p: &LunarLander, rng: &mut Generator, _o: &()) -> Result<(State, Info)> {
        p.check()?;
        let mut s = p.build(rng);
        let noop = if CONTINUOUS { Action::Continuous([0.0, 0.0]) } else { Action::Discrete(0, None) };
        p.step(&mut s, noop, rng);
        Ok((s, Info::default()))
    }

    #[inline]
    fn step(p: &LunarLander, state: &mut State, action: Action, rng: &mut Generator) -> (Outcome, Info) {
        let (reward, terminated, int_reward) = p.step(state, action, rng);
        (Outcome { reward, terminated, truncated: false }, Info { int_reward })
    }

    #[inline(always)]
    fn write_obs(_p: &LunarLander, state: &State, out: &mut [f32]) {
        out.copy_from_slice(&state.obs);
    }

    /// The block's worlds step in lock step when the sub-envs share their parameters;
    /// otherwise one by one ([`World::step_block`]).
    fn step_block(
        params: &[LunarLander],
        uniform: bool,
        states: &mut [State],
        actions: &[Action],
        live: &[bool],
        rngs: &mut [Option<Generator>],
        out: &mut [(Outcome, Info)],
    ) {
        let stepping = crate::box2d::world::stepping(states.len(), live, rngs);
        World::step_block(
            (uniform, &stepping, WORLD_STEP),
            states,
            |s| &mut s.world,
            |i, s| params[i].step_engines(s, actions[i], rngs[i].as_mut().expect("a stepping sub-env is seeded")),
            // Cannot fail: the worlds' storage is sized for this env.
            |i, s, fired, _| {
                let (reward, terminated, int_reward) = params[i].step_end(s, &fired);
                out[i] = (Outcome { reward, terminated, truncated: false }, Info { int_reward });
            },
        );
    }
}

impl<const CONTINUOUS: bool> Described for LunarLanderEnv<CONTINUOUS> {
    const NAME: &'static str = if CONTINUOUS { "LunarLanderContinuous" } else { "LunarLander" };
    const PARAMS: &'static [Field<LunarLander>] = &[
        crate::checked_float_field!(LunarLander, "gravity", gravity),
        crate::bool_field!(LunarLander, "enable_wind", enable_wind),
        crate::checked_float_field!(LunarLander, "wind_power", wind_power),
        crate::checked_float_field!(LunarLander, "turbulence_power", turbulence_power),
        crate::bool_field!(LunarLander, "make_particles", make_particles),
    ];
    /// `snapshot` is the whole state (the Box2D world bit for bit, the env's attributes
    /// around it and the particles' worlds), what a pickle or a deep copy carries; the others
    /// are read-only views (`particles`: each one's `[x, y, ttl]`, oldest first).
    const STATE: &'static [Field<State>] = &[
        Field { name: "snapshot", get: |s| Value::Str(s.snapshot()), set: set_snapshot },
        Field { name: VIEWS[0].0, get: VIEWS[0].1, set: set_view::<0> },
        Field { name: VIEWS[1].0, get: VIEWS[1].1, set: set_view::<1> },
        Field { name: VIEWS[2].0, get: VIEWS[2].1, set: set_view::<2> },
        Field { name: VIEWS[3].0, get: VIEWS[3].1, set: set_view::<3> },
        Field { name: VIEWS[4].0, get: VIEWS[4].1, set: set_view::<4> },
    ];
    const INFO: &'static [Field<Info>] = &[];
    const ACTIONS: ActionSpace =
        if CONTINUOUS { ActionSpace::Floats { len: 2 } } else { ActionSpace::Discrete { n: 4, strict: true } };
    const OBS: ObsSpace = ObsSpace::Box;
    const STEP_DRAWS: bool = true;
    const ACTION_MINUS: Option<usize> = if CONTINUOUS { None } else { Some(2) };

    fn default_params() -> LunarLander {
        LunarLander { continuous: CONTINUOUS, ..LunarLander::default() }
    }

    /// A continuous action is clipped to `[-1, 1]` here, as Gymnasium's `np.clip`.
    fn action(raw: RawAction) -> Result<Action> {
        match raw {
            RawAction::Discrete { value, unsigned_bytes, .. } if !CONTINUOUS && value < 4 => {
                Ok(Action::Discrete(value as u8, unsigned_bytes))
            }
            RawAction::Floats { len: 2, values } if CONTINUOUS => {
                Ok(Action::Continuous([values[0].clamp(-1.0, 1.0), values[1].clamp(-1.0, 1.0)]))
            }
            other => Err(Error::Action(format!("{} cannot take the action {other:?}", Self::NAME))),
        }
    }

    fn options(_v: &Value) -> Result<()> {
        Ok(())
    }

    #[inline(always)]
    fn reward_value(_p: &LunarLander, info: &Info, reward: f64) -> Value {
        if info.int_reward {
            Value::Int(reward as i64)
        } else {
            Value::Typed(super::num::Num::new(reward, super::num::Ty::F64))
        }
    }

    fn render(p: &LunarLander, s: &State) -> Canvas {
        crate::render::lunar_lander::lunar_lander_frame(p, s)
    }

    /// Gymnasium's `render()` ages the particles (and destroys the dead) before it draws.
    fn rendered(_p: &LunarLander, s: &mut State) {
        s.particles.age();
    }
}

/// The world of one particle: the terrain (Gymnasium's `moon`, `CHUNKS` edges) and the
/// particle, with room for a contact with every edge (a fast particle's moved box can
/// overlap several).
pub type ParticleWorld = World_<2, { CHUNKS + 1 }, CHUNKS, 1, { 2 * (CHUNKS + 1) }>;

/// How many particles a state holds at once. Gymnasium ages them only when it renders,
/// so an env rendered every step holds at most 16 (two engines, seven frames each), one
/// rendered every `k` steps at most `14 k` (room here for a frame every 9 steps); one
/// stepped long without `render()` holds more, and past this many no more are made
/// ([`Particles::dropped`]: the frames lack those for as long as they would have lived;
/// the physics never changes).
pub const MAX_PARTICLES: usize = 128;

/// A particle: its world, its body there and its `ttl` (Gymnasium's attribute).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Particle {
    pub world: ParticleWorld,
    pub body: u8,
    pub ttl: f64,
}

impl Particle {
    fn fits(&self) -> bool {
        usize::from(self.body) < 2
    }

    /// The particle's position, `(x, y)` in metres.
    pub fn position(&self) -> crate::box2d::math::Vec2 {
        self.world.bodies[usize::from(self.body)].xf.p
    }
}

/// Gymnasium's `particles` list, oldest first: empty (no storage) until a firing makes one,
/// so an env that makes none carries only the empty list.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Particles {
    list: Vec<Particle>,
    /// Whether a particle was not made for want of room this episode.
    pub dropped: bool,
}

impl Particles {
    pub fn len(&self) -> usize {
        self.list.len()
    }

    pub fn is_empty(&self) -> bool {
        self.list.is_empty()
    }

    /// The particles, oldest first.
    pub fn iter(&self) -> impl Iterator<Item = &Particle> + '_ {
        self.list.iter()
    }

    /// `_clean_particles(False)`: destroys the oldest while its `ttl` is below 0.
    fn clean(&mut self) {
        let dead = self.list.iter().take_while(|p| p.ttl < 0.0).count();
        self.list.drain(..dead);
    }

    /// `_create_particle(mass, x, y, ttl)` and the particle's `ApplyLinearImpulse`. (Gymnasium
    /// appends and then cleans; the new one is never cleaned, so cleaning first is the same.)
    fn fire(&mut self, gravity: f32, smooth_y: &[f64; CHUNKS], f: Firing) {
        self.clean();
        if self.len() == MAX_PARTICLES {
            self.dropped = true;
            return;
        }
        let mut world = ParticleWorld::new(v2(0.0, gravity));
        let expect = "a particle's world fits its storage";
        create_moon(&mut world, smooth_y).expect(expect);
        let body = world.create_body(BodyType::Dynamic, vec(f.pos.0, f.pos.1), 0.0).expect(expect);
        let def = FixtureDef {
            density: f.mass as f32,
            friction: 0.1,
            category_bits: 0x0100,
            mask_bits: 0x001,
            restitution: 0.3,
            ..FixtureDef::new(Shape::Circle { p: Vec2::ZERO, radius: (2.0 / SCALE) as f32 })
        };
        world.create_fixture(body, def).expect(expect);
        world.apply_linear_impulse(body, vec(f.impulse.0, f.impulse.1), vec(f.pos.0, f.pos.1));
        self.list.push(Particle { world, body, ttl: f.ttl });
    }

    /// Their part of `world.Step(1/50, 180, 60)`.
    fn step(&mut self) {
        for p in &mut self.list {
            // Cannot fail: a particle's world has room for its few contacts.
            let _ = p.world.step(WORLD_STEP.0, WORLD_STEP.1, WORLD_STEP.2);
        }
    }

    /// What Gymnasium's `render()` does to them before it draws: `ttl -= 0.15` each, then
    /// `_clean_particles(False)`.
    pub fn age(&mut self) {
        for p in &mut self.list {
            p.ttl -= 0.15;
        }
        self.clean();
    }
}

crate::box2d::snapshot::words_struct! { Particle { world, body, ttl } where Particle::fits }

/// The count, the particles oldest first, and `dropped`.
impl crate::box2d::snapshot::Words for Particles {
    fn put(&self, out: &mut Vec<u32>) {
        self.len().put(out);
        for p in &self.list {
            p.put(out);
        }
        self.dropped.put(out);
    }

    fn take(r: &mut crate::box2d::snapshot::Reader) -> Option<Self> {
        let n = usize::take(r)?;
        if n > MAX_PARTICLES {
            return None;
        }
        let list = (0..n).map(|_| Particle::take(r)).collect::<Option<Vec<_>>>()?;
        Some(Particles { list, dropped: bool::take(r)? })
    }
}

/// The particles' `(x, y, ttl)`, oldest first.
fn particles_value(s: &State) -> Value {
    let one = |p: &Particle| {
        let at = p.position();
        Value::List(vec![Value::Float(f64::from(at.x)), Value::Float(f64::from(at.y)), Value::Float(p.ttl)])
    };
    Value::List(s.particles.iter().map(one).collect())
}

fn dropped_value(s: &State) -> Value {
    Value::Bool(s.particles.dropped)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vector::BLOCK;

    /// Steps a block of sub-envs with `Env::step_block` (some lanes left out at times) and a
    /// copy of each with `Env::step`, resetting both at episode ends: observations, rewards
    /// and flags must agree bit for bit at every step, and the whole states (as snapshots)
    /// every 50 steps and at episode ends.
    fn check_block_equals_single_steps<const C: bool>(p: LunarLander, steps: usize) {
        let params = vec![p; BLOCK];
        let mut rngs: Vec<Option<Generator>> = (0..BLOCK as u128).map(|j| Some(Generator::from_seed(j))).collect();
        let mut states: Vec<State> =
            rngs.iter_mut().map(|r| LunarLanderEnv::<C>::reset(&p, r.as_mut().unwrap(), &()).unwrap().0).collect();
        let (mut alone, mut alone_rngs) = (states.clone(), rngs.clone());
        let mut draw = Generator::from_seed(99);
        let mut out = [(Outcome { reward: 0.0, terminated: false, truncated: false }, Info::default()); BLOCK];
        for t in 0..steps {
            let live: [bool; BLOCK] = std::array::from_fn(|j| (t + j) % 7 != 0);
            let actions: Vec<Action> = (0..BLOCK)
                .map(|_| {
                    if C {
                        Action::Continuous([draw.uniform(-1.0, 1.0), draw.uniform(-1.0, 1.0)])
                    } else {
                        Action::Discrete(draw.integers(0, 4) as u8, None)
                    }
                })
                .collect();
            LunarLanderEnv::<C>::step_block(&params, true, &mut states, &actions, &live, &mut rngs, &mut out);
            for j in (0..BLOCK).filter(|&j| live[j]) {
                let (o, info) =
                    LunarLanderEnv::<C>::step(&p, &mut alone[j], actions[j], alone_rngs[j].as_mut().unwrap());
                assert_eq!(out[j].0.reward.to_bits(), o.reward.to_bits(), "step {t}, sub-env {j}");
                assert_eq!((out[j].0.terminated, out[j].1), (o.terminated, info), "step {t}, sub-env {j}");
                assert_eq!(states[j].obs.map(f32::to_bits), alone[j].obs.map(f32::to_bits), "step {t}, sub-env {j}");
                if t % 50 == 0 || o.terminated {
                    assert_eq!(states[j].snapshot(), alone[j].snapshot(), "step {t}, sub-env {j}");
                }
                if o.terminated {
                    let r = rngs[j].as_mut().unwrap();
                    states[j] = LunarLanderEnv::<C>::reset_after(&p, Some(&states[j]), r, &()).unwrap().0;
                    let r = alone_rngs[j].as_mut().unwrap();
                    alone[j] = LunarLanderEnv::<C>::reset_after(&p, Some(&alone[j]), r, &()).unwrap().0;
                }
            }
        }
    }

    #[test]
    fn a_block_in_lock_step_steps_each_sub_env_as_its_own_step_does() {
        check_block_equals_single_steps::<false>(LunarLander::default(), 400);
        let wind = LunarLander { continuous: true, enable_wind: true, ..LunarLander::default() };
        check_block_equals_single_steps::<true>(wind, 400);
        let particles = LunarLander { make_particles: true, ..LunarLander::default() };
        check_block_equals_single_steps::<false>(particles, 150);
    }
}
