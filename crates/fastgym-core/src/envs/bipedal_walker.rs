//! BipedalWalker-v3 (and `hardcore=True`, BipedalWalkerHardcore-v3), as Gymnasium 1.4
//! computes it with pybox2d 2.3.10.
//!
//! Gymnasium's env is Python around a Box2D world: the terrain is one static body per
//! edge (and, in hardcore, per stump, stair and pit wall polygon), the walker a hull and
//! four leg segments joined by four motored revolute joints; each step sets the motors,
//! runs one `world.Step(1/50, 180, 60)` and casts ten lidar rays from the hull. The world
//! here is [`crate::box2d`] (Box2D 2.3.0's float32 physics ported operation for operation);
//! the Python around it is reproduced in float64, as Python computes it, with every value
//! rounded to float32 where pybox2d hands it to Box2D.
//!
//! Randomness, in Gymnasium's order: `reset` draws the terrain (a `uniform(-1, 1)` per
//! grass step after the start pad; `integers` for each length and obstacle; `random()`
//! for a stair's direction), the clouds (for each of 10: a `uniform(0, 200)` and ten
//! `uniform(0, 5 * TERRAIN_STEP)`, drawn though not drawn on screen here) and the initial
//! push (`uniform(-5, 5)`). Steps draw nothing.
//!
//! The reward's type follows the action's, as NumPy computes it: the motor costs
//! `0.028 * clip(|a|, 0, 1)` of a float32 action are float32 and make the reward float32
//! (NEP 50), those of a float16 action float16 (and so is `80 * clip(|a|, 0, 1)`, the
//! motors' torque), those of a float64 action float64. The bindings say which
//! ([`RawAction::Floats32`], [`RawAction::Floats16`], as [`Described::FLOAT32_ACTIONS`]
//! asks).
//!
//! Gymnasium keeps one Box2D world for the env's life: each reset's `_destroy()` destroys
//! the terrain (newest first: its list is reversed), the hull and the legs, and the new
//! episode's bodies get their broad-phase proxies from the nodes the dynamic tree freed,
//! which decides the order of contacts made in one step. So does this port
//! ([`Env::reset_after`] destroys the last episode's bodies in that order, in the same
//! world), so every episode of one env is Gymnasium's, not only the first.

use super::num::{f16_round, Num, Ty};
use super::{ActionSpace, Described, Env, Field, ObsSpace, Outcome, RawAction, Value};
use crate::box2d::collision::{Polygon, Shape};
use crate::box2d::math::{v2, Vec2};
use crate::box2d::world::{BodyType, FixtureDef, Full, RevoluteDef, World as World_};
use crate::error::{Error, Result};
use crate::render::Canvas;
use crate::rng::Generator;

pub const FPS: f64 = 50.0;
/// Pixels per metre.
pub const SCALE: f64 = 30.0;
pub const MOTORS_TORQUE: f64 = 80.0;
pub const SPEED_HIP: f64 = 4.0;
pub const SPEED_KNEE: f64 = 6.0;
pub const LIDAR_RANGE: f64 = 160.0 / SCALE;
/// The initial push on the hull is uniform in `[-INITIAL_RANDOM, INITIAL_RANDOM]`.
pub const INITIAL_RANDOM: f64 = 5.0;
/// The hull, in pixels.
pub const HULL_POLY: [(f64, f64); 5] = [(-30.0, 9.0), (6.0, 9.0), (34.0, 1.0), (34.0, -8.0), (-30.0, -8.0)];
pub const LEG_DOWN: f64 = -8.0 / SCALE;
pub const LEG_W: f64 = 8.0 / SCALE;
pub const LEG_H: f64 = 34.0 / SCALE;
pub const VIEWPORT_W: f64 = 600.0;
pub const VIEWPORT_H: f64 = 400.0;
pub const TERRAIN_STEP: f64 = 14.0 / SCALE;
/// Terrain points (steps).
pub const TERRAIN_LENGTH: usize = 200;
pub const TERRAIN_HEIGHT: f64 = VIEWPORT_H / SCALE / 4.0;
pub const TERRAIN_GRASS: i64 = 10;
pub const TERRAIN_STARTPAD: i64 = 20;
pub const FRICTION: f64 = 2.5;
/// Clouds (`TERRAIN_LENGTH // 20`).
pub const CLOUDS: usize = TERRAIN_LENGTH / 20;

/// The world's storage: up to 256 bodies and fixtures (199 edges, the hardcore obstacles'
/// polygons, which stay under 50, and the walker's 5), 64 contacts, 4 joints and 512 tree
/// nodes.
pub type World = World_<256, 256, 64, 4, 512>;

/// `world.Step(1/FPS, 6*30, 2*30)`'s arguments.
const WORLD_STEP: (f32, u32, u32) = ((1.0 / FPS) as f32, 6 * 30, 2 * 30);

/// Gymnasium's keyword (`hardcore`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BipedalWalker {
    pub hardcore: bool,
}

/// An episode: the Box2D world and the Python attributes around it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct State {
    pub world: World,
    /// The hull, then the legs as Gymnasium lists them: upper and lower left, upper and
    /// lower right.
    pub hull: u8,
    pub legs: [u8; 4],
    /// `legs[1].ground_contact`, `legs[3].ground_contact`.
    pub ground_contact: [bool; 2],
    pub game_over: bool,
    /// `prev_shaping` (None before the first step of `reset`).
    pub prev_shaping: Option<f64>,
    /// The terrain's points, for the picture.
    pub terrain_x: [f64; TERRAIN_LENGTH],
    pub terrain_y: [f64; TERRAIN_LENGTH],
    pub obs: [f32; 24],
    /// The clouds' polygons (`cloud_poly`, drawn only).
    pub clouds: [[(f64, f64); 5]; CLOUDS],
    /// Gymnasium's `lidar_render`: frames drawn since the reset, modulo 100.
    pub lidar_render: u8,
}

impl Default for State {
    fn default() -> Self {
        State {
            world: World::default(),
            hull: 0,
            legs: [0; 4],
            ground_contact: [false; 2],
            game_over: false,
            prev_shaping: None,
            terrain_x: [0.0; TERRAIN_LENGTH],
            terrain_y: [0.0; TERRAIN_LENGTH],
            obs: [0.0; 24],
            clouds: [[(0.0, 0.0); 5]; CLOUDS],
            lidar_render: 0,
        }
    }
}

crate::box2d::snapshot::words_struct! {
    State { world, hull, legs, ground_contact, game_over, prev_shaping, terrain_x, terrain_y, obs, clouds, lidar_render }
        where State::ids_fit
}

impl State {
    /// Whether the hull's and legs' body ids point into the world's storage, and the lidar's
    /// frame count is one Gymnasium can have.
    fn ids_fit(&self) -> bool {
        self.lidar_render < 100
            && std::iter::once(self.hull).chain(self.legs).all(|b| usize::from(b) < self.world.bodies.len())
    }
}

/// A state field's getter.
type Getter = fn(&State) -> Value;

/// The state fields that are views of the state, by name.
const VIEWS: [(&str, Getter); 5] = [
    ("game_over", |s| Value::Bool(s.game_over)),
    ("state", |s| Value::floats(&s.obs.map(f64::from))),
    ("terrain", terrain_value),
    ("bodies", bodies_value),
    ("prev_shaping", |s| s.prev_shaping.map_or(Value::None, Value::Float)),
];

/// The terrain's points `(x, y)`.
fn terrain_value(s: &State) -> Value {
    Value::List(s.terrain_x.iter().zip(&s.terrain_y).map(|(&x, &y)| Value::floats(&[x, y])).collect())
}

/// The hull's and legs' `(x, y, angle, vx, vy, angular velocity)`, as pybox2d's `position`,
/// `angle`, `linearVelocity`, `angularVelocity`.
fn bodies_value(s: &State) -> Value {
    let body = |b: u8| {
        let b = &s.world.bodies[usize::from(b)];
        let v = [b.xf.p.x, b.xf.p.y, b.sweep.a, b.linear_velocity.x, b.linear_velocity.y, b.angular_velocity];
        Value::floats(&v.map(f64::from))
    };
    Value::List(std::iter::once(s.hull).chain(s.legs).map(body).collect())
}

/// The setter of view `K` ([`crate::box2d::snapshot::keep_view`]).
fn set_view<const K: usize>(s: &mut State, v: &Value) -> Result<()> {
    crate::box2d::snapshot::keep_view(s, v, VIEWS[K].0, VIEWS[K].1)
}

fn set_snapshot(s: &mut State, v: &Value) -> Result<()> {
    *s = crate::box2d::snapshot::from_snapshot(v, "BipedalWalker")?;
    Ok(())
}

/// The four motor commands (finite), and their type: float64, or float32 or float16
/// (Gymnasium's reward is then of that type).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Action {
    pub a: [f64; 4],
    pub ty: Ty,
}

/// Whether the step's reward is Gymnasium's int (`-100` at a fall), and its type
/// otherwise (the action's).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Info {
    pub int_reward: bool,
    pub ty: Ty,
}

fn vec(x: f64, y: f64) -> Vec2 {
    v2(x as f32, y as f32)
}

const EXPECT: &str = "the BipedalWalker world fits its storage";

/// `np.sign` of a float64.
fn sign(v: f64) -> f64 {
    if v > 0.0 {
        1.0
    } else if v < 0.0 {
        -1.0
    } else {
        0.0
    }
}

impl BipedalWalker {
    fn static_polygon(world: &mut World, points: &[(f64, f64)]) {
        let pts: Vec<Vec2> = points.iter().map(|&(x, y)| vec(x, y)).collect();
        let body = world.create_body(BodyType::Static, Vec2::ZERO, 0.0).expect(EXPECT);
        let def = FixtureDef { friction: FRICTION as f32, ..FixtureDef::new(Shape::Polygon(Polygon::hull(&pts))) };
        world.create_fixture(body, def).expect(EXPECT);
    }

    /// `_generate_terrain`: the heights, the obstacles' polygons (made as they are drawn),
    /// then the edges.
    fn terrain(
        &self,
        world: &mut World,
        rng: &mut Generator,
        xs: &mut [f64; TERRAIN_LENGTH],
        ys: &mut [f64; TERRAIN_LENGTH],
    ) {
        const GRASS: i64 = 0;
        const STUMP: i64 = 1;
        const STAIRS: i64 = 2;
        const PIT: i64 = 3;
        const STATES: i64 = 4;
        let ts = TERRAIN_STEP;
        let mut state = GRASS;
        let mut velocity = 0.0f64;
        let mut y = TERRAIN_HEIGHT;
        let mut counter = TERRAIN_STARTPAD;
        let mut oneshot = false;
        let (mut stair_steps, mut stair_width, mut stair_height) = (0i64, 0i64, 0i64);
        let mut original_y = 0.0f64;
        for i in 0..TERRAIN_LENGTH {
            let x = i as f64 * ts;
            xs[i] = x;
            if state == GRASS && !oneshot {
                velocity = 0.8 * velocity + 0.01 * sign(TERRAIN_HEIGHT - y);
                if i as i64 > TERRAIN_STARTPAD {
                    velocity += rng.uniform(-1.0, 1.0) / SCALE;
                }
                y += velocity;
            } else if state == PIT && oneshot {
                counter = rng.integers(3, 5);
                let poly = [(x, y), (x + ts, y), (x + ts, y - 4.0 * ts), (x, y - 4.0 * ts)];
                Self::static_polygon(world, &poly);
                let shift = ts * counter as f64;
                Self::static_polygon(world, &poly.map(|(px, py)| (px + shift, py)));
                counter += 2;
                original_y = y;
            } else if state == PIT && !oneshot {
                y = original_y;
                if counter > 1 {
                    y -= 4.0 * ts;
                }
            } else if state == STUMP && oneshot {
                counter = rng.integers(1, 3);
                let c = counter as f64;
                let poly = [(x, y), (x + c * ts, y), (x + c * ts, y + c * ts), (x, y + c * ts)];
                Self::static_polygon(world, &poly);
            } else if state == STAIRS && oneshot {
                stair_height = if rng.random() > 0.5 { 1 } else { -1 };
                stair_width = rng.integers(4, 5);
                stair_steps = rng.integers(3, 5);
                original_y = y;
                for s in 0..stair_steps {
                    let poly = [
                        (x + (s * stair_width) as f64 * ts, y + (s * stair_height) as f64 * ts),
                        (x + ((1 + s) * stair_width) as f64 * ts, y + (s * stair_height) as f64 * ts),
                        (x + ((1 + s) * stair_width) as f64 * ts, y + (-1 + s * stair_height) as f64 * ts),
                        (x + (s * stair_width) as f64 * ts, y + (-1 + s * stair_height) as f64 * ts),
                    ];
                    Self::static_polygon(world, &poly);
                }
                counter = stair_steps * stair_width;
            } else if state == STAIRS && !oneshot {
                let s = stair_steps * stair_width - counter - stair_height;
                let n = s as f64 / stair_width as f64;
                y = original_y + (n * stair_height as f64) * ts;
            }
            oneshot = false;
            ys[i] = y;
            counter -= 1;
            if counter == 0 {
                counter = rng.integers(TERRAIN_GRASS / 2, TERRAIN_GRASS);
                if state == GRASS && self.hardcore {
                    state = rng.integers(1, STATES);
                } else {
                    state = GRASS;
                }
                oneshot = true;
            }
        }
        for i in 0..TERRAIN_LENGTH - 1 {
            let edge = Shape::Edge { v1: vec(xs[i], ys[i]), v2: vec(xs[i + 1], ys[i + 1]) };
            let body = world.create_body(BodyType::Static, Vec2::ZERO, 0.0).expect(EXPECT);
            world
                .create_fixture(body, FixtureDef { friction: FRICTION as f32, ..FixtureDef::new(edge) })
                .expect(EXPECT);
        }
    }

    /// The world of `previous` (a fresh one before the first episode) with its bodies
    /// destroyed as Gymnasium's `_destroy()` destroys them: the terrain in its reversed
    /// list's order (newest first, as the world lists bodies), the hull, the legs.
    fn emptied(previous: Option<&State>) -> World {
        let Some(prev) = previous.filter(|p| !p.world.body_list().is_empty()) else {
            return World::new(v2(0.0, -10.0));
        };
        let mut world = prev.world;
        let walker = [prev.hull, prev.legs[0], prev.legs[1], prev.legs[2], prev.legs[3]];
        let terrain: Vec<u8> = world.body_list().iter().map(|&b| b as u8).filter(|b| !walker.contains(b)).collect();
        for b in terrain.into_iter().chain(walker) {
            world.destroy_body(b);
        }
        world
    }

    /// Gymnasium's reset up to (not including) its closing step, in the world of
    /// `previous` (see [`BipedalWalker::emptied`]).
    fn build(&self, rng: &mut Generator, previous: Option<&State>) -> State {
        let mut s = State { world: Self::emptied(previous), ..State::default() };
        let world = &mut s.world;
        self.terrain(world, rng, &mut s.terrain_x, &mut s.terrain_y);
        // _generate_clouds.
        for cloud in s.clouds.iter_mut() {
            let x = rng.uniform(0.0, TERRAIN_LENGTH as f64) * TERRAIN_STEP;
            let y = VIEWPORT_H / SCALE * 3.0 / 4.0;
            for (a, p) in cloud.iter_mut().enumerate() {
                #[allow(clippy::approx_constant)] // Gymnasium's own 3.14, not pi
                let turn = 3.14 * 2.0 * a as f64 / 5.0;
                let px = x + 15.0 * TERRAIN_STEP * turn.sin() + rng.uniform(0.0, 5.0 * TERRAIN_STEP);
                let py = y + 5.0 * TERRAIN_STEP * turn.cos() + rng.uniform(0.0, 5.0 * TERRAIN_STEP);
                *p = (px, py);
            }
        }
        let init_x = TERRAIN_STEP * TERRAIN_STARTPAD as f64 / 2.0;
        let init_y = TERRAIN_HEIGHT + 2.0 * LEG_H;
        let hull = world.create_body(BodyType::Dynamic, vec(init_x, init_y), 0.0).expect(EXPECT);
        let hull_pts: Vec<Vec2> = HULL_POLY.iter().map(|&(x, y)| vec(x / SCALE, y / SCALE)).collect();
        let walker = |shape: Polygon, density: f32, friction: f32| FixtureDef {
            density,
            friction,
            restitution: 0.0,
            category_bits: 0x0020,
            mask_bits: 0x001,
            ..FixtureDef::new(Shape::Polygon(shape))
        };
        world.create_fixture(hull, walker(Polygon::hull(&hull_pts), 5.0, 0.1)).expect(EXPECT);
        let push = rng.uniform(-INITIAL_RANDOM, INITIAL_RANDOM);
        world.apply_force_to_center(hull, vec(push, 0.0));
        let mut legs = [0u8; 4];
        let angle_of = |w: &World, b: u8| f64::from(w.bodies[usize::from(b)].sweep.a);
        for (k, i) in [-1.0f64, 1.0].into_iter().enumerate() {
            let leg = world
                .create_body(BodyType::Dynamic, vec(init_x, init_y - LEG_H / 2.0 - LEG_DOWN), (i * 0.05) as f32)
                .expect(EXPECT);
            let upper = Polygon::boxed((LEG_W / 2.0) as f32, (LEG_H / 2.0) as f32);
            world.create_fixture(leg, walker(upper, 1.0, 0.2)).expect(EXPECT);
            world
                .create_revolute(RevoluteDef {
                    body_a: hull,
                    body_b: leg,
                    local_anchor_a: vec(0.0, LEG_DOWN),
                    local_anchor_b: vec(0.0, LEG_H / 2.0),
                    // pybox2d's revoluteJointDef sets it to bodyB.angle - bodyA.angle.
                    reference_angle: (angle_of(world, leg) - angle_of(world, hull)) as f32,
                    lower_angle: -0.8,
                    upper_angle: 1.1,
                    max_motor_torque: MOTORS_TORQUE as f32,
                    motor_speed: i as f32,
                    enable_limit: true,
                    enable_motor: true,
                })
                .expect(EXPECT);
            let lower = world
                .create_body(BodyType::Dynamic, vec(init_x, init_y - LEG_H * 3.0 / 2.0 - LEG_DOWN), (i * 0.05) as f32)
                .expect(EXPECT);
            let shin = Polygon::boxed((0.8 * LEG_W / 2.0) as f32, (LEG_H / 2.0) as f32);
            world.create_fixture(lower, walker(shin, 1.0, 0.2)).expect(EXPECT);
            world
                .create_revolute(RevoluteDef {
                    body_a: leg,
                    body_b: lower,
                    local_anchor_a: vec(0.0, -LEG_H / 2.0),
                    local_anchor_b: vec(0.0, LEG_H / 2.0),
                    reference_angle: (angle_of(world, lower) - angle_of(world, leg)) as f32,
                    lower_angle: -1.6,
                    upper_angle: -0.1,
                    max_motor_torque: MOTORS_TORQUE as f32,
                    motor_speed: 1.0,
                    enable_limit: true,
                    enable_motor: true,
                })
                .expect(EXPECT);
            legs[2 * k] = leg;
            legs[2 * k + 1] = lower;
        }
        s.hull = hull;
        s.legs = legs;
        s
    }

    /// The joint's `angle` and `speed` (`b2RevoluteJoint::GetJointAngle`, `GetJointSpeed`).
    fn joint(world: &World, j: usize) -> (f64, f64) {
        let joint = &world.joints[j];
        let (a, b) = (&world.bodies[usize::from(joint.def.body_a)], &world.bodies[usize::from(joint.def.body_b)]);
        let angle = b.sweep.a - a.sweep.a - joint.def.reference_angle;
        let speed = b.angular_velocity - a.angular_velocity;
        (f64::from(angle), f64::from(speed))
    }

    /// One step of Gymnasium's `step(action)`: the reward and `terminated`, and whether the
    /// reward is Gymnasium's int. Errors only if the world's storage overflows.
    pub fn step(&self, s: &mut State, action: Action) -> Result<(f64, bool, bool)> {
        Self::motors(s, action);
        let stepped = s.world.step(WORLD_STEP.0, WORLD_STEP.1, WORLD_STEP.2);
        self.step_end(s, action, stepped)
    }

    /// The part of a step before the world's: the motors' speeds and torques.
    #[inline(always)]
    fn motors(s: &mut State, action: Action) {
        // The joints were created hip, knee, hip, knee; the world lists each new one first.
        let joint_ids = Self::joint_ids(s);
        let speeds = [SPEED_HIP, SPEED_KNEE, SPEED_HIP, SPEED_KNEE];
        for k in 0..4 {
            let a = action.a[k];
            let joint = &mut s.world.joints[joint_ids[k]];
            joint.def.motor_speed = (speeds[k] * sign(a)) as f32;
            let torque = MOTORS_TORQUE * a.abs().clamp(0.0, 1.0);
            // A float16 product is rounded to half (float32's is rounded once, by `as`).
            joint.def.max_motor_torque = if action.ty == Ty::F16 { f16_round(torque) } else { torque } as f32;
        }
    }

    /// The part of a step after the world's (`stepped`: how the world's step went).
    #[inline(always)]
    fn step_end(&self, s: &mut State, action: Action, stepped: Result<(), Full>) -> Result<(f64, bool, bool)> {
        stepped.map_err(|e| Error::Value(format!("BipedalWalker: {}", e.0)))?;
        let joint_ids = Self::joint_ids(s);
        if s.world.events_overflowed {
            return Err(Error::Value("BipedalWalker: too many contact events in one step".into()));
        }
        let hull = s.hull;
        for e in s.world.events() {
            if e.begin && (e.body_a == hull || e.body_b == hull) {
                s.game_over = true;
            }
            for (k, leg) in [s.legs[1], s.legs[3]].into_iter().enumerate() {
                if e.body_a == leg || e.body_b == leg {
                    s.ground_contact[k] = e.begin;
                }
            }
        }
        let body = &s.world.bodies[usize::from(hull)];
        let (pos, vel) = (body.xf.p, body.linear_velocity);
        let (px, py) = (f64::from(pos.x), f64::from(pos.y));
        let ends: [Vec2; 10] = std::array::from_fn(|i| {
            let t = 1.5 * i as f64 / 10.0;
            vec(px + t.sin() * LIDAR_RANGE, py - t.cos() * LIDAR_RANGE)
        });
        let lidar = s.world.ray_casts_nearest(pos, &ends, 1);
        let joints: [(f64, f64); 4] = std::array::from_fn(|k| Self::joint(&s.world, joint_ids[k]));
        let state: [f64; 14] = [
            f64::from(body.sweep.a),
            2.0 * f64::from(body.angular_velocity) / FPS,
            0.3 * f64::from(vel.x) * (VIEWPORT_W / SCALE) / FPS,
            0.3 * f64::from(vel.y) * (VIEWPORT_H / SCALE) / FPS,
            joints[0].0,
            joints[0].1 / SPEED_HIP,
            joints[1].0 + 1.0,
            joints[1].1 / SPEED_KNEE,
            if s.ground_contact[0] { 1.0 } else { 0.0 },
            joints[2].0,
            joints[2].1 / SPEED_HIP,
            joints[3].0 + 1.0,
            joints[3].1 / SPEED_KNEE,
            if s.ground_contact[1] { 1.0 } else { 0.0 },
        ];
        let mut shaping = 130.0 * px / SCALE;
        shaping -= 5.0 * state[0].abs();
        let mut reward = match s.prev_shaping {
            Some(prev) => shaping - prev,
            None => 0.0,
        };
        s.prev_shaping = Some(shaping);
        if action.ty == Ty::F16 {
            // NEP 50: the Python floats take the float16 costs' type, NumPy's half
            // arithmetic each operation in float32 rounded to half.
            let mut r = Num::py(reward);
            for a in action.a {
                r = r - Num::py(0.00035 * MOTORS_TORQUE) * Num::new(a.abs().clamp(0.0, 1.0), Ty::F16);
            }
            reward = r.value;
        } else if action.ty == Ty::F32 {
            // NEP 50: the Python floats take the float32 costs' type.
            let mut r = reward as f32;
            for a in action.a {
                r -= (0.00035 * MOTORS_TORQUE) as f32 * (a.abs().clamp(0.0, 1.0) as f32);
            }
            reward = f64::from(r);
        } else {
            for a in action.a {
                reward -= 0.00035 * MOTORS_TORQUE * a.abs().clamp(0.0, 1.0);
            }
        }
        let mut terminated = false;
        let mut int_reward = false;
        if s.game_over || px < 0.0 {
            reward = -100.0;
            int_reward = true;
            terminated = true;
        }
        if px > (TERRAIN_LENGTH as f64 - TERRAIN_GRASS as f64) * TERRAIN_STEP {
            terminated = true;
        }
        for (o, v) in s.obs.iter_mut().zip(state) {
            *o = v as f32;
        }
        s.obs[14..].copy_from_slice(&lidar);
        Ok((reward, terminated, int_reward))
    }

    /// The world's joint slots of Gymnasium's `joints[0..4]` (created in that order).
    fn joint_ids(_s: &State) -> [usize; 4] {
        [0, 1, 2, 3]
    }
}

/// A step's outcome and info: the storage is sized for any terrain Gymnasium draws; should
/// it ever overflow, the episode ends (the error is not silent: the info says so).
#[inline(always)]
fn outcome(stepped: Result<(f64, bool, bool)>, action: Action) -> (Outcome, Info) {
    match stepped {
        Ok((reward, terminated, int_reward)) => {
            (Outcome { reward, terminated, truncated: false }, Info { int_reward, ty: action.ty })
        }
        Err(_) => {
            (Outcome { reward: -100.0, terminated: true, truncated: false }, Info { int_reward: true, ty: action.ty })
        }
    }
}

/// BipedalWalker as an [`Env`] (`hardcore` a parameter).
pub struct BipedalWalkerEnv;

impl Env for BipedalWalkerEnv {
    type Params = BipedalWalker;
    type State = State;
    type Action = Action;
    type Obs = f32;
    type Info = Info;
    type Options = ();
    const OBS_LEN: usize = 24;
    /// A step is a Box2D world step (tens of microseconds): a few sub-envs pay for a thread.
    const PARALLEL_CHUNK: usize = 4;

    fn reset(p: &BipedalWalker, rng: &mut Generator, o: &()) -> Result<(State, Info)> {
        Self::reset_after(p, None, rng, o)
    }

    fn reset_after(p: &BipedalWalker, previous: Option<&State>, rng: &mut Generator, _o: &()) -> Result<(State, Info)> {
        let mut s = p.build(rng, previous);
        // Gymnasium's closing `step(np.array([0, 0, 0, 0]))` (an int64 action).
        p.step(&mut s, Action { a: [0.0; 4], ty: Ty::F64 })?;
        Ok((s, Info::default()))
    }

    #[inline]
    fn step(p: &BipedalWalker, state: &mut State, action: Action, _rng: &mut Generator) -> (Outcome, Info) {
        outcome(p.step(state, action), action)
    }

    /// The block's worlds step in lock step when the sub-envs share their parameters;
    /// otherwise one by one ([`World_::step_block`]).
    fn step_block(
        params: &[BipedalWalker],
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
            |i, s| BipedalWalker::motors(s, actions[i]),
            |i, s, (), stepped| out[i] = outcome(params[i].step_end(s, actions[i], stepped), actions[i]),
        );
    }

    #[inline(always)]
    fn write_obs(_p: &BipedalWalker, state: &State, out: &mut [f32]) {
        out.copy_from_slice(&state.obs);
    }
}

impl Described for BipedalWalkerEnv {
    const NAME: &'static str = "BipedalWalker";
    const PARAMS: &'static [Field<BipedalWalker>] = &[Field {
        name: "hardcore",
        get: |p| Value::Bool(p.hardcore),
        set: |p, v| {
            p.hardcore = v.to_bool("hardcore")?;
            Ok(())
        },
    }];
    /// `snapshot` is the whole state (the Box2D world bit for bit, its dynamic tree
    /// included, and the env's attributes around it), what a pickle or a deep copy carries;
    /// the others are read-only views.
    const STATE: &'static [Field<State>] = &[
        Field { name: "snapshot", get: |s| Value::Str(crate::box2d::snapshot::to_snapshot(s)), set: set_snapshot },
        Field { name: VIEWS[0].0, get: VIEWS[0].1, set: set_view::<0> },
        Field { name: VIEWS[1].0, get: VIEWS[1].1, set: set_view::<1> },
        Field { name: VIEWS[2].0, get: VIEWS[2].1, set: set_view::<2> },
        Field { name: VIEWS[3].0, get: VIEWS[3].1, set: set_view::<3> },
        Field { name: VIEWS[4].0, get: VIEWS[4].1, set: set_view::<4> },
        // Which lidar ray the next frame draws follows it (0..100: frames since the reset).
        Field {
            name: "lidar_render",
            get: |s| Value::Int(i64::from(s.lidar_render)),
            set: |s, v| {
                s.lidar_render = v.to_index("lidar_render", 100)? as u8;
                Ok(())
            },
        },
    ];
    const INFO: &'static [Field<Info>] = &[];
    const ACTIONS: ActionSpace = ActionSpace::Floats { len: 4 };
    const OBS: ObsSpace = ObsSpace::Box;
    const STEP_DRAWS: bool = false;
    const FLOAT32_ACTIONS: bool = true;

    fn default_params() -> BipedalWalker {
        BipedalWalker::default()
    }

    /// Any finite action: Gymnasium clips `|a|` to `[0, 1]` for the torques and costs and
    /// takes the sign for the speeds.
    fn action(raw: RawAction) -> Result<Action> {
        match raw {
            RawAction::Floats { len: 4, values } => Ok(Action { a: values, ty: Ty::F64 }),
            RawAction::Floats32 { len: 4, values } => Ok(Action { a: values, ty: Ty::F32 }),
            RawAction::Floats16 { len: 4, values } => Ok(Action { a: values, ty: Ty::F16 }),
            other => Err(Error::Action(format!("{} cannot take the action {other:?}", Self::NAME))),
        }
    }

    fn options(_v: &Value) -> Result<()> {
        Ok(())
    }

    #[inline(always)]
    fn reward_value(_p: &BipedalWalker, info: &Info, reward: f64) -> Value {
        if info.int_reward {
            Value::Int(reward as i64)
        } else {
            Value::Typed(Num::new(reward, info.ty))
        }
    }

    fn render(p: &BipedalWalker, s: &State) -> Canvas {
        crate::render::bipedal_walker::bipedal_walker_frame(p, s)
    }

    fn rendered(_p: &BipedalWalker, s: &mut State) {
        crate::render::bipedal_walker::rendered(s);
    }
}
