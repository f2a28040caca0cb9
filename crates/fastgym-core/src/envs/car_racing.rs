//! CarRacing-v3's track, as Gymnasium 1.4's `car_racing.py` generates it: the checkpoints,
//! the track points, the red-white borders, the tiles' polygons and colours (`road_poly`),
//! every draw of the generator in order (the domain randomisation's colours first), and the
//! retry of a track that does not close.
//!
//! Gymnasium computes all of this in Python floats (float64) with `math.cos`, `math.sin`,
//! `math.atan2` (the C library's, which `f64::cos`, `f64::sin`, `f64::atan2` call too),
//! NumPy's `np.sqrt`, `np.square` (a product) and `np.sign`; each expression below keeps its
//! order of operations.
//!
//! The car is `car_dynamics.py`'s: a hull of four polygons and four wheels on revolute joints
//! (motors and limits) in the core's Box2D world, and the wheels' friction forces computed
//! in float64 from the tiles under each wheel. The tiles are static sensor polygons kept
//! beside the world ([`crate::box2d::sensor`]); their begin and end contacts do what
//! Gymnasium's `FrictionDetector` does.
//!
//! The tiles' proxies and the car's share one broad phase in Gymnasium's world, kept for the
//! env's life; [`ProxyIds`] numbers them as it does (across resets too), which orders the
//! contacts one step makes. The frame is [`crate::render::car_racing`]'s.
//!
//! The car also keeps Gymnasium's skid marks (`car.particles`, made while a wheel slides),
//! which the `rgb_array` and `human` frames show (the observation never does).
//!
//! [`CarRacingEnv`] is the env in the [`Env`] shape: its observation the 96x96 frame as
//! uint8 (`(96, 96, 3)`), its `rgb_array` frame the 600x400 one, its `human` frame the
//! 1000x800 surface. `tests/envs/test_car_racing.py` plays Gymnasium's episodes beside
//! `fastgym.make`'s and compares every value.

use super::{ActionSpace, Described, Env, Field, ObsSpace, Outcome, RawAction, Value};
use crate::box2d::collision::{Polygon, Shape};
use crate::box2d::math::{v2, Aabb, Vec2};
use crate::box2d::sensor::{ProxyIds, SensorContacts, SensorEvent};
use crate::box2d::world::{BodyType, FixtureDef, RevoluteDef, World};
use crate::error::{Error, Result};
use crate::render::Canvas;
use crate::rng::Generator;

pub const SCALE: f64 = 6.0;
pub const TRACK_RAD: f64 = 900.0 / SCALE;
pub const PLAYFIELD: f64 = 2000.0 / SCALE;
pub const TRACK_DETAIL_STEP: f64 = 21.0 / SCALE;
pub const TRACK_TURN_RATE: f64 = 0.31;
pub const TRACK_WIDTH: f64 = 40.0 / SCALE;
pub const BORDER: f64 = 8.0 / SCALE;
pub const BORDER_MIN_COUNT: usize = 4;
pub const CHECKPOINTS: usize = 12;
/// The points the track walk takes at most (`no_freeze`).
pub const NO_FREEZE: usize = 2500;

/// The default colours (`_init_colors` without domain randomisation).
pub const ROAD_COLOR: [f64; 3] = [102.0, 102.0, 102.0];
pub const BG_COLOR: [f64; 3] = [102.0, 204.0, 102.0];
pub const GRASS_COLOR: [f64; 3] = [102.0, 230.0, 102.0];

/// A point of the track: `(alpha, beta, x, y)` as Gymnasium's `track` holds it.
pub type TrackPoint = [f64; 4];

/// A polygon of `road_poly`: four `(x, y)` corners and its colour.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RoadPoly {
    pub points: [[f64; 2]; 4],
    pub color: [f64; 3],
    /// The tile this polygon is (`Some(i)`: `road[i]`, whose colour the car's contacts reset
    /// to the road colour) or a border's (`None`).
    pub tile: Option<usize>,
}

/// The episode's colours: `road_color`, `bg_color`, `grass_color`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Colors {
    pub road: [f64; 3],
    pub bg: [f64; 3],
    pub grass: [f64; 3],
}

impl Default for Colors {
    fn default() -> Self {
        Colors { road: ROAD_COLOR, bg: BG_COLOR, grass: GRASS_COLOR }
    }
}

impl Colors {
    /// `_init_colors` / `_reinit_colors(True)` with domain randomisation: three draws of
    /// `uniform(0, 210, size=3)`-style fills and one `integers(3)`.
    pub fn randomized(rng: &mut Generator) -> Colors {
        let mut road = [0.0; 3];
        rng.uniform_fill(0.0, 210.0, &mut road);
        let mut bg = [0.0; 3];
        rng.uniform_fill(0.0, 210.0, &mut bg);
        let mut grass = bg;
        let idx = rng.integers(0, 3) as usize;
        grass[idx] += 20.0;
        Colors { road, bg, grass }
    }
}

/// A generated track: `track`, `road_poly` and `start_alpha`.
#[derive(Clone, Debug, PartialEq)]
pub struct Track {
    pub points: Vec<TrackPoint>,
    pub road_poly: Vec<RoadPoly>,
    pub start_alpha: f64,
}

/// Python's `np.sign` on a float: -1.0, 0.0 or 1.0 (NaN stays NaN).
#[inline]
pub(crate) fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        x
    }
}

/// Python's `seq[i]` for an index that may be negative (from the end).
#[inline]
fn wrap(i: isize, n: usize) -> usize {
    if i < 0 {
        (i + n as isize) as usize
    } else {
        i as usize
    }
}

/// One attempt of `_create_track`: the track, or `None` where Gymnasium's returns False
/// (then `reset` draws a new set of checkpoints).
// The walk indexes the track by position, with Python's wrap-round, as Gymnasium's does.
#[allow(clippy::needless_range_loop)]
pub fn create_track(rng: &mut Generator, road_color: [f64; 3]) -> Option<Track> {
    let two_pi = 2.0 * std::f64::consts::PI;
    let mut checkpoints = [(0.0f64, 0.0f64, 0.0f64); CHECKPOINTS];
    let mut start_alpha = 0.0;
    for (c, cp) in checkpoints.iter_mut().enumerate() {
        let noise = rng.uniform(0.0, two_pi * 1.0 / CHECKPOINTS as f64);
        let mut alpha = two_pi * c as f64 / CHECKPOINTS as f64 + noise;
        let mut rad = rng.uniform(TRACK_RAD / 3.0, TRACK_RAD);
        if c == 0 {
            alpha = 0.0;
            rad = 1.5 * TRACK_RAD;
        }
        if c == CHECKPOINTS - 1 {
            alpha = two_pi * c as f64 / CHECKPOINTS as f64;
            start_alpha = two_pi * (-0.5) / CHECKPOINTS as f64;
            rad = 1.5 * TRACK_RAD;
        }
        *cp = (alpha, rad * alpha.cos(), rad * alpha.sin());
    }

    // Go from one checkpoint to another.
    let (mut x, mut y, mut beta) = (1.5 * TRACK_RAD, 0.0f64, 0.0f64);
    let mut dest_i = 0usize;
    let mut laps = 0;
    let mut track: Vec<TrackPoint> = Vec::with_capacity(NO_FREEZE);
    let mut no_freeze = NO_FREEZE;
    let mut visited_other_side = false;
    loop {
        let mut alpha = y.atan2(x);
        if visited_other_side && alpha > 0.0 {
            laps += 1;
            visited_other_side = false;
        }
        if alpha < 0.0 {
            visited_other_side = true;
            alpha += two_pi;
        }
        let (dest_x, dest_y) = loop {
            let mut found = None;
            loop {
                let (dest_alpha, dx, dy) = checkpoints[dest_i % CHECKPOINTS];
                if alpha <= dest_alpha {
                    found = Some((dx, dy));
                    break;
                }
                dest_i += 1;
                if dest_i.is_multiple_of(CHECKPOINTS) {
                    break;
                }
            }
            if let Some(d) = found {
                break d;
            }
            alpha -= two_pi;
        };
        let r1x = beta.cos();
        let r1y = beta.sin();
        let p1x = -r1y;
        let p1y = r1x;
        let dest_dx = dest_x - x;
        let dest_dy = dest_y - y;
        let mut proj = r1x * dest_dx + r1y * dest_dy;
        while beta - alpha > 1.5 * std::f64::consts::PI {
            beta -= two_pi;
        }
        while beta - alpha < -1.5 * std::f64::consts::PI {
            beta += two_pi;
        }
        let prev_beta = beta;
        proj *= SCALE;
        if proj > 0.3 {
            beta -= TRACK_TURN_RATE.min((0.001 * proj).abs());
        }
        if proj < -0.3 {
            beta += TRACK_TURN_RATE.min((0.001 * proj).abs());
        }
        x += p1x * TRACK_DETAIL_STEP;
        y += p1y * TRACK_DETAIL_STEP;
        track.push([alpha, prev_beta * 0.5 + beta * 0.5, x, y]);
        if laps > 4 {
            break;
        }
        no_freeze -= 1;
        if no_freeze == 0 {
            break;
        }
    }

    // The closed loop i1..i2: the first pass through the start is ignored, the second is kept.
    let (mut i1, mut i2) = (None, None);
    let mut i = track.len();
    loop {
        i -= 1;
        if i == 0 {
            return None;
        }
        let pass_through_start = track[i][0] > start_alpha && track[i - 1][0] <= start_alpha;
        if pass_through_start && i2.is_none() {
            i2 = Some(i);
        } else if pass_through_start && i1.is_none() {
            i1 = Some(i);
            break;
        }
    }
    let (i1, i2) = (i1?, i2?);
    // `track[i1 : i2 - 1]` (empty when i2 - 1 <= i1).
    let track: Vec<TrackPoint> = if i2 - 1 > i1 { track[i1..i2 - 1].to_vec() } else { Vec::new() };
    let n = track.len();
    if n == 0 {
        // Python's `track[0]` would raise here; a walk of 2500 points never gets here.
        return None;
    }

    let first_beta = track[0][1];
    let first_perp_x = first_beta.cos();
    let first_perp_y = first_beta.sin();
    let gx = first_perp_x * (track[0][2] - track[n - 1][2]);
    let gy = first_perp_y * (track[0][3] - track[n - 1][3]);
    let well_glued_together = (gx * gx + gy * gy).sqrt();
    if well_glued_together > TRACK_DETAIL_STEP {
        return None;
    }

    // Red-white border on hard turns.
    let mut border = vec![false; n];
    for (i, b) in border.iter_mut().enumerate() {
        let mut good = true;
        let mut oneside = 0.0f64;
        for neg in 0..BORDER_MIN_COUNT {
            let beta1 = track[wrap(i as isize - neg as isize, n)][1];
            let beta2 = track[wrap(i as isize - neg as isize - 1, n)][1];
            good &= (beta1 - beta2).abs() > TRACK_TURN_RATE * 0.2;
            oneside += sign(beta1 - beta2);
        }
        good &= oneside.abs() == BORDER_MIN_COUNT as f64;
        *b = good;
    }
    for i in 0..n {
        for neg in 0..BORDER_MIN_COUNT {
            let j = wrap(i as isize - neg as isize, n);
            border[j] |= border[i];
        }
    }

    // The tiles, each followed by its border where there is one.
    let mut road_poly = Vec::with_capacity(2 * n);
    for i in 0..n {
        let c = 0.01 * (i % 3) as f64 * 255.0;
        road_poly.push(RoadPoly { points: tile_corners(&track, i), color: road_color.map(|r| r + c), tile: Some(i) });
        if border[i] {
            road_poly.push(border_poly(&track, i));
        }
    }
    Some(Track { points: track, road_poly, start_alpha })
}

/// `reset`'s loop: `_create_track` until one closes.
pub fn generate_track(rng: &mut Generator, road_color: [f64; 3]) -> Track {
    loop {
        if let Some(t) = create_track(rng, road_color) {
            return t;
        }
    }
}

// ---------------------------------------------------------------------------------------
// The car (car_dynamics.py).

pub const SIZE: f64 = 0.02;
pub const ENGINE_POWER: f64 = 100000000.0 * SIZE * SIZE;
pub const WHEEL_MOMENT_OF_INERTIA: f64 = 4000.0 * SIZE * SIZE;
pub const FRICTION_LIMIT: f64 = 1000000.0 * SIZE * SIZE;
pub const WHEEL_R: f64 = 27.0;
pub const WHEEL_W: f64 = 14.0;
pub const WHEELPOS: [(f64, f64); 4] = [(-55.0, 80.0), (55.0, 80.0), (-55.0, -82.0), (55.0, -82.0)];
pub const HULL_POLY1: [(f64, f64); 4] = [(-60.0, 130.0), (60.0, 130.0), (60.0, 110.0), (-60.0, 110.0)];
pub const HULL_POLY2: [(f64, f64); 4] = [(-15.0, 120.0), (15.0, 120.0), (20.0, 20.0), (-20.0, 20.0)];
pub const HULL_POLY3: [(f64, f64); 8] = [
    (25.0, 20.0),
    (50.0, -10.0),
    (50.0, -40.0),
    (20.0, -90.0),
    (-20.0, -90.0),
    (-50.0, -40.0),
    (-50.0, -10.0),
    (-25.0, 20.0),
];
pub const HULL_POLY4: [(f64, f64); 4] = [(-50.0, -120.0), (50.0, -120.0), (50.0, -90.0), (-50.0, -90.0)];
pub const WHEEL_POLY: [(f64, f64); 4] =
    [(-WHEEL_W, WHEEL_R), (WHEEL_W, WHEEL_R), (WHEEL_W, -WHEEL_R), (-WHEEL_W, -WHEEL_R)];
pub const FPS: f64 = 50.0;

/// The tiles a track can have here (Gymnasium's have some 220 to 370).
pub const MAX_TILES: usize = 640;
/// The broad phase's tree nodes: a leaf and a parent for each tile and each car fixture.
pub const TREE_NODES: usize = 2 * (MAX_TILES + 8);
/// The order in which a step's `SynchronizeFixtures` moves the car's proxies: the bodies
/// newest first (the wheels from the last, then the hull), each body's fixtures newest first.
const SYNC_ORDER: [usize; 8] = [7, 6, 5, 4, 3, 2, 1, 0];
// The world's storage holds whatever the car's 5 bodies and 8 fixtures make: at most 28
// contacts (a pair each), 7 in each body's list, and a step's pairs (8 moved proxies, 7
// others each) are far fewer than its pair buffer's 512.
const _: () = assert!(
    5 <= crate::box2d::world::MAX_BODIES
        && 8 <= crate::box2d::world::MAX_FIXTURES
        && 8 * 7 / 2 <= crate::box2d::world::MAX_CONTACTS
);

/// A wheel's Python attributes.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Wheel {
    pub gas: f64,
    pub brake: f64,
    pub steer: f64,
    pub phase: f64,
    pub omega: f64,
    /// How many tiles are in the wheel's `tiles` set.
    pub tiles: u16,
    /// Whether `skid_start` is set. Gymnasium's holds `w.position`, pybox2d's live view of
    /// the body's position, so the mark it starts begins where the wheel is then: only
    /// whether it is set matters.
    pub skid_start: bool,
    /// `skid_particle`: the mark the wheel is drawing, if any.
    pub skid: Option<Skid>,
}

/// The skid marks kept (`car.particles`, a `deque(maxlen=30)`), and the points a mark
/// grows to while its wheel slides.
pub const MAX_PARTICLES: usize = 30;
pub const MAX_SKID_POINTS: usize = 30;

/// A skid mark (Gymnasium's `Particle`): the wheel's positions (float32, as pybox2d gives
/// them), black, or mud-coloured when made off the road (`grass`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Particle {
    /// Which mark this is (the car's count of marks when it was made): a wheel's
    /// [`Skid`] names it.
    pub id: u32,
    pub grass: bool,
    pub points: Vec<[f32; 2]>,
}

/// A wheel's `skid_particle`, held by the mark's id, with what the wheel reads of it (its
/// `grass` and its length), which it keeps even after the deque drops the mark.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Skid {
    pub id: u32,
    pub grass: bool,
    pub len: u8,
}

/// A Box2D polygon from Python's float corners (`polygonShape(vertices=...)`: each rounded
/// to float32, then `b2PolygonShape::Set`).
fn polygon_of(points: &[[f64; 2]]) -> Polygon {
    let v: Vec<Vec2> = points.iter().map(|p| v2(p[0] as f32, p[1] as f32)).collect();
    Polygon::hull(&v)
}

fn scaled(points: &[(f64, f64)]) -> Vec<[f64; 2]> {
    points.iter().map(|&(x, y)| [x * SIZE, y * SIZE]).collect()
}

/// The car's bodies in the world: the hull, the wheels, their joints; and its skid marks.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Car {
    pub hull: u8,
    pub wheels: [u8; 4],
    pub joints: [u8; 4],
    /// The world's fixtures, in the order they were made (the hull's four, then a wheel's each).
    pub fixtures: [u16; 8],
    pub wheel: [Wheel; 4],
    /// `particles`, oldest first (at most [`MAX_PARTICLES`]).
    pub particles: Vec<Particle>,
    /// The marks made so far (the next one's id).
    pub marks: u32,
}

impl Car {
    /// `Car(world, init_angle, init_x, init_y)`.
    pub fn new(world: &mut World, init_angle: f64, init_x: f64, init_y: f64) -> Car {
        let mut car = Car::default();
        let full = "the car fits the world's storage";
        car.hull =
            world.create_body(BodyType::Dynamic, v2(init_x as f32, init_y as f32), init_angle as f32).expect(full);
        let hull_polys: [&[(f64, f64)]; 4] = [&HULL_POLY1, &HULL_POLY2, &HULL_POLY3, &HULL_POLY4];
        for (k, poly) in hull_polys.iter().enumerate() {
            let mut def = FixtureDef::new(Shape::Polygon(polygon_of(&scaled(poly))));
            def.density = 1.0;
            car.fixtures[k] = world.create_fixture(car.hull, def).expect(full);
        }
        let wheel_poly: Vec<[f64; 2]> = WHEEL_POLY.iter().map(|&(x, y)| [x * 1.0 * SIZE, y * 1.0 * SIZE]).collect();
        for (k, &(wx, wy)) in WHEELPOS.iter().enumerate() {
            let position = v2((init_x + wx * SIZE) as f32, (init_y + wy * SIZE) as f32);
            let w = world.create_body(BodyType::Dynamic, position, init_angle as f32).expect(full);
            let mut def = FixtureDef::new(Shape::Polygon(polygon_of(&wheel_poly)));
            def.density = 0.1;
            def.category_bits = 0x0020;
            def.mask_bits = 0x001;
            def.restitution = 0.0;
            car.fixtures[4 + k] = world.create_fixture(w, def).expect(full);
            car.joints[k] = world
                .create_revolute(RevoluteDef {
                    body_a: car.hull,
                    body_b: w,
                    local_anchor_a: v2((wx * SIZE) as f32, (wy * SIZE) as f32),
                    local_anchor_b: Vec2::ZERO,
                    reference_angle: 0.0,
                    lower_angle: -0.4,
                    upper_angle: 0.4,
                    max_motor_torque: (180.0 * 900.0 * SIZE * SIZE) as f32,
                    motor_speed: 0.0,
                    enable_limit: true,
                    enable_motor: true,
                })
                .expect(full);
            car.wheels[k] = w;
        }
        car
    }

    /// `gas(gas)`: rear wheel drive, rising by at most 0.1 a step.
    pub fn gas(&mut self, gas: f64) {
        let gas = gas.clamp(0.0, 1.0);
        for w in &mut self.wheel[2..4] {
            let mut diff = gas - w.gas;
            if diff > 0.1 {
                diff = 0.1;
            }
            w.gas += diff;
        }
    }

    pub fn brake(&mut self, b: f64) {
        for w in &mut self.wheel {
            w.brake = b;
        }
    }

    pub fn steer(&mut self, s: f64) {
        self.wheel[0].steer = s;
        self.wheel[1].steer = s;
    }

    /// `GetJointAngle` of wheel `k`'s joint, in float32.
    pub fn joint_angle(&self, world: &World, k: usize) -> f32 {
        let j = &world.joints[usize::from(self.joints[k])];
        let (a, b) = (&world.bodies[usize::from(j.def.body_a)], &world.bodies[usize::from(j.def.body_b)]);
        b.sweep.a - a.sweep.a - j.def.reference_angle
    }

    /// `step(dt)`: steering motors, and each wheel's engine, brake and friction force.
    pub fn step(&mut self, world: &mut World, dt: f64) {
        for k in 0..4 {
            let angle = f64::from(self.joint_angle(world, k));
            let w = &mut self.wheel[k];
            let dir = sign(w.steer - angle);
            let val = (w.steer - angle).abs();
            world.set_motor_speed(self.joints[k], (dir * (50.0 * val).min(3.0)) as f32);

            let friction_limit = if w.tiles > 0 { FRICTION_LIMIT * 1.0 } else { FRICTION_LIMIT * 0.6 };

            let body = &world.bodies[usize::from(self.wheels[k])];
            let forw = body.xf.q.mul(v2(0.0, 1.0));
            let side = body.xf.q.mul(v2(1.0, 0.0));
            let (forw, side) = ([f64::from(forw.x), f64::from(forw.y)], [f64::from(side.x), f64::from(side.y)]);
            let v = [f64::from(body.linear_velocity.x), f64::from(body.linear_velocity.y)];
            let vf = forw[0] * v[0] + forw[1] * v[1];
            let vs = side[0] * v[0] + side[1] * v[1];

            w.omega += dt * ENGINE_POWER * w.gas / WHEEL_MOMENT_OF_INERTIA / (w.omega.abs() + 5.0);
            if w.brake >= 0.9 {
                w.omega = 0.0;
            } else if w.brake > 0.0 {
                let dir = -sign(w.omega);
                let mut val = 15.0 * w.brake;
                if val.abs() > w.omega.abs() {
                    val = w.omega.abs();
                }
                w.omega += dir * val;
            }
            w.phase += w.omega * dt;

            let wheel_rad = 1.0 * WHEEL_R * SIZE;
            let vr = w.omega * wheel_rad;
            let mut f_force = -vf + vr;
            let mut p_force = -vs;
            f_force *= 205000.0 * SIZE * SIZE;
            p_force *= 205000.0 * SIZE * SIZE;
            let mut force = (f_force * f_force + p_force * p_force).sqrt();

            // Skid trace.
            let grass = w.tiles == 0;
            let at = [body.xf.p.x, body.xf.p.y];
            if force.abs() > 2.0 * friction_limit {
                match w.skid {
                    Some(ref mut skid) if skid.grass == grass && usize::from(skid.len) < MAX_SKID_POINTS => {
                        skid.len += 1;
                        if let Some(p) = self.particles.iter_mut().find(|p| p.id == skid.id) {
                            p.points.push(at);
                        }
                    }
                    _ if !w.skid_start => w.skid_start = true,
                    _ => {
                        let id = self.marks;
                        self.marks = self.marks.wrapping_add(1);
                        self.particles.push(Particle { id, grass, points: vec![at, at] });
                        if self.particles.len() > MAX_PARTICLES {
                            self.particles.remove(0);
                        }
                        w.skid = Some(Skid { id, grass, len: 2 });
                        w.skid_start = false;
                    }
                }
            } else {
                w.skid_start = false;
                w.skid = None;
            }

            if force.abs() > friction_limit {
                f_force /= force;
                p_force /= force;
                force = friction_limit;
                f_force *= force;
                p_force *= force;
            }
            w.omega -= dt * f_force * wheel_rad / WHEEL_MOMENT_OF_INERTIA;
            let fx = p_force * side[0] + f_force * forw[0];
            let fy = p_force * side[1] + f_force * forw[1];
            world.apply_force_to_center(self.wheels[k], v2(fx as f32, fy as f32));
        }
    }
}

// ---------------------------------------------------------------------------------------
// The env.

/// Gymnasium's keywords.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CarRacing {
    pub continuous: bool,
    pub domain_randomize: bool,
    pub lap_complete_percent: f64,
}

impl Default for CarRacing {
    fn default() -> Self {
        CarRacing { continuous: true, domain_randomize: false, lap_complete_percent: 0.95 }
    }
}

/// An action: `Continuous([steer, gas, brake])` in float64, or `Discrete(0..5)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Action {
    Continuous([f64; 3]),
    Discrete(u8),
}

/// An episode: the track, the world with the car, the sensor contacts and the Python
/// attributes around them.
#[derive(Clone, Debug, PartialEq)]
pub struct State {
    pub world: World,
    pub car: Car,
    pub n_tiles: usize,
    pub track: [TrackPoint; MAX_TILES],
    /// Whether tile `i` has its red-white border.
    pub border: [bool; MAX_TILES],
    /// `road_visited` of each tile.
    pub visited: [bool; MAX_TILES],
    /// Whether a contact reset tile `i`'s colour to the road colour (`tile.color[:] = ...`).
    pub recolored: [bool; MAX_TILES],
    pub tile_fat: [Aabb; MAX_TILES],
    /// The proxy ids of Gymnasium's world (tiles and car), kept from episode to episode.
    pub proxies: ProxyIds<TREE_NODES, MAX_TILES, 8>,
    /// The contacts of the car's fixtures with the tiles: as many as there are (at most
    /// the 8 fixtures times the tiles), the list growing as they are made.
    pub contacts: SensorContacts,
    pub colors: Colors,
    pub start_alpha: f64,
    pub reward: f64,
    /// The reward the step's `_render("state_pixels")` showed (before the step's `-0.1`).
    pub shown_reward: f64,
    pub prev_reward: f64,
    pub tile_visited_count: usize,
    pub t: f64,
    pub new_lap: bool,
    /// Whether the world's first step (which makes every contact) is still to come.
    pub first_step: bool,
}

impl Default for State {
    fn default() -> Self {
        State {
            world: World::default(),
            car: Car::default(),
            n_tiles: 0,
            track: [[0.0; 4]; MAX_TILES],
            border: [false; MAX_TILES],
            visited: [false; MAX_TILES],
            recolored: [false; MAX_TILES],
            tile_fat: [Aabb::default(); MAX_TILES],
            proxies: ProxyIds::default(),
            contacts: SensorContacts::default(),
            colors: Colors::default(),
            start_alpha: 0.0,
            reward: 0.0,
            shown_reward: 0.0,
            prev_reward: 0.0,
            tile_visited_count: 0,
            t: 0.0,
            new_lap: false,
            first_step: true,
        }
    }
}

/// The four corners of tile `i` (`road1_l, road1_r, road2_r, road2_l`).
pub fn tile_corners(track: &[TrackPoint], i: usize) -> [[f64; 2]; 4] {
    let n = track.len();
    let [_, beta1, x1, y1] = track[i];
    let [_, beta2, x2, y2] = track[wrap(i as isize - 1, n)];
    let (c1, s1, c2, s2) = (beta1.cos(), beta1.sin(), beta2.cos(), beta2.sin());
    [
        [x1 - TRACK_WIDTH * c1, y1 - TRACK_WIDTH * s1],
        [x1 + TRACK_WIDTH * c1, y1 + TRACK_WIDTH * s1],
        [x2 + TRACK_WIDTH * c2, y2 + TRACK_WIDTH * s2],
        [x2 - TRACK_WIDTH * c2, y2 - TRACK_WIDTH * s2],
    ]
}

/// What a step reports besides the observation: Gymnasium's `info["lap_finished"]` (set
/// when the episode terminates), and whether the reward is the int `-100`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Info {
    pub lap_finished: Option<bool>,
    pub int_reward: bool,
}

impl State {
    pub fn track(&self) -> &[TrackPoint] {
        &self.track[..self.n_tiles]
    }

    /// Tile `i`'s sensor polygon.
    pub fn tile_polygon(&self, i: usize) -> Polygon {
        polygon_of(&tile_corners(self.track(), i))
    }

    /// The `road_poly` list, its polygons made as they are asked for: each tile (its colour
    /// the road's once a contact touched it), and after it its border where it has one.
    pub fn road_polys(&self) -> impl Iterator<Item = RoadPoly> + '_ {
        let track = self.track();
        (0..track.len()).flat_map(move |i| {
            let c = 0.01 * (i % 3) as f64 * 255.0;
            let color = if self.recolored[i] { self.colors.road } else { self.colors.road.map(|r| r + c) };
            let tile = RoadPoly { points: tile_corners(track, i), color, tile: Some(i) };
            std::iter::once(tile).chain(self.border[i].then(|| border_poly(track, i)))
        })
    }

    /// The world's first step and `Collide` of the sensors, before `World::step`.
    fn sensors_before_step(&mut self, lap_complete_percent: f64) {
        let n = self.n_tiles;
        if self.first_step {
            self.first_step = false;
            let moved = [true; 8];
            self.contacts.find_new(&self.world, &self.car.fixtures, &moved, &self.tile_fat[..n], &self.proxies);
        }
        let mut contacts = std::mem::take(&mut self.contacts);
        let mut events: Vec<SensorEvent> = Vec::new();
        contacts.collide(&self.world, &self.tile_fat[..n], |i| self.tile_polygon(usize::from(i)), |e| events.push(e));
        self.contacts = contacts;
        for e in events {
            self.on_contact(e, lap_complete_percent);
        }
    }

    /// `FrictionDetector._contact`.
    fn on_contact(&mut self, e: SensorEvent, lap_complete_percent: f64) {
        let tile = usize::from(e.sensor);
        self.recolored[tile] = true;
        let Some(k) = self.car.fixtures[4..].iter().position(|&f| f == e.fixture) else {
            return; // the hull's fixtures: no `tiles` attribute
        };
        let n = self.n_tiles;
        let w = &mut self.car.wheel[k];
        if e.begin {
            w.tiles += 1;
            if !self.visited[tile] {
                self.visited[tile] = true;
                self.reward += 1000.0 / n as f64;
                self.tile_visited_count += 1;
                if tile == 0 && self.tile_visited_count as f64 / n as f64 > lap_complete_percent {
                    self.new_lap = true;
                }
            }
        } else {
            w.tiles -= 1;
        }
    }
}

/// Tile `i`'s red-white border polygon and colour.
fn border_poly(track: &[TrackPoint], i: usize) -> RoadPoly {
    let n = track.len();
    let [_, beta1, x1, y1] = track[i];
    let [_, beta2, x2, y2] = track[wrap(i as isize - 1, n)];
    let (c1, s1, c2, s2) = (beta1.cos(), beta1.sin(), beta2.cos(), beta2.sin());
    let side = sign(beta2 - beta1);
    let wb = TRACK_WIDTH + BORDER;
    let b1_l = [x1 + side * TRACK_WIDTH * c1, y1 + side * TRACK_WIDTH * s1];
    let b1_r = [x1 + side * wb * c1, y1 + side * wb * s1];
    let b2_l = [x2 + side * TRACK_WIDTH * c2, y2 + side * TRACK_WIDTH * s2];
    let b2_r = [x2 + side * wb * c2, y2 + side * wb * s2];
    let color = if i.is_multiple_of(2) { [255.0, 255.0, 255.0] } else { [255.0, 0.0, 0.0] };
    RoadPoly { points: [b1_l, b1_r, b2_r, b2_l], color, tile: None }
}

impl CarRacing {
    /// Gymnasium's checks of its keywords.
    pub fn check(&self) -> Result<()> {
        if !self.lap_complete_percent.is_finite() {
            return Err(Error::Value(format!(
                "lap_complete_percent={}: expected a finite fraction of the track",
                self.lap_complete_percent
            )));
        }
        Ok(())
    }

    /// `reset()` after the episode `previous` (None: the env's first): `_destroy()` (the
    /// tiles, then the hull and the wheels leave the broad phase), colours, track (with its
    /// retries), car, and the first step (no action).
    pub fn build(&self, rng: &mut Generator, randomize: bool, previous: Option<&State>) -> Result<State> {
        let mut proxies = ProxyIds::default();
        let mut colors = Colors::default();
        if let Some(p) = previous {
            proxies = p.proxies;
            colors = p.colors;
            if p.n_tiles > 0 {
                for i in 0..p.n_tiles {
                    proxies.destroy_sensor(i);
                }
                for k in [3, 2, 1, 0, 4, 5, 6, 7] {
                    proxies.destroy_fixture(k);
                }
            }
        }
        if self.domain_randomize && randomize {
            colors = Colors::randomized(rng);
        }
        let track = generate_track(rng, colors.road);
        self.start(State { colors, proxies, ..State::default() }, &track)
    }

    /// The episode on `track` from `s` (its colours and proxies): the tiles, the car at
    /// the first point, and the first step.
    fn start(&self, mut s: State, track: &Track) -> Result<State> {
        let n = track.points.len();
        if n > MAX_TILES {
            return Err(Error::Value(format!(
                "this seed's track has {n} tiles, more than the {MAX_TILES} fastgym's CarRacing holds"
            )));
        }
        s.n_tiles = n;
        s.track[..n].copy_from_slice(&track.points);
        s.start_alpha = track.start_alpha;
        let mut i = 0;
        for p in &track.road_poly {
            match p.tile {
                Some(t) => i = t,
                None => s.border[i] = true,
            }
        }
        for i in 0..n {
            s.tile_fat[i] = s.proxies.create_sensor(i, &s.tile_polygon(i));
        }
        let [_, beta, x, y] = s.track[0];
        s.world = World::new(Vec2::ZERO);
        s.car = Car::new(&mut s.world, beta, x, y);
        for k in 0..8 {
            s.proxies.create_fixture(k, &s.world, s.car.fixtures[k]);
        }
        self.step(&mut s, None);
        Ok(s)
    }

    /// Gymnasium's `step(action)` (`None`: the step `reset` takes): the reward and the info.
    pub fn step(&self, s: &mut State, action: Option<Action>) -> (f64, bool, Info) {
        match action {
            Some(Action::Continuous(a)) => {
                s.car.steer(-a[0]);
                s.car.gas(a[1]);
                s.car.brake(a[2]);
            }
            Some(Action::Discrete(a)) => {
                let b = |x: bool| if x { 1.0 } else { 0.0 };
                s.car.steer(-0.6 * b(a == 1) + 0.6 * b(a == 2));
                s.car.gas(0.2 * b(a == 3));
                s.car.brake(0.8 * b(a == 4));
            }
            None => {}
        }
        s.car.step(&mut s.world, 1.0 / FPS);
        s.sensors_before_step(self.lap_complete_percent);
        // The world holds the car alone (the tiles are beside it), whose 8 fixtures cannot
        // fill its storage (the assertion beside `SYNC_ORDER`): the step cannot fail.
        let stepped = s.world.step((1.0 / FPS) as f32, 6 * 30, 2 * 30);
        debug_assert!(stepped.is_ok(), "the car's world is full: {stepped:?}");
        let mut moved = [false; 8];
        for k in SYNC_ORDER {
            moved[k] = s.proxies.synchronize(k, &s.world, s.car.fixtures[k]);
        }
        let n = s.n_tiles;
        s.contacts.find_new(&s.world, &s.car.fixtures, &moved, &s.tile_fat[..n], &s.proxies);
        s.t += 1.0 / FPS;
        s.shown_reward = s.reward;

        let mut info = Info::default();
        let mut step_reward = 0.0;
        let mut terminated = false;
        if action.is_some() {
            s.reward -= 0.1;
            step_reward = s.reward - s.prev_reward;
            s.prev_reward = s.reward;
            if s.tile_visited_count == n || s.new_lap {
                terminated = true;
                info.lap_finished = Some(true);
            }
            let p = s.world.bodies[usize::from(s.car.hull)].xf.p;
            let (x, y) = (f64::from(p.x), f64::from(p.y));
            if x.abs() > PLAYFIELD || y.abs() > PLAYFIELD {
                terminated = true;
                info.lap_finished = Some(false);
                step_reward = -100.0;
                info.int_reward = true;
            }
        }
        (step_reward, terminated, info)
    }
}

// The env in the generic bindings' shape.

crate::box2d::snapshot::words_struct! {
    Wheel { gas, brake, steer, phase, omega, tiles, skid_start, skid };
    Skid { id, grass, len };
    Particle { id, grass, points };
    Car { hull, wheels, joints, fixtures, wheel, particles, marks };
    Colors { road, bg, grass };
}

crate::box2d::snapshot::words_struct! {
    State {
        world, car, n_tiles, track, border, visited, recolored, tile_fat, proxies, contacts, colors, start_alpha,
        reward, shown_reward, prev_reward, tile_visited_count, t, new_lap, first_step,
    } where State::fits
}

impl State {
    /// Whether the tile count and the car's ids fit their storage (a snapshot read back).
    fn fits(&self) -> bool {
        let bodies = std::iter::once(self.car.hull).chain(self.car.wheels);
        self.n_tiles <= MAX_TILES
            && self.tile_visited_count <= self.n_tiles
            && bodies.into_iter().all(|b| usize::from(b) < crate::box2d::world::MAX_BODIES)
            && self.car.particles.len() <= MAX_PARTICLES
            && self.car.particles.iter().all(|p| (2..=MAX_SKID_POINTS).contains(&p.points.len()))
            && self.contacts.as_slice().iter().all(|c| usize::from(c.sensor) < self.n_tiles)
    }
}

/// The options of an explicit reset: Gymnasium's `options["randomize"]` (read only with
/// `domain_randomize`), as whether to keep the last episode's colours.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ResetOptions {
    pub keep_colors: bool,
}

/// CarRacing-v3 as an [`Env`]: `CarRacingEnv<true>` with `Box(3)` actions (steer, gas,
/// brake), `CarRacingEnv<false>` (`continuous=False`) with `Discrete(5)`; the observation is
/// the 96x96 frame (`state_pixels`), uint8, row by row.
pub struct CarRacingEnv<const CONTINUOUS: bool>;

/// The observation's length: 96 rows of 96 RGB pixels.
pub const OBS_LEN: usize = crate::render::car_racing::STATE_H * crate::render::car_racing::STATE_W * 3;

impl<const CONTINUOUS: bool> Env for CarRacingEnv<CONTINUOUS> {
    type Params = CarRacing;
    type State = State;
    type Action = Action;
    type Obs = u8;
    type Info = Info;
    type Options = ResetOptions;
    const OBS_LEN: usize = OBS_LEN;
    /// A step draws the frame (milliseconds): a batch of two is worth splitting, one
    /// sub-env at a time to whichever thread is free.
    const PARALLEL_CHUNK: usize = 1;
    const PARALLEL_PART: Option<usize> = Some(1);

    fn reset(p: &CarRacing, rng: &mut Generator, o: &ResetOptions) -> Result<(State, Info)> {
        Self::reset_after(p, None, rng, o)
    }

    /// Gymnasium keeps one world for the env's life: the new episode's proxies take the
    /// nodes the last one's freed, and `randomize=False` keeps its colours.
    fn reset_after(
        p: &CarRacing,
        previous: Option<&State>,
        rng: &mut Generator,
        o: &ResetOptions,
    ) -> Result<(State, Info)> {
        p.check()?;
        Ok((p.build(rng, !o.keep_colors, previous)?, Info::default()))
    }

    fn step(p: &CarRacing, state: &mut State, action: Action, _rng: &mut Generator) -> (Outcome, Info) {
        let (reward, terminated, info) = p.step(state, Some(action));
        (Outcome { reward, terminated, truncated: false }, info)
    }

    fn write_obs(_p: &CarRacing, state: &State, out: &mut [u8]) {
        crate::render::car_racing::write_state_pixels(state, out);
    }
}

/// The whole state as a hex string of words (the state field `snapshot`).
fn snapshot_value(s: &State) -> Value {
    Value::Str(crate::box2d::snapshot::to_snapshot(s))
}

fn set_snapshot(s: &mut State, v: &Value) -> Result<()> {
    *s = crate::box2d::snapshot::from_snapshot(v, "CarRacing")?;
    Ok(())
}

/// A state field's getter.
type Getter = fn(&State) -> Value;

/// The read-only views of the state beside `snapshot`: Gymnasium's attributes of the same
/// names (`track` as its `[alpha, beta, x, y]` rows).
const VIEWS: [(&str, Getter); 6] = [
    ("reward", |s| Value::Float(s.reward)),
    ("prev_reward", |s| Value::Float(s.prev_reward)),
    ("tile_visited_count", |s| Value::Int(s.tile_visited_count as i64)),
    ("t", |s| Value::Float(s.t)),
    ("new_lap", |s| Value::Bool(s.new_lap)),
    ("track", |s| Value::List(s.track().iter().map(|p| Value::floats(p)).collect())),
];

/// The setter of view `K` ([`crate::box2d::snapshot::keep_view`]).
fn set_view<const K: usize>(s: &mut State, v: &Value) -> Result<()> {
    let (name, get) = VIEWS[K];
    crate::box2d::snapshot::keep_view(s, v, name, get)
}

/// `info["lap_finished"]`, absent (None) until the episode terminates.
fn lap_finished_value(i: &Info) -> Value {
    i.lap_finished.map_or(Value::None, Value::Bool)
}

impl<const CONTINUOUS: bool> Described for CarRacingEnv<CONTINUOUS> {
    const NAME: &'static str = if CONTINUOUS { "CarRacing" } else { "CarRacingDiscrete" };
    const PARAMS: &'static [Field<CarRacing>] = &[
        crate::bool_field!(CarRacing, "domain_randomize", domain_randomize),
        crate::checked_float_field!(CarRacing, "lap_complete_percent", lap_complete_percent),
    ];
    const STATE: &'static [Field<State>] = &[
        Field { name: "snapshot", get: snapshot_value, set: set_snapshot },
        Field { name: VIEWS[0].0, get: VIEWS[0].1, set: set_view::<0> },
        Field { name: VIEWS[1].0, get: VIEWS[1].1, set: set_view::<1> },
        Field { name: VIEWS[2].0, get: VIEWS[2].1, set: set_view::<2> },
        Field { name: VIEWS[3].0, get: VIEWS[3].1, set: set_view::<3> },
        Field { name: VIEWS[4].0, get: VIEWS[4].1, set: set_view::<4> },
        Field { name: VIEWS[5].0, get: VIEWS[5].1, set: set_view::<5> },
    ];
    const INFO: &'static [Field<Info>] =
        &[Field { name: "lap_finished", get: lap_finished_value, set: super::describe::read_only }];
    /// Gymnasium's discrete step checks `action_space.contains(action)`.
    const ACTIONS: ActionSpace =
        if CONTINUOUS { ActionSpace::Floats { len: 3 } } else { ActionSpace::Discrete { n: 5, strict: true } };
    const OBS: ObsSpace =
        ObsSpace::Image { height: crate::render::car_racing::STATE_H, width: crate::render::car_racing::STATE_W };
    const STEP_DRAWS: bool = false;

    fn default_params() -> CarRacing {
        CarRacing { continuous: CONTINUOUS, ..CarRacing::default() }
    }

    /// Gymnasium's `action.astype(np.float64)`, unclipped (the car clips gas and brake).
    fn action(raw: RawAction) -> Result<Action> {
        match raw {
            RawAction::Floats { len: 3, values } if CONTINUOUS => {
                Ok(Action::Continuous([values[0], values[1], values[2]]))
            }
            RawAction::Discrete { value, .. } if !CONTINUOUS && value < 5 => Ok(Action::Discrete(value as u8)),
            other => Err(Error::Action(format!("{} cannot take the action {other:?}", Self::NAME))),
        }
    }

    /// `{"randomize": bool}` as the Python class reads it: `Value::Bool(false)` keeps the
    /// colours, anything else (None included) draws new ones.
    fn options(v: &Value) -> Result<ResetOptions> {
        Ok(ResetOptions { keep_colors: *v == Value::Bool(false) })
    }

    #[inline(always)]
    fn reward_value(_p: &CarRacing, info: &Info, reward: f64) -> Value {
        if info.int_reward {
            Value::Int(reward as i64)
        } else {
            Value::Float(reward)
        }
    }

    fn check_state(_p: &CarRacing, s: &State) -> Result<()> {
        if s.fits() {
            Ok(())
        } else {
            Err(Error::Value("not a CarRacing state".into()))
        }
    }

    fn render(_p: &CarRacing, s: &State) -> Canvas {
        crate::render::car_racing::rgb_array(s)
    }

    /// `render()` in `state_pixels` mode: the 96x96 frame showing the reward after the step
    /// (the observation shows it before the step's -0.1); in `human` mode the 1000x800
    /// surface Gymnasium's window shows.
    fn render_mode(_p: &CarRacing, s: &State, mode: &str) -> Option<Canvas> {
        match mode {
            "state_pixels" => Some(crate::render::car_racing::state_pixels_now(s)),
            "human" => Some(crate::render::car_racing::human(s)),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::box2d::math::test_overlap;

    #[test]
    fn a_track_closes_and_every_tile_has_its_polygon() {
        let mut rng = Generator::from_seed(0);
        let t = generate_track(&mut rng, ROAD_COLOR);
        let tiles = t.road_poly.iter().filter(|p| p.tile.is_some()).count();
        assert_eq!(tiles, t.points.len());
        assert!(t.points.len() > 100);
    }

    #[test]
    fn a_snapshot_reads_back_and_the_copy_steps_as_the_original() {
        let p = CarRacing::default();
        let mut rng = Generator::from_seed(3);
        let (mut s, _) = CarRacingEnv::<true>::reset(&p, &mut rng, &ResetOptions::default()).expect("a track");
        for _ in 0..30 {
            p.step(&mut s, Some(Action::Continuous([0.3, 0.5, 0.0])));
        }
        let words = crate::box2d::snapshot::to_words(&s);
        let mut copy: State = crate::box2d::snapshot::from_words(&words).expect("the snapshot reads back");
        assert_eq!(copy, s);
        for _ in 0..30 {
            let a = Some(Action::Continuous([-0.5, 0.2, 0.1]));
            assert_eq!(p.step(&mut copy, a), p.step(&mut s, a));
        }
        assert_eq!(copy, s);
        assert!(crate::box2d::snapshot::from_words::<State>(&words[1..]).is_none());
    }

    /// A track whose tiles all lie under the car: `[M, A, B, A, B, ...]` (tile `i` spans
    /// points `i - 1` and `i`), the car at M between A and B, 3 m ahead and behind.
    fn piled_track(pairs: usize) -> Track {
        let mut points = vec![[0.0, 0.0, 0.0, 0.0]];
        for _ in 0..pairs {
            points.extend([[0.0, 0.0, 0.0, 3.0], [0.0, 0.0, 0.0, -3.0]]);
        }
        let road_poly =
            (0..points.len()).map(|i| RoadPoly { points: tile_corners(&points, i), color: ROAD_COLOR, tile: Some(i) });
        Track { road_poly: road_poly.collect(), points, start_alpha: 0.0 }
    }

    #[test]
    fn a_car_over_hundreds_of_tiles_keeps_every_contact_and_its_snapshot() {
        let p = CarRacing::default();
        let track = piled_track(20);
        let n = track.points.len();
        let mut s = p.start(State::default(), &track).expect("41 tiles fit");
        // Every pair of a car fixture and a tile whose fat boxes overlap has its contact:
        // far more than the 256 the list once held.
        let overlapping = |s: &State| {
            let boxes = s.car.fixtures.map(|f| s.world.fat_box(f));
            let pairs = s.tile_fat[..n].iter().map(|t| boxes.iter().filter(|b| test_overlap(b, t)).count());
            pairs.sum::<usize>()
        };
        assert!(overlapping(&s) >= 8 * (n - 2), "{}", overlapping(&s));
        assert_eq!(s.contacts.as_slice().len(), overlapping(&s));
        for _ in 0..5 {
            p.step(&mut s, Some(Action::Continuous([0.0, 0.0, 1.0])));
        }
        assert_eq!(s.contacts.as_slice().len(), overlapping(&s));
        // Each wheel is over the n - 2 whole tiles and one of the two half ones.
        assert!(s.car.wheel.iter().all(|w| usize::from(w.tiles) == n - 1));
        assert_eq!(s.tile_visited_count, n);
        // The snapshot holds the contacts made (three words each), and its copy steps on
        // as the original.
        let words = crate::box2d::snapshot::to_words(&s);
        let mut fewer = s.clone();
        fewer.contacts = SensorContacts::default();
        let without = crate::box2d::snapshot::to_words(&fewer).len();
        assert_eq!(words.len(), without + 3 * s.contacts.as_slice().len());
        let mut copy: State = crate::box2d::snapshot::from_words(&words).expect("the snapshot reads back");
        assert_eq!(copy, s);
        for _ in 0..20 {
            let a = Some(Action::Continuous([0.8, 1.0, 0.0]));
            assert_eq!(p.step(&mut copy, a), p.step(&mut s, a));
        }
        assert_eq!(copy, s);
    }

    #[test]
    fn the_observation_is_the_96x96_frame_and_actions_are_checked_against_the_space() {
        let p = CarRacing::default();
        let mut rng = Generator::from_seed(0);
        let (s, _) = CarRacingEnv::<true>::reset(&p, &mut rng, &ResetOptions::default()).expect("a track");
        let mut obs = vec![0u8; OBS_LEN];
        CarRacingEnv::<true>::write_obs(&p, &s, &mut obs);
        assert_eq!(obs, crate::render::car_racing::state_pixels(&s).pixels);
        assert!(
            CarRacingEnv::<true>::action(RawAction::Discrete { value: 1, unsigned_bytes: None, numpy: false }).is_err()
        );
        assert!(CarRacingEnv::<false>::action(RawAction::Discrete { value: 5, unsigned_bytes: None, numpy: false })
            .is_err());
        assert_eq!(
            CarRacingEnv::<false>::action(RawAction::Discrete { value: 4, unsigned_bytes: None, numpy: false }),
            Ok(Action::Discrete(4))
        );
    }
}
