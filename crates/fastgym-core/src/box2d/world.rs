//! Box2D 2.3's world as pybox2d 2.3.10 runs it, in fixed-size storage (so that a world is
//! `Copy`, as the envs' states are): bodies, fixtures, the broad phase's pairs, contacts,
//! islands, the contact solver, revolute joints and continuous collision (time of impact).
//!
//! What is kept exactly as Box2D has it, because the results depend on it: the order of the
//! body, contact and joint lists (each new one first), the order of every fixture's and
//! body's contact edges, proxy ids as `b2DynamicTree` hands out its nodes (the tree is
//! kept node for node, free list, costs and rotations included: [`super::tree`]), the
//! broad phase's sorted pair order, and every float32 operation. The tree is not queried:
//! the pairs it would find are exactly the overlapping fat boxes, found by testing them all.
//! Bodies are destroyed as `b2World::DestroyBody` destroys them (joints, contacts with
//! their `EndContact`, fixtures and proxies, in Box2D's order), so one world can serve
//! many episodes as Gymnasium's does.
//!
//! The storage's sizes are the type's parameters; `World` with the defaults is LunarLander's.
//!
//! Not ported (the envs do not use them): destroying a fixture or a joint alone, the
//! filtering flag a destroyed joint sets on its bodies' contacts, sensors, kinematic
//! bodies, bullets, chain shapes, ghost vertices, polygon-circle contacts, and joints other
//! than revolute.

use super::collision::*;
use super::math::*;
use super::tree::Tree;

pub const MAX_BODIES: usize = 8;
pub const MAX_FIXTURES: usize = 20;
pub const MAX_CONTACTS: usize = 48;
pub const MAX_JOINTS: usize = 4;
pub const MAX_PROXIES: usize = 2 * MAX_FIXTURES;

/// The broad phase's pair buffer (pairs of two static bodies are not buffered).
const PAIR_CAPACITY: usize = 512;
const MAX_SUB_STEPS: u32 = 8;
/// `b2_maxTOIContacts`.
const MAX_TOI_CONTACTS: usize = 32;
const VELOCITY_THRESHOLD: f32 = 1.0;
const MAX_LINEAR_CORRECTION: f32 = 0.2;
const MAX_ANGULAR_CORRECTION: f32 = 8.0 / 180.0 * PI;
const MAX_TRANSLATION: f32 = 2.0;
const MAX_TRANSLATION_SQUARED: f32 = MAX_TRANSLATION * MAX_TRANSLATION;
const MAX_ROTATION: f32 = 0.5 * PI;
const MAX_ROTATION_SQUARED: f32 = MAX_ROTATION * MAX_ROTATION;
const BAUMGARTE: f32 = 0.2;
const TOI_BAUMGARTE: f32 = 0.75;
const TIME_TO_SLEEP: f32 = 0.5;
const LINEAR_SLEEP_TOLERANCE: f32 = 0.01;
const ANGULAR_SLEEP_TOLERANCE: f32 = 2.0 / 180.0 * PI;

/// A small list of ids, newest first where Box2D prepends.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct List<const N: usize> {
    len: u16,
    items: [u16; N],
}

impl<const N: usize> Default for List<N> {
    fn default() -> Self {
        List { len: 0, items: [0; N] }
    }
}

impl<const N: usize> List<N> {
    #[inline(always)]
    pub fn as_slice(&self) -> &[u16] {
        &self.items[..usize::from(self.len)]
    }

    #[inline(always)]
    pub fn len(&self) -> usize {
        usize::from(self.len)
    }

    #[inline(always)]
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Prepends `v` (false when full).
    fn push_front(&mut self, v: u16) -> bool {
        let n = self.len();
        if n == N {
            return false;
        }
        self.items.copy_within(0..n, 1);
        self.items[0] = v;
        self.len += 1;
        true
    }

    fn push_back(&mut self, v: u16) -> bool {
        let n = self.len();
        if n == N {
            return false;
        }
        self.items[n] = v;
        self.len += 1;
        true
    }

    fn remove(&mut self, v: u16) {
        let n = self.len();
        if let Some(i) = self.items[..n].iter().position(|&x| x == v) {
            self.items.copy_within(i + 1..n, i);
            self.len -= 1;
        }
    }

    fn clear(&mut self) {
        self.len = 0;
    }
}

/// `b2BodyType`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum BodyType {
    #[default]
    Static,
    Dynamic,
}

/// `b2Body`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Body {
    pub kind: BodyType,
    pub awake: bool,
    pub island: bool,
    pub xf: Transform,
    pub sweep: Sweep,
    pub linear_velocity: Vec2,
    pub angular_velocity: f32,
    pub force: Vec2,
    pub torque: f32,
    pub sleep_time: f32,
    pub mass: f32,
    pub inv_mass: f32,
    pub inertia: f32,
    pub inv_i: f32,
    island_index: usize,
    pub fixtures: List<MAX_FIXTURES>,
    contacts: List<MAX_CONTACTS>,
    joints: List<MAX_JOINTS>,
    pub used: bool,
}

/// `b2FixtureDef`'s settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FixtureDef {
    pub shape: Shape,
    pub density: f32,
    pub friction: f32,
    pub restitution: f32,
    pub category_bits: u16,
    pub mask_bits: u16,
}

impl FixtureDef {
    /// Box2D's defaults (friction 0.2, category 1, mask 0xFFFF) for `shape`.
    pub fn new(shape: Shape) -> FixtureDef {
        FixtureDef { shape, density: 0.0, friction: 0.2, restitution: 0.0, category_bits: 1, mask_bits: 0xFFFF }
    }
}

/// `b2Fixture`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fixture {
    pub def: FixtureDef,
    pub body: u8,
    proxy: u16,
    /// Whether the slot holds a fixture (a destroyed body's are freed).
    pub used: bool,
}

const TOUCHING: u8 = 1;
const ENABLED: u8 = 2;
const ISLAND: u8 = 4;
const TOI: u8 = 8;

/// `b2Contact` (fixture A is the edge).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Contact {
    pub fixture_a: u16,
    pub fixture_b: u16,
    flags: u8,
    pub manifold: Manifold,
    friction: f32,
    restitution: f32,
    toi_count: u32,
    toi: f32,
}

impl Contact {
    #[inline(always)]
    pub fn touching(&self) -> bool {
        self.flags & TOUCHING != 0
    }
}

/// A contact listener's call, recorded in order: `BeginContact` (true) or `EndContact`, with
/// the bodies of fixtures A and B.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ContactEvent {
    pub begin: bool,
    pub body_a: u8,
    pub body_b: u8,
}

/// `b2RevoluteJointDef`'s settings.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RevoluteDef {
    pub body_a: u8,
    pub body_b: u8,
    pub local_anchor_a: Vec2,
    pub local_anchor_b: Vec2,
    pub reference_angle: f32,
    pub lower_angle: f32,
    pub upper_angle: f32,
    pub max_motor_torque: f32,
    pub motor_speed: f32,
    pub enable_limit: bool,
    pub enable_motor: bool,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
enum LimitState {
    #[default]
    Inactive,
    AtLower,
    AtUpper,
    Equal,
}

/// `b2RevoluteJoint`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Revolute {
    pub def: RevoluteDef,
    impulse: Vec3,
    motor_impulse: f32,
    limit_state: LimitState,
    island: bool,
    index_a: usize,
    index_b: usize,
    r_a: Vec2,
    r_b: Vec2,
    local_center_a: Vec2,
    local_center_b: Vec2,
    inv_mass_a: f32,
    inv_mass_b: f32,
    inv_i_a: f32,
    inv_i_b: f32,
    mass: Mat33,
    motor_mass: f32,
}

#[derive(Clone, Copy, Debug, Default)]
struct TimeStep {
    dt: f32,
    inv_dt: f32,
    dt_ratio: f32,
    velocity_iterations: u32,
    position_iterations: u32,
    warm_starting: bool,
}

#[derive(Clone, Copy, Debug, Default)]
struct Position {
    c: Vec2,
    a: f32,
}

#[derive(Clone, Copy, Debug, Default)]
struct Velocity {
    v: Vec2,
    w: f32,
}

/// Why a world refused to grow: its fixed storage is full.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Full(pub &'static str);

/// `b2World`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct World<
    const NB: usize = MAX_BODIES,
    const NF: usize = MAX_FIXTURES,
    const NC: usize = MAX_CONTACTS,
    const NJ: usize = MAX_JOINTS,
    const NP: usize = MAX_PROXIES,
> {
    pub gravity: Vec2,
    pub bodies: [Body; NB],
    body_list: List<NB>,
    pub fixtures: [Fixture; NF],
    fixture_count: usize,
    pub contacts: [Contact; NC],
    contact_used: [bool; NC],
    contact_list: List<NC>,
    pub joints: [Revolute; NJ],
    joint_list: List<NJ>,
    /// The broad phase's `b2DynamicTree` (node ids are proxy ids).
    tree: Tree<NP>,
    move_buffer: List<NP>,
    new_fixture: bool,
    inv_dt0: f32,
    step_complete: bool,
    /// The listener's calls of the last step, in order.
    pub events: [Option<ContactEvent>; 32],
    event_count: usize,
    /// Whether the event log overflowed (the caller then refuses the step).
    pub events_overflowed: bool,
}

impl<const NB: usize, const NF: usize, const NC: usize, const NJ: usize, const NP: usize> Default
    for World<NB, NF, NC, NJ, NP>
{
    fn default() -> Self {
        World::new(Vec2::ZERO)
    }
}

impl<const NB: usize, const NF: usize, const NC: usize, const NJ: usize, const NP: usize> World<NB, NF, NC, NJ, NP> {
    pub fn new(gravity: Vec2) -> Self {
        World {
            gravity,
            bodies: [Body::default(); NB],
            body_list: List::default(),
            fixtures: [Fixture { def: FixtureDef::new(Shape::default()), body: 0, proxy: 0, used: false }; NF],
            fixture_count: 0,
            contacts: [Contact::default(); NC],
            contact_used: [false; NC],
            contact_list: List::default(),
            joints: [Revolute::default(); NJ],
            joint_list: List::default(),
            tree: Tree::default(),
            move_buffer: List::default(),
            new_fixture: false,
            inv_dt0: 0.0,
            step_complete: true,
            events: [None; 32],
            event_count: 0,
            events_overflowed: false,
        }
    }

    /// The fixture slots used so far (`fixtures[..fixture_count()]`; those of destroyed
    /// bodies are not [`Fixture::used`]).
    pub fn fixture_count(&self) -> usize {
        self.fixture_count
    }

    /// The broad phase's fat box of fixture `f` (it holds the fixture's shape where its body
    /// is now: Box2D's tree keeps it so).
    #[inline(always)]
    pub(crate) fn fat_aabb(&self, f: usize) -> &Aabb {
        &self.tree.nodes[usize::from(self.fixtures[f].proxy)].aabb
    }

    /// The bodies, newest first (`b2World::GetBodyList`'s order).
    pub fn body_list(&self) -> &[u16] {
        self.body_list.as_slice()
    }

    /// The listener's calls of the last [`World::step`].
    pub fn events(&self) -> impl Iterator<Item = ContactEvent> + '_ {
        self.events[..self.event_count].iter().flatten().copied()
    }

    fn record(&mut self, begin: bool, contact: usize) {
        let c = &self.contacts[contact];
        let event = ContactEvent {
            begin,
            body_a: self.fixtures[usize::from(c.fixture_a)].body,
            body_b: self.fixtures[usize::from(c.fixture_b)].body,
        };
        if self.event_count < self.events.len() {
            self.events[self.event_count] = Some(event);
            self.event_count += 1;
        } else {
            self.events_overflowed = true;
        }
    }

    /// `CreateBody` with a dynamic or static body at `position`, `angle` (awake, sleep allowed).
    pub fn create_body(&mut self, kind: BodyType, position: Vec2, angle: f32) -> Result<u8, Full> {
        let id = self.bodies.iter().position(|b| !b.used).ok_or(Full("bodies"))?;
        let q = Rot::new(angle);
        let dynamic = kind == BodyType::Dynamic;
        self.bodies[id] = Body {
            kind,
            awake: true,
            xf: Transform { p: position, q },
            sweep: Sweep { local_center: Vec2::ZERO, c0: position, c: position, a0: angle, a: angle, alpha0: 0.0 },
            mass: if dynamic { 1.0 } else { 0.0 },
            inv_mass: if dynamic { 1.0 } else { 0.0 },
            used: true,
            ..Default::default()
        };
        self.body_list.push_front(id as u16);
        Ok(id as u8)
    }

    /// `b2Body::CreateFixture`.
    pub fn create_fixture(&mut self, body: u8, def: FixtureDef) -> Result<u16, Full> {
        let id = self.fixtures.iter().position(|f| !f.used).ok_or(Full("fixtures"))?;
        if !self.tree.has_room(1) {
            return Err(Full("tree nodes"));
        }
        self.fixture_count = self.fixture_count.max(id + 1);
        let b = usize::from(body);
        let aabb = def.shape.compute_aabb(&self.bodies[b].xf);
        let proxy = self.tree.create_proxy(&aabb, id as u16);
        self.buffer_move(proxy);
        self.fixtures[id] = Fixture { def, body, proxy, used: true };
        self.bodies[b].fixtures.push_front(id as u16);
        if def.density > 0.0 {
            self.reset_mass_data(b);
        }
        self.new_fixture = true;
        Ok(id as u16)
    }

    fn buffer_move(&mut self, proxy: u16) {
        // A proxy listed twice finds the same pairs twice, which the sort then merges.
        if !self.move_buffer.as_slice().contains(&proxy) {
            self.move_buffer.push_back(proxy);
        }
    }

    fn reset_mass_data(&mut self, b: usize) {
        let fixtures = self.bodies[b].fixtures;
        let body = &mut self.bodies[b];
        body.mass = 0.0;
        body.inv_mass = 0.0;
        body.inertia = 0.0;
        body.inv_i = 0.0;
        body.sweep.local_center = Vec2::ZERO;
        if body.kind == BodyType::Static {
            body.sweep.c0 = body.xf.p;
            body.sweep.c = body.xf.p;
            body.sweep.a0 = body.sweep.a;
            return;
        }
        let mut local_center = Vec2::ZERO;
        for &f in fixtures.as_slice() {
            let def = &self.fixtures[usize::from(f)].def;
            if def.density == 0.0 {
                continue;
            }
            let md = def.shape.compute_mass(def.density);
            body.mass += md.mass;
            local_center += md.mass * md.center;
            body.inertia += md.i;
        }
        if body.mass > 0.0 {
            body.inv_mass = 1.0 / body.mass;
            local_center *= body.inv_mass;
        } else {
            body.mass = 1.0;
            body.inv_mass = 1.0;
        }
        if body.inertia > 0.0 {
            body.inertia -= body.mass * dot(local_center, local_center);
            body.inv_i = 1.0 / body.inertia;
        } else {
            body.inertia = 0.0;
            body.inv_i = 0.0;
        }
        let old_center = body.sweep.c;
        body.sweep.local_center = local_center;
        body.sweep.c = body.xf.mul(local_center);
        body.sweep.c0 = body.sweep.c;
        body.linear_velocity += cross_sv(body.angular_velocity, body.sweep.c - old_center);
    }

    /// `CreateJoint` of a revolute joint (`collideConnected` false).
    pub fn create_revolute(&mut self, def: RevoluteDef) -> Result<u8, Full> {
        let id = (0..NJ as u16).find(|j| !self.joint_list.as_slice().contains(j)).ok_or(Full("joints"))?;
        let id = usize::from(id);
        self.joints[id] = Revolute { def, ..Default::default() };
        self.joint_list.push_front(id as u16);
        self.bodies[usize::from(def.body_a)].joints.push_front(id as u16);
        self.bodies[usize::from(def.body_b)].joints.push_front(id as u16);
        // (Contacts between the two bodies would be flagged for filtering; the envs make
        // their joints before any step, when there are no contacts.)
        Ok(id as u8)
    }

    #[inline(always)]
    fn wake(&mut self, b: usize) {
        let body = &mut self.bodies[b];
        if !body.awake {
            body.awake = true;
            body.sleep_time = 0.0;
        }
    }

    fn sleep(&mut self, b: usize) {
        let body = &mut self.bodies[b];
        body.awake = false;
        body.sleep_time = 0.0;
        body.linear_velocity = Vec2::ZERO;
        body.angular_velocity = 0.0;
        body.force = Vec2::ZERO;
        body.torque = 0.0;
    }

    /// The fat box of `fixture`'s proxy in the broad phase (`b2BroadPhase::GetFatAABB`).
    pub fn fat_box(&self, fixture: u16) -> Aabb {
        self.tree.nodes[usize::from(self.fixtures[usize::from(fixture)].proxy)].aabb
    }

    /// `b2RevoluteJoint::SetMotorSpeed`: wakes both bodies, then sets the speed.
    pub fn set_motor_speed(&mut self, joint: u8, speed: f32) {
        let def = self.joints[usize::from(joint)].def;
        self.wake(usize::from(def.body_a));
        self.wake(usize::from(def.body_b));
        self.joints[usize::from(joint)].def.motor_speed = speed;
    }

    /// `b2Body::ApplyForceToCenter(force, wake=True)`.
    pub fn apply_force_to_center(&mut self, b: u8, force: Vec2) {
        let b = usize::from(b);
        if self.bodies[b].kind != BodyType::Dynamic {
            return;
        }
        self.wake(b);
        self.bodies[b].force += force;
    }

    /// `b2Body::ApplyTorque(torque, wake=True)`.
    pub fn apply_torque(&mut self, b: u8, torque: f32) {
        let b = usize::from(b);
        if self.bodies[b].kind != BodyType::Dynamic {
            return;
        }
        self.wake(b);
        self.bodies[b].torque += torque;
    }

    /// `b2Body::ApplyLinearImpulse(impulse, point, wake=True)`.
    pub fn apply_linear_impulse(&mut self, b: u8, impulse: Vec2, point: Vec2) {
        let b = usize::from(b);
        if self.bodies[b].kind != BodyType::Dynamic {
            return;
        }
        self.wake(b);
        let body = &mut self.bodies[b];
        body.linear_velocity += body.inv_mass * impulse;
        body.angular_velocity += body.inv_i * cross(point - body.sweep.c, impulse);
    }

    fn synchronize_transform(&mut self, b: usize) {
        let body = &mut self.bodies[b];
        body.xf.q = Rot::new(body.sweep.a);
        body.xf.p = body.sweep.c - body.xf.q.mul(body.sweep.local_center);
    }

    fn advance(&mut self, b: usize, alpha: f32) {
        let body = &mut self.bodies[b];
        body.sweep.advance(alpha);
        body.sweep.c = body.sweep.c0;
        body.sweep.a = body.sweep.a0;
        body.xf.q = Rot::new(body.sweep.a);
        body.xf.p = body.sweep.c - body.xf.q.mul(body.sweep.local_center);
    }

    fn synchronize_fixtures(&mut self, b: usize) {
        let body = &self.bodies[b];
        let q1 = Rot::new(body.sweep.a0);
        let xf1 = Transform { p: body.sweep.c0 - q1.mul(body.sweep.local_center), q: q1 };
        let xf2 = body.xf;
        let fixtures = body.fixtures;
        for &f in fixtures.as_slice() {
            let fx = &self.fixtures[usize::from(f)];
            let aabb1 = fx.def.shape.compute_aabb(&xf1);
            let aabb2 = fx.def.shape.compute_aabb(&xf2);
            let aabb = Aabb::combine(&aabb1, &aabb2);
            let displacement = xf2.p - xf1.p;
            let proxy = fx.proxy;
            self.move_proxy(proxy, &aabb, displacement);
        }
    }

    /// `b2BroadPhase::MoveProxy` (`b2DynamicTree::MoveProxy`'s fat box).
    fn move_proxy(&mut self, proxy: u16, aabb: &Aabb, displacement: Vec2) {
        if self.tree.move_proxy(proxy, aabb, displacement) {
            self.buffer_move(proxy);
        }
    }

    /// `b2ContactManager::FindNewContacts` (`b2BroadPhase::UpdatePairs`).
    fn find_new_contacts(&mut self) -> Result<(), Full> {
        let mut pairs = [(0u16, 0u16); PAIR_CAPACITY];
        let mut n = 0;
        for &q in self.move_buffer.as_slice() {
            let fat = self.tree.nodes[usize::from(q)].aabb;
            let q_static = self.proxy_is_static(q);
            for (p, node) in self.tree.nodes().iter().enumerate() {
                if !node.is_leaf() || p == usize::from(q) || !test_overlap(&node.aabb, &fat) {
                    continue;
                }
                // AddPair refuses a pair of two static bodies (ShouldCollide) without any
                // other effect, so such pairs are not buffered.
                let p = p as u16;
                if q_static && self.proxy_is_static(p) {
                    continue;
                }
                if n == pairs.len() {
                    return Err(Full("pairs"));
                }
                pairs[n] = (p.min(q), p.max(q));
                n += 1;
            }
        }
        self.move_buffer.clear();
        let pairs = &mut pairs[..n];
        pairs.sort_unstable();
        let mut i = 0;
        while i < n {
            let (a, b) = pairs[i];
            self.add_pair(self.tree.nodes[usize::from(a)].fixture, self.tree.nodes[usize::from(b)].fixture)?;
            i += 1;
            while i < n && pairs[i] == (a, b) {
                i += 1;
            }
        }
        Ok(())
    }

    fn proxy_is_static(&self, proxy: u16) -> bool {
        let fixture = self.tree.nodes[usize::from(proxy)].fixture;
        self.bodies[usize::from(self.fixtures[usize::from(fixture)].body)].kind == BodyType::Static
    }

    fn should_collide_bodies(&self, a: usize, b: usize) -> bool {
        let (ba, bb) = (&self.bodies[a], &self.bodies[b]);
        if ba.kind != BodyType::Dynamic && bb.kind != BodyType::Dynamic {
            return false;
        }
        // Every joint here has collideConnected false.
        !bb.joints.as_slice().iter().any(|&j| {
            let d = &self.joints[usize::from(j)].def;
            (usize::from(d.body_a) == a && usize::from(d.body_b) == b)
                || (usize::from(d.body_a) == b && usize::from(d.body_b) == a)
        })
    }

    /// `b2ContactManager::AddPair`.
    fn add_pair(&mut self, fa: u16, fb: u16) -> Result<(), Full> {
        let (fxa, fxb) = (self.fixtures[usize::from(fa)], self.fixtures[usize::from(fb)]);
        let (body_a, body_b) = (usize::from(fxa.body), usize::from(fxb.body));
        if body_a == body_b {
            return Ok(());
        }
        let exists = self.bodies[body_b].contacts.as_slice().iter().any(|&c| {
            let c = &self.contacts[usize::from(c)];
            (c.fixture_a == fa && c.fixture_b == fb) || (c.fixture_a == fb && c.fixture_b == fa)
        });
        if exists || !self.should_collide_bodies(body_b, body_a) {
            return Ok(());
        }
        let (da, db) = (&fxa.def, &fxb.def);
        if (da.mask_bits & db.category_bits) == 0 || (da.category_bits & db.mask_bits) == 0 {
            return Ok(());
        }
        // b2Contact::Create's registers: edge-polygon and edge-circle, edge first;
        // polygon-polygon in the pair's order.
        let (ta, tb) = (da.shape.type_index(), db.shape.type_index());
        let (fa, fb) = match (ta, tb) {
            (1, 2) | (1, 0) | (2, 2) => (fa, fb),
            (2, 1) | (0, 1) => (fb, fa),
            _ => return Ok(()),
        };
        let id = self.contact_used.iter().position(|&u| !u).ok_or(Full("contacts"))?;
        let (dfa, dfb) = (self.fixtures[usize::from(fa)].def, self.fixtures[usize::from(fb)].def);
        self.contacts[id] = Contact {
            fixture_a: fa,
            fixture_b: fb,
            flags: ENABLED,
            manifold: Manifold::default(),
            friction: (dfa.friction * dfb.friction).sqrt(),
            restitution: if dfa.restitution > dfb.restitution { dfa.restitution } else { dfb.restitution },
            toi_count: 0,
            toi: 0.0,
        };
        self.contact_used[id] = true;
        self.contact_list.push_front(id as u16);
        let (ba, bb) =
            (usize::from(self.fixtures[usize::from(fa)].body), usize::from(self.fixtures[usize::from(fb)].body));
        if !self.bodies[ba].contacts.push_front(id as u16) || !self.bodies[bb].contacts.push_front(id as u16) {
            return Err(Full("contact edges"));
        }
        self.wake(ba);
        self.wake(bb);
        Ok(())
    }

    fn other(&self, contact: usize, body: usize) -> usize {
        let c = &self.contacts[contact];
        let a = usize::from(self.fixtures[usize::from(c.fixture_a)].body);
        if a == body {
            usize::from(self.fixtures[usize::from(c.fixture_b)].body)
        } else {
            a
        }
    }

    fn contact_bodies(&self, c: usize) -> (usize, usize) {
        let c = &self.contacts[c];
        (
            usize::from(self.fixtures[usize::from(c.fixture_a)].body),
            usize::from(self.fixtures[usize::from(c.fixture_b)].body),
        )
    }

    /// `b2World::DestroyBody`: its joints (`DestroyJoint`, waking both bodies), its
    /// contacts (`b2ContactManager::Destroy`: an `EndContact` in [`World::events`] for
    /// each touching one, waking both bodies if it had points), its fixtures with their
    /// proxies (`b2BroadPhase::DestroyProxy`), then the body, each list in Box2D's order.
    /// The event log is the next step's (its listener calls replace these), as Gymnasium's
    /// envs unset the listener before destroying.
    pub fn destroy_body(&mut self, body: u8) {
        let b = usize::from(body);
        if !self.bodies[b].used {
            return;
        }
        let joints = self.bodies[b].joints;
        for &j in joints.as_slice() {
            let d = self.joints[usize::from(j)].def;
            self.joint_list.remove(j);
            for other in [d.body_a, d.body_b] {
                self.wake(usize::from(other));
                self.bodies[usize::from(other)].joints.remove(j);
            }
        }
        let contacts = self.bodies[b].contacts;
        for &c in contacts.as_slice() {
            self.destroy_contact(usize::from(c));
        }
        let fixtures = self.bodies[b].fixtures;
        for &f in fixtures.as_slice() {
            let proxy = self.fixtures[usize::from(f)].proxy;
            self.move_buffer.remove(proxy);
            self.tree.destroy_proxy(proxy);
            self.fixtures[usize::from(f)].used = false;
        }
        self.body_list.remove(body.into());
        self.bodies[b] = Body::default();
    }

    /// `b2ContactManager::Destroy`.
    fn destroy_contact(&mut self, c: usize) {
        if self.contacts[c].touching() {
            self.record(false, c);
        }
        let (a, b) = self.contact_bodies(c);
        self.contact_list.remove(c as u16);
        self.bodies[a].contacts.remove(c as u16);
        self.bodies[b].contacts.remove(c as u16);
        if self.contacts[c].manifold.point_count > 0 {
            self.wake(a);
            self.wake(b);
        }
        self.contact_used[c] = false;
    }

    /// `b2Contact::Update`.
    fn update_contact(&mut self, c: usize) {
        let old = self.contacts[c].manifold;
        self.contacts[c].flags |= ENABLED;
        let was_touching = self.contacts[c].touching();
        let (a, b) = self.contact_bodies(c);
        let (xf_a, xf_b) = (self.bodies[a].xf, self.bodies[b].xf);
        // The shapes by reference: a polygon is large to copy.
        let (sa, sb) = (
            &self.fixtures[usize::from(self.contacts[c].fixture_a)].def.shape,
            &self.fixtures[usize::from(self.contacts[c].fixture_b)].def.shape,
        );
        let mut manifold = match (sa, sb) {
            (&Shape::Edge { v1, v2 }, Shape::Polygon(poly)) => collide_edge_polygon(v1, v2, &xf_a, poly, &xf_b),
            (&Shape::Edge { v1, v2 }, &Shape::Circle { p, radius }) => {
                collide_edge_circle(v1, v2, &xf_a, p, radius, &xf_b)
            }
            (Shape::Polygon(pa), Shape::Polygon(pb)) => super::collide_polygons::collide_polygons(pa, &xf_a, pb, &xf_b),
            _ => Manifold::default(),
        };
        let touching = manifold.point_count > 0;
        for i in 0..manifold.point_count {
            let mp2 = &mut manifold.points[i];
            mp2.normal_impulse = 0.0;
            mp2.tangent_impulse = 0.0;
            if let Some(mp1) = old.points[..old.point_count].iter().find(|p| p.id == mp2.id) {
                mp2.normal_impulse = mp1.normal_impulse;
                mp2.tangent_impulse = mp1.tangent_impulse;
            }
        }
        self.contacts[c].manifold = manifold;
        if touching != was_touching {
            self.wake(a);
            self.wake(b);
        }
        if touching {
            self.contacts[c].flags |= TOUCHING;
        } else {
            self.contacts[c].flags &= !TOUCHING;
        }
        if !was_touching && touching {
            self.record(true, c);
        }
        if was_touching && !touching {
            self.record(false, c);
        }
    }

    /// `b2ContactManager::Collide`.
    fn collide(&mut self) {
        let list = self.contact_list;
        for &c in list.as_slice() {
            let c = usize::from(c);
            if !self.contact_used[c] {
                continue;
            }
            let (a, b) = self.contact_bodies(c);
            let active_a = self.bodies[a].awake && self.bodies[a].kind != BodyType::Static;
            let active_b = self.bodies[b].awake && self.bodies[b].kind != BodyType::Static;
            if !active_a && !active_b {
                continue;
            }
            let pa = self.fixtures[usize::from(self.contacts[c].fixture_a)].proxy;
            let pb = self.fixtures[usize::from(self.contacts[c].fixture_b)].proxy;
            if !test_overlap(&self.tree.nodes[usize::from(pa)].aabb, &self.tree.nodes[usize::from(pb)].aabb) {
                self.destroy_contact(c);
                continue;
            }
            self.update_contact(c);
        }
    }

    /// `b2World::Step(dt, velocityIterations, positionIterations)`; the listener's calls are
    /// in [`World::events`] afterwards.
    pub fn step(&mut self, dt: f32, velocity_iterations: u32, position_iterations: u32) -> Result<(), Full> {
        let step = self.step_start(dt, velocity_iterations, position_iterations)?;
        if self.step_complete && step.dt > 0.0 {
            self.solve(&step)?;
        }
        self.step_finish(&step)
    }

    /// [`World::step`] for several worlds at once (`None`: a lane left out), each world's
    /// operations the same, in the same order, as its own step's: only the velocity
    /// iterations of their islands run in lock step, one joint (or one island's contacts) of
    /// each world in turn, so that the worlds' serial chains of float operations overlap on
    /// one core. A world that runs out of storage stops where its own step would, with its
    /// step's error in its lane of the result.
    pub fn step_lanes(
        worlds: &mut [Option<&mut Self>],
        dt: f32,
        velocity_iterations: u32,
        position_iterations: u32,
    ) -> [Result<(), Full>; LANES] {
        assert!(worlds.len() <= LANES, "at most {LANES} worlds step in lock step");
        let mut result = [Ok(()); LANES];
        let mut steps = [TimeStep::default(); LANES];
        // Lanes still building and solving islands, and where each is in its body list.
        let mut solving = [false; LANES];
        let mut cursors = [0usize; LANES];
        for (i, lane) in worlds.iter_mut().enumerate() {
            let Some(w) = lane else { continue };
            match w.step_start(dt, velocity_iterations, position_iterations) {
                Ok(step) => {
                    steps[i] = step;
                    if w.step_complete && step.dt > 0.0 {
                        w.solve_start();
                        solving[i] = true;
                    } else {
                        result[i] = w.step_finish(&step);
                    }
                }
                Err(e) => {
                    result[i] = Err(e);
                    *lane = None;
                }
            }
        }
        LANE_SCRATCH.with_borrow_mut(|scratches| loop {
            let mut islands: [Option<Island<NB, NC, NJ>>; LANES] = [None; LANES];
            for (i, lane) in worlds.iter_mut().enumerate() {
                let Some(w) = lane.as_deref_mut().filter(|_| solving[i]) else { continue };
                islands[i] = w.next_island(&mut cursors[i]);
                if islands[i].is_none() {
                    solving[i] = false;
                    result[i] = w.solve_end().and_then(|()| w.step_finish(&steps[i]));
                }
            }
            if islands.iter().all(Option::is_none) {
                return;
            }
            let mut solves: [Option<IslandSolve<'_, NJ>>; LANES] = std::array::from_fn(|_| None);
            for (i, (lane, scratch)) in worlds.iter_mut().zip(scratches.iter_mut()).enumerate() {
                if let (Some(w), Some(island)) = (lane.as_deref_mut(), &islands[i]) {
                    solves[i] = Some(island.solve_begin(w, &steps[i], scratch));
                }
            }
            IslandSolve::iterate_lanes(&mut solves, velocity_iterations);
            for (i, (lane, solve)) in worlds.iter_mut().zip(solves).enumerate() {
                if let (Some(w), Some(island), Some(solve)) = (lane.as_deref_mut(), &islands[i], solve) {
                    island.solve_finish(w, &steps[i], solve);
                    w.island_solved(island);
                }
            }
        });
        result
    }

    /// A Box2D env's `Env::step_block` for the sub-envs `stepping` marks (see [`stepping`]):
    /// each sub-env's step is `before` (the env's part before its world's step, whatever it
    /// hands on), the world's step (`world`: the sub-env's), then `after` (with `before`'s
    /// hand-over and how the world's step went). With `uniform` parameters the worlds step
    /// in lock step ([`World::step_lanes`]): every `before` first, then the worlds, then every
    /// `after`; otherwise each sub-env steps whole, one after the other. Either way each
    /// sub-env's operations are its own step's, in its order.
    pub fn step_block<S, B>(
        (uniform, stepping, (dt, velocity_iterations, position_iterations)): (bool, &[bool; LANES], (f32, u32, u32)),
        states: &mut [S],
        world: fn(&mut S) -> &mut Self,
        mut before: impl FnMut(usize, &mut S) -> B,
        mut after: impl FnMut(usize, &mut S, B, Result<(), Full>),
    ) {
        let k = states.len();
        let stepping = |i: usize| stepping[i];
        if !uniform {
            for (i, s) in states.iter_mut().enumerate().filter(|&(i, _)| stepping(i)) {
                let handed = before(i, s);
                let stepped = world(s).step(dt, velocity_iterations, position_iterations);
                after(i, s, handed, stepped);
            }
            return;
        }
        let mut handed: [Option<B>; LANES] = std::array::from_fn(|_| None);
        let mut worlds: [Option<&mut Self>; LANES] = std::array::from_fn(|_| None);
        for (i, (s, w)) in states.iter_mut().zip(worlds.iter_mut()).enumerate().filter(|&(i, _)| stepping(i)) {
            handed[i] = Some(before(i, s));
            *w = Some(world(s));
        }
        let results = Self::step_lanes(&mut worlds[..k], dt, velocity_iterations, position_iterations);
        for (i, s) in states.iter_mut().enumerate() {
            if let Some(h) = handed[i].take() {
                after(i, s, h, results[i]);
            }
        }
    }

    /// The part of [`World::step`] before the islands are solved.
    fn step_start(&mut self, dt: f32, velocity_iterations: u32, position_iterations: u32) -> Result<TimeStep, Full> {
        self.event_count = 0;
        self.events_overflowed = false;
        if self.new_fixture {
            self.find_new_contacts()?;
            self.new_fixture = false;
        }
        let step = TimeStep {
            dt,
            inv_dt: if dt > 0.0 { 1.0 / dt } else { 0.0 },
            dt_ratio: self.inv_dt0 * dt,
            velocity_iterations,
            position_iterations,
            warm_starting: true,
        };
        self.collide();
        Ok(step)
    }

    /// The part of [`World::step`] after the islands are solved.
    fn step_finish(&mut self, step: &TimeStep) -> Result<(), Full> {
        if step.dt > 0.0 {
            self.solve_toi(step)?;
            self.inv_dt0 = step.inv_dt;
        }
        // (Only listed bodies have forces: a free slot is a default body.)
        for &b in self.body_list.as_slice() {
            let b = &mut self.bodies[usize::from(b)];
            b.force = Vec2::ZERO;
            b.torque = 0.0;
        }
        Ok(())
    }

    fn solve(&mut self, step: &TimeStep) -> Result<(), Full> {
        self.solve_start();
        let mut cursor = 0;
        while let Some(island) = self.next_island(&mut cursor) {
            island.solve(self, step);
            self.island_solved(&island);
        }
        self.solve_end()
    }

    /// `b2World::Solve`'s start: the flags of the listed bodies, contacts and joints cleared
    /// (a free slot's are set afresh when it is taken).
    fn solve_start(&mut self) {
        for &b in self.body_list.as_slice() {
            self.bodies[usize::from(b)].island = false;
        }
        for &c in self.contact_list.as_slice() {
            self.contacts[usize::from(c)].flags &= !ISLAND;
        }
        for &j in self.joint_list.as_slice() {
            self.joints[usize::from(j)].island = false;
        }
    }

    /// The next island of `b2World::Solve`, grown from the first seed at or after `cursor`
    /// in the body list (which a solve does not change), `cursor` moved past it; None when
    /// no seed is left.
    fn next_island(&mut self, cursor: &mut usize) -> Option<Island<NB, NC, NJ>> {
        while *cursor < self.body_list.len() {
            let seed = usize::from(self.body_list.as_slice()[*cursor]);
            *cursor += 1;
            let sb = &self.bodies[seed];
            if sb.island || !sb.awake || sb.kind == BodyType::Static {
                continue;
            }
            let mut island = Island::<NB, NC, NJ>::default();
            let mut stack = [0usize; NB];
            let mut stack_count = 1;
            stack[0] = seed;
            self.bodies[seed].island = true;
            while stack_count > 0 {
                stack_count -= 1;
                let b = stack[stack_count];
                island.add_body(self, b);
                self.wake(b);
                if self.bodies[b].kind == BodyType::Static {
                    continue;
                }
                let edges = self.bodies[b].contacts;
                for &c in edges.as_slice() {
                    let c = usize::from(c);
                    let contact = &self.contacts[c];
                    if contact.flags & ISLAND != 0 || contact.flags & ENABLED == 0 || !contact.touching() {
                        continue;
                    }
                    island.contacts.push_back(c as u16);
                    self.contacts[c].flags |= ISLAND;
                    let other = self.other(c, b);
                    if self.bodies[other].island {
                        continue;
                    }
                    stack[stack_count] = other;
                    stack_count += 1;
                    self.bodies[other].island = true;
                }
                let joints = self.bodies[b].joints;
                for &j in joints.as_slice() {
                    let j = usize::from(j);
                    if self.joints[j].island {
                        continue;
                    }
                    let d = self.joints[j].def;
                    let other = if usize::from(d.body_a) == b { usize::from(d.body_b) } else { usize::from(d.body_a) };
                    island.joints.push_back(j as u16);
                    self.joints[j].island = true;
                    if self.bodies[other].island {
                        continue;
                    }
                    stack[stack_count] = other;
                    stack_count += 1;
                    self.bodies[other].island = true;
                }
            }
            return Some(island);
        }
        None
    }

    /// After an island's solve: its static bodies may join the next island too.
    fn island_solved(&mut self, island: &Island<NB, NC, NJ>) {
        for &b in island.bodies.as_slice() {
            let b = usize::from(b);
            if self.bodies[b].kind == BodyType::Static {
                self.bodies[b].island = false;
            }
        }
    }

    /// `b2World::Solve`'s end: the moved bodies' fixtures synchronized, new contacts found.
    fn solve_end(&mut self) -> Result<(), Full> {
        let body_list = self.body_list;
        for &b in body_list.as_slice() {
            let b = usize::from(b);
            if !self.bodies[b].island || self.bodies[b].kind == BodyType::Static {
                continue;
            }
            self.synchronize_fixtures(b);
        }
        self.find_new_contacts()
    }

    fn solve_toi(&mut self, step: &TimeStep) -> Result<(), Full> {
        if self.step_complete {
            for &b in self.body_list.as_slice() {
                let b = &mut self.bodies[usize::from(b)];
                b.island = false;
                b.sweep.alpha0 = 0.0;
            }
            for &c in self.contact_list.as_slice() {
                let c = &mut self.contacts[usize::from(c)];
                c.flags &= !(TOI | ISLAND);
                c.toi_count = 0;
                c.toi = 1.0;
            }
        }
        loop {
            let mut min_contact = None;
            let mut min_alpha = 1.0f32;
            let list = self.contact_list;
            for &c in list.as_slice() {
                let c = usize::from(c);
                let contact = &self.contacts[c];
                if contact.flags & ENABLED == 0 || contact.toi_count > MAX_SUB_STEPS {
                    continue;
                }
                let alpha;
                if contact.flags & TOI != 0 {
                    alpha = contact.toi;
                } else {
                    let (a, b) = self.contact_bodies(c);
                    let (ba, bb) = (&self.bodies[a], &self.bodies[b]);
                    let active_a = ba.awake && ba.kind != BodyType::Static;
                    let active_b = bb.awake && bb.kind != BodyType::Static;
                    if !active_a && !active_b {
                        continue;
                    }
                    let collide_a = ba.kind != BodyType::Dynamic;
                    let collide_b = bb.kind != BodyType::Dynamic;
                    if !collide_a && !collide_b {
                        continue;
                    }
                    let mut alpha0 = ba.sweep.alpha0;
                    if ba.sweep.alpha0 < bb.sweep.alpha0 {
                        alpha0 = bb.sweep.alpha0;
                        self.bodies[a].sweep.advance(alpha0);
                    } else if bb.sweep.alpha0 < ba.sweep.alpha0 {
                        alpha0 = ba.sweep.alpha0;
                        self.bodies[b].sweep.advance(alpha0);
                    }
                    let pa = Proxy::of(&self.fixtures[usize::from(contact.fixture_a)].def.shape);
                    let pb = Proxy::of(&self.fixtures[usize::from(contact.fixture_b)].def.shape);
                    let (state, beta) = time_of_impact(&pa, self.bodies[a].sweep, &pb, self.bodies[b].sweep);
                    alpha = if state == ToiState::Touching { min(alpha0 + (1.0 - alpha0) * beta, 1.0) } else { 1.0 };
                    self.contacts[c].toi = alpha;
                    self.contacts[c].flags |= TOI;
                }
                if alpha < min_alpha {
                    min_contact = Some(c);
                    min_alpha = alpha;
                }
            }
            let Some(mc) = min_contact else {
                self.step_complete = true;
                break;
            };
            if 1.0 - 10.0 * EPSILON < min_alpha {
                self.step_complete = true;
                break;
            }
            let (a, b) = self.contact_bodies(mc);
            let (backup1, backup2) = (self.bodies[a].sweep, self.bodies[b].sweep);
            self.advance(a, min_alpha);
            self.advance(b, min_alpha);
            self.update_contact(mc);
            self.contacts[mc].flags &= !TOI;
            self.contacts[mc].toi_count += 1;
            if self.contacts[mc].flags & ENABLED == 0 || !self.contacts[mc].touching() {
                self.contacts[mc].flags &= !ENABLED;
                self.bodies[a].sweep = backup1;
                self.bodies[b].sweep = backup2;
                self.synchronize_transform(a);
                self.synchronize_transform(b);
                continue;
            }
            self.wake(a);
            self.wake(b);
            let mut island = Island::<NB, NC, NJ>::default();
            island.add_body(self, a);
            island.add_body(self, b);
            island.contacts.push_back(mc as u16);
            self.bodies[a].island = true;
            self.bodies[b].island = true;
            self.contacts[mc].flags |= ISLAND;
            for body in [a, b] {
                if self.bodies[body].kind != BodyType::Dynamic {
                    continue;
                }
                let edges = self.bodies[body].contacts;
                for &c in edges.as_slice() {
                    let c = usize::from(c);
                    // Box2D's TOI island holds 2 * b2_maxTOIContacts bodies and b2_maxTOIContacts
                    // contacts, whatever the world's size (a world of two bodies, a particle's,
                    // still adds the particle's other contacts with the terrain).
                    if island.bodies.len() == 2 * MAX_TOI_CONTACTS || island.contacts.len() == MAX_TOI_CONTACTS {
                        break;
                    }
                    if self.contacts[c].flags & ISLAND != 0 {
                        continue;
                    }
                    let other = self.other(c, body);
                    if self.bodies[other].kind == BodyType::Dynamic {
                        continue;
                    }
                    let backup = self.bodies[other].sweep;
                    if !self.bodies[other].island {
                        self.advance(other, min_alpha);
                    }
                    self.update_contact(c);
                    if self.contacts[c].flags & ENABLED == 0 || !self.contacts[c].touching() {
                        self.bodies[other].sweep = backup;
                        self.synchronize_transform(other);
                        continue;
                    }
                    self.contacts[c].flags |= ISLAND;
                    island.contacts.push_back(c as u16);
                    if self.bodies[other].island {
                        continue;
                    }
                    self.bodies[other].island = true;
                    if self.bodies[other].kind != BodyType::Static {
                        self.wake(other);
                    }
                    island.add_body(self, other);
                }
            }
            let sub_step = TimeStep {
                dt: (1.0 - min_alpha) * step.dt,
                inv_dt: 1.0 / ((1.0 - min_alpha) * step.dt),
                dt_ratio: 1.0,
                position_iterations: 20,
                velocity_iterations: step.velocity_iterations,
                warm_starting: false,
            };
            let (ia, ib) = (self.bodies[a].island_index, self.bodies[b].island_index);
            island.solve_toi(self, &sub_step, ia, ib);
            for &body in island.bodies.as_slice() {
                let body = usize::from(body);
                self.bodies[body].island = false;
                if self.bodies[body].kind != BodyType::Dynamic {
                    continue;
                }
                self.synchronize_fixtures(body);
                let edges = self.bodies[body].contacts;
                for &c in edges.as_slice() {
                    self.contacts[usize::from(c)].flags &= !(TOI | ISLAND);
                }
            }
            self.find_new_contacts()?;
        }
        Ok(())
    }
}

#[derive(Clone, Copy, Default)]
struct Island<const NB: usize, const NC: usize, const NJ: usize> {
    bodies: List<NB>,
    contacts: List<NC>,
    joints: List<NJ>,
}

#[derive(Clone, Copy, Default)]
struct VelocityPoint {
    r_a: Vec2,
    r_b: Vec2,
    /// With a [`Fixed`] body, its constant part of the relative velocity at the point (see
    /// [`VelocityConstraint::fixed`]).
    fixed_dv: Vec2,
    normal_impulse: f32,
    tangent_impulse: f32,
    normal_mass: f32,
    tangent_mass: f32,
    velocity_bias: f32,
}

#[derive(Clone, Copy, Default)]
struct VelocityConstraint {
    points: [VelocityPoint; 2],
    normal: Vec2,
    normal_mass: Mat22,
    k: Mat22,
    index_a: usize,
    index_b: usize,
    inv_mass_a: f32,
    inv_mass_b: f32,
    inv_i_a: f32,
    inv_i_b: f32,
    friction: f32,
    restitution: f32,
    point_count: usize,
    contact: usize,
    /// Which of the two bodies is fixed: static, without mass, at rest (`+0.0` velocities,
    /// bit for bit) when the velocity constraints are initialized.
    fixed: Fixed,
}

/// A contact's body whose velocity the solve cannot change: a static body at rest. Box2D
/// still applies each impulse to it, `v - 0 * p` and `w - 0 * cross(r, p)`, which for
/// finite impulses (all a finite state makes) leave `+0.0` as it is, bit for bit; and the
/// relative velocity it reads through `- v_a` (`x - +0.0` is `x`, every `x`) and
/// `- cross(w_a, r_a)` (a constant while `w_a` stays `+0.0`) or through `v_b + cross(w_b,
/// r_b)` (a constant) is then the same with those parts computed once. So the solve skips
/// the fixed body's updates and reads its constants: the same float32 operations on the
/// moving body, in Box2D's order, without the fixed body's chain between the contacts.
#[derive(Clone, Copy, Default, PartialEq, Eq)]
enum Fixed {
    #[default]
    Neither,
    A,
    B,
}

/// `body` as a [`Fixed`] body candidate: static and without mass (its velocities are
/// checked where the constraints are initialized).
fn massless_static(body: &Body) -> bool {
    body.kind == BodyType::Static && body.inv_mass == 0.0 && body.inv_i == 0.0
}

/// Whether `v` is at rest bit for bit (`+0.0` components), as a [`Fixed`] body must be.
fn at_rest(v: &Velocity) -> bool {
    v.v.x.to_bits() == 0 && v.v.y.to_bits() == 0 && v.w.to_bits() == 0
}

#[derive(Clone, Copy, Default)]
struct PositionConstraint {
    local_points: [Vec2; 2],
    local_normal: Vec2,
    local_point: Vec2,
    index_a: usize,
    index_b: usize,
    inv_mass_a: f32,
    inv_mass_b: f32,
    local_center_a: Vec2,
    local_center_b: Vec2,
    inv_i_a: f32,
    inv_i_b: f32,
    kind: ManifoldType,
    radius_a: f32,
    radius_b: f32,
    point_count: usize,
}

/// An island solve's arrays (the bodies' positions and velocities, the contact solver's
/// constraints), kept between solves on each thread so that a solve writes only its
/// island's entries, rather than zeroing (and moving) arrays sized for the most bodies and
/// contacts a world can hold.
#[derive(Default)]
struct Scratch {
    positions: Vec<Position>,
    velocities: Vec<Velocity>,
    vcs: Vec<VelocityConstraint>,
    pcs: Vec<PositionConstraint>,
    history: Vec<Velocity>,
    phases: Vec<Drift>,
}

/// The cycle a contact-free island solve recorded last ([`IslandSolve::probe`]): its
/// velocities at the start of each of its iterations (`n` each), and what each joint's solve
/// did in each.
struct Cycle<'s> {
    history: &'s mut [Velocity],
    phases: &'s mut [Drift],
}

/// How many iteration boundaries back a periodic drift's cycle may reach: its longest period
/// (the prints' ring is a `u16` mask's bits).
const HISTORY: usize = 16;

/// A print of an island's velocities, bit for bit: equal velocities, equal prints.
#[inline(always)]
fn velocity_print(velocities: &[Velocity]) -> u32 {
    velocities
        .iter()
        .fold(0, |h, v| h ^ v.v.x.to_bits() ^ v.v.y.to_bits().rotate_left(11) ^ v.w.to_bits().rotate_left(22))
}

/// Whether two islands' velocities are the same, bit for bit.
#[inline(always)]
fn same_velocities(a: &[Velocity], b: &[Velocity]) -> bool {
    a.iter().zip(b).all(|(x, y)| {
        (x.v.x.to_bits() ^ y.v.x.to_bits()) | (x.v.y.to_bits() ^ y.v.y.to_bits()) | (x.w.to_bits() ^ y.w.to_bits()) == 0
    })
}

impl Scratch {
    /// The island's arrays: `n` positions and velocities (to be written, each whole, before
    /// they are read), the constraints for `count` contacts, and a [`Cycle`] for `joints`
    /// joints.
    #[allow(clippy::type_complexity)]
    fn take(
        &mut self,
        n: usize,
        count: usize,
        joints: usize,
    ) -> (&mut [Position], &mut [Velocity], &mut [VelocityConstraint], &mut [PositionConstraint], Cycle<'_>) {
        if self.positions.len() < n {
            self.positions.resize(n, Position::default());
            self.velocities.resize(n, Velocity::default());
            self.history.resize(HISTORY * n, Velocity::default());
        }
        if self.vcs.len() < count {
            self.vcs.resize(count, VelocityConstraint::default());
            self.pcs.resize(count, PositionConstraint::default());
        }
        if self.phases.len() < HISTORY * joints {
            self.phases.resize(HISTORY * joints, Drift::default());
        }
        let cycle = Cycle { history: &mut self.history[..HISTORY * n], phases: &mut self.phases[..HISTORY * joints] };
        (&mut self.positions[..n], &mut self.velocities[..n], &mut self.vcs[..count], &mut self.pcs[..count], cycle)
    }
}

/// How many worlds [`World::step_lanes`] steps in lock step.
pub const LANES: usize = crate::vector::BLOCK;

/// Which of a block's `k` sub-envs step ([`World::step_block`]): the live ones with a
/// generator.
pub fn stepping(k: usize, live: &[bool], rngs: &[Option<crate::rng::Generator>]) -> [bool; LANES] {
    std::array::from_fn(|i| i < k && live[i] && rngs[i].is_some())
}

thread_local! {
    static SCRATCH: std::cell::RefCell<Scratch> = std::cell::RefCell::new(Scratch::default());
    /// [`World::step_lanes`]'s: one scratch for each world.
    static LANE_SCRATCH: std::cell::RefCell<[Scratch; LANES]> = std::cell::RefCell::new(Default::default());
}

/// `b2ContactSolver`: the constraints of an island's contacts (each written whole by
/// [`ContactSolver::new`], so what a slot held before does not matter).
struct ContactSolver<'s> {
    vcs: &'s mut [VelocityConstraint],
    pcs: &'s mut [PositionConstraint],
}

impl<'s> ContactSolver<'s> {
    fn new<const NB: usize, const NF: usize, const NC: usize, const NJ: usize, const NP: usize>(
        world: &World<NB, NF, NC, NJ, NP>,
        island: &Island<NB, NC, NJ>,
        step: &TimeStep,
        vcs: &'s mut [VelocityConstraint],
        pcs: &'s mut [PositionConstraint],
    ) -> Self {
        let s = ContactSolver { vcs, pcs };
        for (i, &c) in island.contacts.as_slice().iter().enumerate() {
            let contact = &world.contacts[usize::from(c)];
            let fa = &world.fixtures[usize::from(contact.fixture_a)];
            let fb = &world.fixtures[usize::from(contact.fixture_b)];
            let (ba, bb) = (&world.bodies[usize::from(fa.body)], &world.bodies[usize::from(fb.body)]);
            let manifold = &contact.manifold;
            let vc = &mut s.vcs[i];
            *vc = VelocityConstraint::default();
            vc.friction = contact.friction;
            vc.restitution = contact.restitution;
            vc.index_a = ba.island_index;
            vc.index_b = bb.island_index;
            vc.inv_mass_a = ba.inv_mass;
            vc.inv_mass_b = bb.inv_mass;
            vc.inv_i_a = ba.inv_i;
            vc.inv_i_b = bb.inv_i;
            vc.contact = usize::from(c);
            vc.point_count = manifold.point_count;
            vc.fixed = if massless_static(ba) {
                Fixed::A
            } else if massless_static(bb) {
                Fixed::B
            } else {
                Fixed::Neither
            };
            let pc = &mut s.pcs[i];
            *pc = PositionConstraint::default();
            pc.index_a = ba.island_index;
            pc.index_b = bb.island_index;
            pc.inv_mass_a = ba.inv_mass;
            pc.inv_mass_b = bb.inv_mass;
            pc.local_center_a = ba.sweep.local_center;
            pc.local_center_b = bb.sweep.local_center;
            pc.inv_i_a = ba.inv_i;
            pc.inv_i_b = bb.inv_i;
            pc.local_normal = manifold.local_normal;
            pc.local_point = manifold.local_point;
            pc.point_count = manifold.point_count;
            pc.radius_a = fa.def.shape.radius();
            pc.radius_b = fb.def.shape.radius();
            pc.kind = manifold.kind;
            for j in 0..manifold.point_count {
                let cp = &manifold.points[j];
                let vcp = &mut vc.points[j];
                if step.warm_starting {
                    vcp.normal_impulse = step.dt_ratio * cp.normal_impulse;
                    vcp.tangent_impulse = step.dt_ratio * cp.tangent_impulse;
                }
                pc.local_points[j] = cp.local_point;
            }
        }
        s
    }

    fn initialize_velocity_constraints<
        const NB: usize,
        const NF: usize,
        const NC: usize,
        const NJ: usize,
        const NP: usize,
    >(
        &mut self,
        world: &World<NB, NF, NC, NJ, NP>,
        positions: &[Position],
        velocities: &[Velocity],
    ) {
        for i in 0..self.vcs.len() {
            let vc = &mut self.vcs[i];
            let pc = &self.pcs[i];
            let (radius_a, radius_b) = (pc.radius_a, pc.radius_b);
            let manifold = &world.contacts[vc.contact].manifold;
            let (ma, mb, ia, ib) = (vc.inv_mass_a, vc.inv_mass_b, vc.inv_i_a, vc.inv_i_b);
            let (ca, aa, va, wa) =
                (positions[vc.index_a].c, positions[vc.index_a].a, velocities[vc.index_a].v, velocities[vc.index_a].w);
            let (cb, ab, vb, wb) =
                (positions[vc.index_b].c, positions[vc.index_b].a, velocities[vc.index_b].v, velocities[vc.index_b].w);
            let qa = Rot::new(aa);
            let qb = Rot::new(ab);
            let xf_a = Transform { p: ca - qa.mul(pc.local_center_a), q: qa };
            let xf_b = Transform { p: cb - qb.mul(pc.local_center_b), q: qb };
            let (normal, points) = world_manifold(manifold, &xf_a, radius_a, &xf_b, radius_b);
            vc.normal = normal;
            let resting = match vc.fixed {
                Fixed::Neither => true,
                Fixed::A => at_rest(&velocities[vc.index_a]),
                Fixed::B => at_rest(&velocities[vc.index_b]),
            };
            if !resting {
                vc.fixed = Fixed::Neither;
            }
            #[cfg(test)]
            if tests::LITERAL.get() {
                vc.fixed = Fixed::Neither;
            } else if vc.fixed != Fixed::Neither {
                tests::FIXED.set(tests::FIXED.get() + 1);
            }
            for j in 0..vc.point_count {
                let vcp = &mut vc.points[j];
                vcp.r_a = points[j] - ca;
                vcp.r_b = points[j] - cb;
                vcp.fixed_dv = match vc.fixed {
                    Fixed::Neither => Vec2::default(),
                    Fixed::A => cross_sv(wa, vcp.r_a),
                    Fixed::B => vb + cross_sv(wb, vcp.r_b),
                };
                let rn_a = cross(vcp.r_a, normal);
                let rn_b = cross(vcp.r_b, normal);
                let k_normal = ma + mb + ia * rn_a * rn_a + ib * rn_b * rn_b;
                vcp.normal_mass = if k_normal > 0.0 { 1.0 / k_normal } else { 0.0 };
                let tangent = cross_vs(normal, 1.0);
                let rt_a = cross(vcp.r_a, tangent);
                let rt_b = cross(vcp.r_b, tangent);
                let k_tangent = ma + mb + ia * rt_a * rt_a + ib * rt_b * rt_b;
                vcp.tangent_mass = if k_tangent > 0.0 { 1.0 / k_tangent } else { 0.0 };
                vcp.velocity_bias = 0.0;
                let v_rel = dot(normal, vb + cross_sv(wb, vcp.r_b) - va - cross_sv(wa, vcp.r_a));
                if v_rel < -VELOCITY_THRESHOLD {
                    vcp.velocity_bias = -vc.restitution * v_rel;
                }
            }
            if vc.point_count == 2 {
                let (p1, p2) = (vc.points[0], vc.points[1]);
                let rn1_a = cross(p1.r_a, normal);
                let rn1_b = cross(p1.r_b, normal);
                let rn2_a = cross(p2.r_a, normal);
                let rn2_b = cross(p2.r_b, normal);
                let k11 = ma + mb + ia * rn1_a * rn1_a + ib * rn1_b * rn1_b;
                let k22 = ma + mb + ia * rn2_a * rn2_a + ib * rn2_b * rn2_b;
                let k12 = ma + mb + ia * rn1_a * rn2_a + ib * rn1_b * rn2_b;
                let k_max_condition_number = 1000.0f32;
                if k11 * k11 < k_max_condition_number * (k11 * k22 - k12 * k12) {
                    vc.k = Mat22 { ex: v2(k11, k12), ey: v2(k12, k22) };
                    vc.normal_mass = vc.k.inverse();
                } else {
                    vc.point_count = 1;
                }
            }
        }
    }

    fn warm_start(&self, velocities: &mut [Velocity]) {
        for vc in self.vcs.iter() {
            let (ma, ia, mb, ib) = (vc.inv_mass_a, vc.inv_i_a, vc.inv_mass_b, vc.inv_i_b);
            let (mut va, mut wa) = (velocities[vc.index_a].v, velocities[vc.index_a].w);
            let (mut vb, mut wb) = (velocities[vc.index_b].v, velocities[vc.index_b].w);
            let normal = vc.normal;
            let tangent = cross_vs(normal, 1.0);
            for vcp in &vc.points[..vc.point_count] {
                let p = vcp.normal_impulse * normal + vcp.tangent_impulse * tangent;
                wa -= ia * cross(vcp.r_a, p);
                va -= ma * p;
                wb += ib * cross(vcp.r_b, p);
                vb += mb * p;
            }
            // (A fixed body's updates leave it as it was: see [`Fixed`].)
            if vc.fixed != Fixed::A {
                velocities[vc.index_a] = Velocity { v: va, w: wa };
            }
            if vc.fixed != Fixed::B {
                velocities[vc.index_b] = Velocity { v: vb, w: wb };
            }
        }
    }

    fn solve_velocity_constraints(&mut self, velocities: &mut [Velocity]) {
        for vc in self.vcs.iter_mut() {
            match vc.fixed {
                Fixed::Neither => solve_contact::<0>(vc, velocities),
                Fixed::A => solve_contact::<1>(vc, velocities),
                Fixed::B => solve_contact::<2>(vc, velocities),
            }
        }
    }

    fn store_impulses<const NB: usize, const NF: usize, const NC: usize, const NJ: usize, const NP: usize>(
        &self,
        world: &mut World<NB, NF, NC, NJ, NP>,
    ) {
        for vc in self.vcs.iter() {
            let manifold = &mut world.contacts[vc.contact].manifold;
            for j in 0..vc.point_count {
                manifold.points[j].normal_impulse = vc.points[j].normal_impulse;
                manifold.points[j].tangent_impulse = vc.points[j].tangent_impulse;
            }
        }
    }

    /// `SolvePositionConstraints` (`toi`: the TOI variant, which moves only the two bodies
    /// of the event, with its own Baumgarte factor and tolerance).
    fn solve_position_constraints(&self, positions: &mut [Position], toi: Option<(usize, usize)>) -> bool {
        let mut min_separation = 0.0f32;
        for pc in self.pcs.iter() {
            let (ia_, ib_) = (pc.index_a, pc.index_b);
            let (mut ma, mut ia, mut mb, mut ib) = (pc.inv_mass_a, pc.inv_i_a, pc.inv_mass_b, pc.inv_i_b);
            if let Some((ta, tb)) = toi {
                if !(ia_ == ta || ia_ == tb) {
                    ma = 0.0;
                    ia = 0.0;
                }
                if !(ib_ == ta || ib_ == tb) {
                    mb = 0.0;
                    ib = 0.0;
                }
            }
            let (mut ca, mut aa) = (positions[ia_].c, positions[ia_].a);
            let (mut cb, mut ab) = (positions[ib_].c, positions[ib_].a);
            for j in 0..pc.point_count {
                let qa = Rot::new(aa);
                let qb = Rot::new(ab);
                let xf_a = Transform { p: ca - qa.mul(pc.local_center_a), q: qa };
                let xf_b = Transform { p: cb - qb.mul(pc.local_center_b), q: qb };
                let (normal, point, separation) = match pc.kind {
                    ManifoldType::Circles => {
                        let point_a = xf_a.mul(pc.local_point);
                        let point_b = xf_b.mul(pc.local_points[0]);
                        let mut normal = point_b - point_a;
                        normal.normalize();
                        let point = 0.5 * (point_a + point_b);
                        (normal, point, dot(point_b - point_a, normal) - pc.radius_a - pc.radius_b)
                    }
                    ManifoldType::FaceA => {
                        let normal = xf_a.q.mul(pc.local_normal);
                        let plane_point = xf_a.mul(pc.local_point);
                        let clip_point = xf_b.mul(pc.local_points[j]);
                        (normal, clip_point, dot(clip_point - plane_point, normal) - pc.radius_a - pc.radius_b)
                    }
                    ManifoldType::FaceB => {
                        let normal = xf_b.q.mul(pc.local_normal);
                        let plane_point = xf_b.mul(pc.local_point);
                        let clip_point = xf_a.mul(pc.local_points[j]);
                        let separation = dot(clip_point - plane_point, normal) - pc.radius_a - pc.radius_b;
                        (-normal, clip_point, separation)
                    }
                };
                let r_a = point - ca;
                let r_b = point - cb;
                min_separation = min(min_separation, separation);
                let c = if toi.is_some() {
                    clamp(TOI_BAUMGARTE * (separation + LINEAR_SLOP), -MAX_LINEAR_CORRECTION, 0.0)
                } else {
                    clamp(BAUMGARTE * (separation + LINEAR_SLOP), -MAX_LINEAR_CORRECTION, 0.0)
                };
                let rn_a = cross(r_a, normal);
                let rn_b = cross(r_b, normal);
                let k = ma + mb + ia * rn_a * rn_a + ib * rn_b * rn_b;
                let impulse = if k > 0.0 { -c / k } else { 0.0 };
                let p = impulse * normal;
                ca -= ma * p;
                aa -= ia * cross(r_a, p);
                cb += mb * p;
                ab += ib * cross(r_b, p);
            }
            positions[ia_] = Position { c: ca, a: aa };
            positions[ib_] = Position { c: cb, a: ab };
        }
        if toi.is_some() {
            min_separation >= -1.5 * LINEAR_SLOP
        } else {
            min_separation >= -3.0 * LINEAR_SLOP
        }
    }
}

impl Revolute {
    fn init_velocity_constraints<
        const NB: usize,
        const NF: usize,
        const NC: usize,
        const NJ: usize,
        const NP: usize,
    >(
        &mut self,
        world: &World<NB, NF, NC, NJ, NP>,
        step: &TimeStep,
        positions: &[Position],
        velocities: &mut [Velocity],
    ) {
        let (ba, bb) = (&world.bodies[usize::from(self.def.body_a)], &world.bodies[usize::from(self.def.body_b)]);
        self.index_a = ba.island_index;
        self.index_b = bb.island_index;
        self.local_center_a = ba.sweep.local_center;
        self.local_center_b = bb.sweep.local_center;
        self.inv_mass_a = ba.inv_mass;
        self.inv_mass_b = bb.inv_mass;
        self.inv_i_a = ba.inv_i;
        self.inv_i_b = bb.inv_i;
        let aa = positions[self.index_a].a;
        let (mut va, mut wa) = (velocities[self.index_a].v, velocities[self.index_a].w);
        let ab = positions[self.index_b].a;
        let (mut vb, mut wb) = (velocities[self.index_b].v, velocities[self.index_b].w);
        let qa = Rot::new(aa);
        let qb = Rot::new(ab);
        self.r_a = qa.mul(self.def.local_anchor_a - self.local_center_a);
        self.r_b = qb.mul(self.def.local_anchor_b - self.local_center_b);
        let (ma, mb, ia, ib) = (self.inv_mass_a, self.inv_mass_b, self.inv_i_a, self.inv_i_b);
        let (ra, rb) = (self.r_a, self.r_b);
        let fixed_rotation = ia + ib == 0.0;
        self.mass.ex.x = ma + mb + ra.y * ra.y * ia + rb.y * rb.y * ib;
        self.mass.ey.x = -ra.y * ra.x * ia - rb.y * rb.x * ib;
        self.mass.ez.x = -ra.y * ia - rb.y * ib;
        self.mass.ex.y = self.mass.ey.x;
        self.mass.ey.y = ma + mb + ra.x * ra.x * ia + rb.x * rb.x * ib;
        self.mass.ez.y = ra.x * ia + rb.x * ib;
        self.mass.ex.z = self.mass.ez.x;
        self.mass.ey.z = self.mass.ez.y;
        self.mass.ez.z = ia + ib;
        self.motor_mass = ia + ib;
        if self.motor_mass > 0.0 {
            self.motor_mass = 1.0 / self.motor_mass;
        }
        if !self.def.enable_motor || fixed_rotation {
            self.motor_impulse = 0.0;
        }
        if self.def.enable_limit && !fixed_rotation {
            let joint_angle = ab - aa - self.def.reference_angle;
            if abs(self.def.upper_angle - self.def.lower_angle) < 2.0 * ANGULAR_SLOP {
                self.limit_state = LimitState::Equal;
            } else if joint_angle <= self.def.lower_angle {
                if self.limit_state != LimitState::AtLower {
                    self.impulse.z = 0.0;
                }
                self.limit_state = LimitState::AtLower;
            } else if joint_angle >= self.def.upper_angle {
                if self.limit_state != LimitState::AtUpper {
                    self.impulse.z = 0.0;
                }
                self.limit_state = LimitState::AtUpper;
            } else {
                self.limit_state = LimitState::Inactive;
                self.impulse.z = 0.0;
            }
        } else {
            self.limit_state = LimitState::Inactive;
        }
        if step.warm_starting {
            self.impulse = Vec3::new(
                self.impulse.x * step.dt_ratio,
                self.impulse.y * step.dt_ratio,
                self.impulse.z * step.dt_ratio,
            );
            self.motor_impulse *= step.dt_ratio;
            let p = v2(self.impulse.x, self.impulse.y);
            va -= ma * p;
            wa -= ia * (cross(ra, p) + self.motor_impulse + self.impulse.z);
            vb += mb * p;
            wb += ib * (cross(rb, p) + self.motor_impulse + self.impulse.z);
        } else {
            self.impulse = Vec3::default();
            self.motor_impulse = 0.0;
        }
        velocities[self.index_a] = Velocity { v: va, w: wa };
        velocities[self.index_b] = Velocity { v: vb, w: wb };
    }

    fn solve_position_constraints(&mut self, positions: &mut [Position]) -> bool {
        let (mut ca, mut aa) = (positions[self.index_a].c, positions[self.index_a].a);
        let (mut cb, mut ab) = (positions[self.index_b].c, positions[self.index_b].a);
        let mut angular_error = 0.0f32;
        let fixed_rotation = self.inv_i_a + self.inv_i_b == 0.0;
        if self.def.enable_limit && self.limit_state != LimitState::Inactive && !fixed_rotation {
            let angle = ab - aa - self.def.reference_angle;
            let mut limit_impulse = 0.0f32;
            match self.limit_state {
                LimitState::Equal => {
                    let c = clamp(angle - self.def.lower_angle, -MAX_ANGULAR_CORRECTION, MAX_ANGULAR_CORRECTION);
                    limit_impulse = -self.motor_mass * c;
                    angular_error = abs(c);
                }
                LimitState::AtLower => {
                    let mut c = angle - self.def.lower_angle;
                    angular_error = -c;
                    c = clamp(c + ANGULAR_SLOP, -MAX_ANGULAR_CORRECTION, 0.0);
                    limit_impulse = -self.motor_mass * c;
                }
                LimitState::AtUpper => {
                    let mut c = angle - self.def.upper_angle;
                    angular_error = c;
                    c = clamp(c - ANGULAR_SLOP, 0.0, MAX_ANGULAR_CORRECTION);
                    limit_impulse = -self.motor_mass * c;
                }
                LimitState::Inactive => {}
            }
            aa -= self.inv_i_a * limit_impulse;
            ab += self.inv_i_b * limit_impulse;
        }
        let qa = Rot::new(aa);
        let qb = Rot::new(ab);
        let ra = qa.mul(self.def.local_anchor_a - self.local_center_a);
        let rb = qb.mul(self.def.local_anchor_b - self.local_center_b);
        let c = cb + rb - ca - ra;
        let position_error = c.length();
        let (ma, mb, ia, ib) = (self.inv_mass_a, self.inv_mass_b, self.inv_i_a, self.inv_i_b);
        let mut k = Mat22::default();
        k.ex.x = ma + mb + ia * ra.y * ra.y + ib * rb.y * rb.y;
        k.ex.y = -ia * ra.x * ra.y - ib * rb.x * rb.y;
        k.ey.x = k.ex.y;
        k.ey.y = ma + mb + ia * ra.x * ra.x + ib * rb.x * rb.x;
        let impulse = -k.solve(c);
        ca -= ma * impulse;
        aa -= ia * cross(ra, impulse);
        cb += mb * impulse;
        ab += ib * cross(rb, impulse);
        positions[self.index_a] = Position { c: ca, a: aa };
        positions[self.index_b] = Position { c: cb, a: ab };
        position_error <= LINEAR_SLOP && angular_error <= ANGULAR_SLOP
    }
}

/// A revolute joint as its velocity iterations use it: what `SolveVelocityConstraints`
/// reads, with what is fixed for the step settled once (which of its parts run, the
/// motor's impulse bound `dt * maxMotorTorque`, the mass prepared to be solved), and the
/// impulses it accumulates, stored back into the joint after the iterations.
#[derive(Clone, Copy, Default)]
struct JointIterate {
    index_a: usize,
    index_b: usize,
    inv_mass_a: f32,
    inv_mass_b: f32,
    inv_i_a: f32,
    inv_i_b: f32,
    r_a: Vec2,
    r_b: Vec2,
    /// Whether the motor's part runs (`enableMotor`, not `e_equalLimits`, not fixed rotation).
    motor: bool,
    motor_speed: f32,
    motor_mass: f32,
    max_impulse: f32,
    /// The limit's state if its part runs (`enableLimit`, not fixed rotation), else `Inactive`.
    limit: LimitState,
    mass: Mat33Solver,
    /// The mass's `ez.x`, `ez.y`.
    ez: Vec2,
    impulse: Vec3,
    motor_impulse: f32,
}

impl JointIterate {
    fn new(j: &Revolute, step: &TimeStep) -> JointIterate {
        let fixed_rotation = j.inv_i_a + j.inv_i_b == 0.0;
        JointIterate {
            index_a: j.index_a,
            index_b: j.index_b,
            inv_mass_a: j.inv_mass_a,
            inv_mass_b: j.inv_mass_b,
            inv_i_a: j.inv_i_a,
            inv_i_b: j.inv_i_b,
            r_a: j.r_a,
            r_b: j.r_b,
            motor: j.def.enable_motor && j.limit_state != LimitState::Equal && !fixed_rotation,
            motor_speed: j.def.motor_speed,
            motor_mass: j.motor_mass,
            max_impulse: step.dt * j.def.max_motor_torque,
            limit: if j.def.enable_limit && !fixed_rotation { j.limit_state } else { LimitState::Inactive },
            mass: Mat33Solver::new(&j.mass),
            ez: v2(j.mass.ez.x, j.mass.ez.y),
            impulse: j.impulse,
            motor_impulse: j.motor_impulse,
        }
    }

    /// `b2RevoluteJoint::SolveVelocityConstraints`.
    #[inline(always)]
    fn solve(&mut self, velocities: &mut [Velocity]) {
        self.solve_probed::<false>(velocities);
    }

    /// [`JointIterate::solve`], returning what it did to the impulses (a [`Drift`]; its
    /// `impulse` is recorded only with `PROBE`).
    #[inline(always)]
    fn solve_probed<const PROBE: bool>(&mut self, velocities: &mut [Velocity]) -> Drift {
        let read = (velocities[self.index_a], velocities[self.index_b]);
        let (mut va, mut wa) = (read.0.v, read.0.w);
        let (mut vb, mut wb) = (read.1.v, read.1.w);
        let old_z = self.impulse.z;
        let mut reduced = false;
        let (ma, mb, ia, ib) = (self.inv_mass_a, self.inv_mass_b, self.inv_i_a, self.inv_i_b);
        if self.motor {
            let cdot = wb - wa - self.motor_speed;
            let mut impulse = -self.motor_mass * cdot;
            let old_impulse = self.motor_impulse;
            let max_impulse = self.max_impulse;
            self.motor_impulse = clamp(self.motor_impulse + impulse, -max_impulse, max_impulse);
            impulse = self.motor_impulse - old_impulse;
            wa -= ia * impulse;
            wb += ib * impulse;
        }
        let (ra, rb) = (self.r_a, self.r_b);
        let mut drift = Vec3::new(0.0, 0.0, 0.0);
        if self.limit != LimitState::Inactive {
            let cdot1 = vb + cross_sv(wb, rb) - va - cross_sv(wa, ra);
            let cdot2 = wb - wa;
            let s = self.mass.solve33(Vec3::new(cdot1.x, cdot1.y, cdot2));
            let mut impulse = Vec3::new(-s.x, -s.y, -s.z);
            let add = |a: &mut Vec3, b: Vec3| {
                a.x += b.x;
                a.y += b.y;
                a.z += b.z;
            };
            let reduce = |this: &mut JointIterate, impulse: &mut Vec3, reduced: &mut bool| {
                *reduced = true;
                let rhs = -cdot1 + this.impulse.z * this.ez;
                let reduced = this.mass.solve22(rhs);
                impulse.x = reduced.x;
                impulse.y = reduced.y;
                impulse.z = -this.impulse.z;
                this.impulse.x += reduced.x;
                this.impulse.y += reduced.y;
                this.impulse.z = 0.0;
            };
            match self.limit {
                LimitState::AtLower => {
                    let new_impulse = self.impulse.z + impulse.z;
                    if new_impulse < 0.0 {
                        reduce(self, &mut impulse, &mut reduced);
                    } else {
                        add(&mut self.impulse, impulse);
                    }
                }
                LimitState::AtUpper => {
                    let new_impulse = self.impulse.z + impulse.z;
                    if new_impulse > 0.0 {
                        reduce(self, &mut impulse, &mut reduced);
                    } else {
                        add(&mut self.impulse, impulse);
                    }
                }
                // Equal (Inactive does not come here).
                _ => add(&mut self.impulse, impulse),
            }
            if PROBE {
                drift = Vec3::new(impulse.x, impulse.y, impulse.z);
            }
            let p = v2(impulse.x, impulse.y);
            va -= ma * p;
            wa -= ia * (cross(ra, p) + impulse.z);
            vb += mb * p;
            wb += ib * (cross(rb, p) + impulse.z);
        } else {
            let cdot = vb + cross_sv(wb, rb) - va - cross_sv(wa, ra);
            let impulse = self.mass.solve22(-cdot);
            if PROBE {
                drift = Vec3::new(impulse.x, impulse.y, 0.0);
            }
            self.impulse.x += impulse.x;
            self.impulse.y += impulse.y;
            va -= ma * impulse;
            wa -= ia * cross(ra, impulse);
            vb += mb * impulse;
            wb += ib * cross(rb, impulse);
        }
        velocities[self.index_a] = Velocity { v: va, w: wa };
        velocities[self.index_b] = Velocity { v: vb, w: wb };
        Drift { impulse: drift, reduced, old_z: old_z.to_bits(), motor_impulse: self.motor_impulse }
    }

    /// The solve that makes `d` again (which [`limit_drifts`] allows), without its
    /// velocity updates: the same float32 additions to the impulses.
    #[inline(always)]
    fn drift(&mut self, d: &Drift) {
        self.impulse.x += d.impulse.x;
        self.impulse.y += d.impulse.y;
        if d.reduced {
            self.impulse.z = 0.0;
        } else if self.limit != LimitState::Inactive {
            self.impulse.z += d.impulse.z;
        }
        self.motor_impulse = d.motor_impulse;
    }
}

/// Whether a joint's solve now, reading the velocities and the motor impulse that the solve
/// which made `d` read, makes `d` again, its limit being `limit` and its limit impulse `z`: if
/// the limit takes the same branch (a reduce starting from the same impulse, bit for bit; an
/// addition while its impulse does not cross zero).
#[inline(always)]
// `!(a < b)`: a NaN impulse adds, as in the solve's branch.
#[allow(clippy::neg_cmp_op_on_partial_ord)]
fn limit_drifts(limit: LimitState, z: f32, d: &Drift) -> bool {
    if d.reduced {
        return z.to_bits() == d.old_z;
    }
    let new_impulse = z + d.impulse.z;
    match limit {
        LimitState::AtLower => !(new_impulse < 0.0),
        LimitState::AtUpper => !(new_impulse > 0.0),
        _ => true,
    }
}

/// What a joint's solve did to its impulses: it added `impulse` to them (its limit's part
/// set to zero where `reduced`, from the limit impulse `old_z`, as bits), and left its motor
/// impulse `motor_impulse`. A solve that reads the same velocities and motor impulse and
/// takes the same branch does the same (see [`limit_drifts`]).
#[derive(Clone, Copy, Default)]
struct Drift {
    impulse: Vec3,
    reduced: bool,
    old_z: u32,
    motor_impulse: f32,
}

/// An island solve between [`Island::solve_begin`] and [`Island::solve_finish`]: its
/// bodies' positions and velocities, its contacts' constraints and its joints', and how
/// many of its velocity iterations are done.
struct IslandSolve<'s, const NJ: usize> {
    positions: &'s mut [Position],
    velocities: &'s mut [Velocity],
    solver: ContactSolver<'s>,
    cycle: Cycle<'s>,
    /// A contact-free island's [`velocity_print`]s of its velocities at the last [`HISTORY`]
    /// iteration boundaries, boundary `t` at `HISTORY - 1 - t % HISTORY`.
    prints: [u32; HISTORY],
    iterates: [JointIterate; NJ],
    joint_count: usize,
    done: u32,
}

/// How often (in velocity iterations) a contact-free island's solve looks for a drift.
const PROBE_EVERY: u32 = 4;

impl<const NJ: usize> IslandSolve<'_, NJ> {
    /// One velocity iteration: the joints in order, then the contacts; with `REMEMBER`
    /// (a contact-free island), the [`velocity_print`] of its velocities before it kept
    /// ([`IslandSolve::remember`]).
    #[inline(always)]
    fn iterate<const REMEMBER: bool>(&mut self) {
        if REMEMBER {
            self.remember();
        }
        for joint in &mut self.iterates[..self.joint_count] {
            joint.solve(self.velocities);
        }
        self.solver.solve_velocity_constraints(self.velocities);
        self.done += 1;
    }

    /// Keeps the [`velocity_print`] of the velocities at this iteration boundary.
    #[inline(always)]
    fn remember(&mut self) {
        self.prints[HISTORY - 1 - self.done as usize % HISTORY] = velocity_print(self.velocities);
    }

    /// Whether the next iteration is [`IslandSolve::probe`]'s: every [`PROBE_EVERY`]th
    /// of an island without contacts (whose friction and normal impulses do not drift).
    #[inline(always)]
    fn probe_due(&self) -> bool {
        #[cfg(test)]
        if tests::LITERAL.get() {
            return false;
        }
        self.solver.vcs.is_empty() && self.done.is_multiple_of(PROBE_EVERY)
    }

    /// Periodic drifts. An iteration's velocity updates depend only on the velocities at
    /// its start, the joints' motor impulses and, through their limits' branches, their
    /// limit impulses (there are no contacts). So if the velocities seem to have come back
    /// to those of `p` iterations before (their [`velocity_print`]s are equal; `p` at most
    /// [`HISTORY`]), the next `p` iterations are run as a cycle, recording what each joint's
    /// solve did; if they bring the velocities and the motor impulses back, bit for bit, to
    /// where the cycle started, each later iteration repeats the one `p` before it, as long
    /// as each joint takes the branch it took then ([`limit_drifts`]): those
    /// iterations, up to `iterations` in all, are done as drifts (only the recorded impulse
    /// additions), and the velocities left are those the cycle had at that phase. Bit for
    /// bit what the iterations would do. Whether it did iterations (ran or drifted them, or
    /// ended a joint-less island's, which do nothing): not without a period.
    fn probe(&mut self, iterations: u32) -> bool {
        let n = self.velocities.len();
        let nj = self.joint_count;
        if nj == 0 {
            // Without joints and contacts an iteration does nothing.
            self.done = iterations;
            return true;
        }
        let t = self.done as usize;
        let now = velocity_print(self.velocities);
        let mut slots = 0u16;
        for (s, &q) in self.prints.iter().enumerate() {
            slots |= u16::from(q == now) << s;
        }
        // Boundary `t - p`'s slot is `(c + p) % HISTORY`: bit `p` of `periods` (bit 0 moved
        // to 16), those up to `t`.
        let c = (HISTORY - 1 - t % HISTORY) as u32;
        let periods = u32::from(slots.rotate_right(c));
        let periods = ((periods & !1) | ((periods & 1) << HISTORY)) & ((2 << HISTORY.min(t)) - 2);
        if periods == 0 {
            return false;
        }
        let p = periods.trailing_zeros() as usize;
        let motors: [f32; NJ] = std::array::from_fn(|k| self.iterates[k].motor_impulse);
        for i in 0..p {
            if self.done == iterations {
                return true;
            }
            self.remember();
            for (h, v) in self.cycle.history[i * n..(i + 1) * n].iter_mut().zip(self.velocities.iter()) {
                *h = *v;
            }
            let phase = &mut self.cycle.phases[i * nj..(i + 1) * nj];
            for (d, joint) in phase.iter_mut().zip(&mut self.iterates[..nj]) {
                *d = joint.solve_probed::<true>(self.velocities);
            }
            self.solver.solve_velocity_constraints(self.velocities);
            self.done += 1;
        }
        let back = same_velocities(&self.cycle.history[..n], self.velocities)
            && motors.iter().zip(&self.iterates).all(|(m, j)| m.to_bits() == j.motor_impulse.to_bits());
        if !back {
            return true;
        }
        // A joint's drifts read and change only its own impulses: how many iterations every
        // joint's branches allow (its limit impulse followed alone), then each joint's
        // additions for that many.
        let phases = &self.cycle.phases[..p * nj];
        let next = |ph: usize| if ph + 1 == p { 0 } else { ph + 1 };
        let mut m = (iterations - self.done) as usize;
        for (k, j) in self.iterates[..nj].iter().enumerate() {
            if matches!(j.limit, LimitState::Inactive | LimitState::Equal) {
                continue;
            }
            let mut z = j.impulse.z;
            let mut ph = 0;
            for s in 0..m {
                let d = &phases[ph * nj + k];
                if !limit_drifts(j.limit, z, d) {
                    m = s;
                    break;
                }
                z = if d.reduced { 0.0 } else { z + d.impulse.z };
                ph = next(ph);
            }
        }
        for (k, j) in self.iterates[..nj].iter_mut().enumerate() {
            let mut ph = 0;
            for _ in 0..m {
                j.drift(&phases[ph * nj + k]);
                ph = next(ph);
            }
        }
        self.done += m as u32;
        #[cfg(test)]
        {
            tests::DRIFTS.set(tests::DRIFTS.get() + m as u64);
            if p > 1 {
                tests::CYCLES.set(tests::CYCLES.get() + m as u64);
            }
        }
        let i = m % p;
        if i != 0 {
            for (v, h) in self.velocities.iter_mut().zip(&self.cycle.history[i * n..(i + 1) * n]) {
                *v = *h;
            }
        }
        true
    }

    /// The solve's velocity iterations, up to `iterations` in all.
    #[inline(always)]
    fn iterate_all(&mut self, iterations: u32) {
        if !self.solver.vcs.is_empty() {
            while self.done < iterations {
                self.iterate::<false>();
            }
            return;
        }
        while self.done < iterations {
            if !(self.probe_due() && self.probe(iterations)) {
                self.iterate::<true>();
            }
        }
    }

    /// [`IslandSolve::iterate_all`] of each solve, in lock step: each solve's operations
    /// are its own in its order, but its joint `k` runs beside the other solves' joint `k`,
    /// and its contacts beside theirs (a solve's probing iteration, and its drifts, run
    /// alone). The solves share no data, so each one's chain of dependent operations runs
    /// while the others' wait on their latencies.
    fn iterate_lanes(solves: &mut [Option<Self>], iterations: u32) {
        let joints = solves.iter().flatten().map(|s| s.joint_count).max().unwrap_or(0);
        if solves.iter().flatten().all(|s| !s.solver.vcs.is_empty()) {
            // No solve probes: plain iterations, all in lock step.
            for _ in 0..iterations {
                Self::plain_round(solves, joints, [true; LANES]);
            }
            for s in solves.iter_mut().flatten() {
                s.done = iterations;
            }
            return;
        }
        loop {
            // The solves that take a plain iteration in this round.
            let mut plain = [false; LANES];
            let mut any = false;
            for (i, s) in solves.iter_mut().enumerate() {
                let Some(s) = s.as_mut().filter(|s| s.done < iterations) else { continue };
                any = true;
                // (A probe that finds no period leaves the iteration to the plain round.)
                plain[i] = !(s.probe_due() && s.probe(iterations));
            }
            if !any {
                return;
            }
            Self::plain_round(solves, joints, plain);
            for (s, _) in solves.iter_mut().zip(plain).filter(|&(_, p)| p) {
                s.as_mut().expect("a plain solve is there").done += 1;
            }
        }
    }

    /// One plain velocity iteration of each solve `chosen` marks, in lock step: joint `k`
    /// of each beside the others' joint `k`, then each one's contacts.
    #[inline(always)]
    fn plain_round(solves: &mut [Option<Self>], joints: usize, chosen: [bool; LANES]) {
        for s in solves.iter_mut().zip(chosen).filter_map(|(s, c)| s.as_mut().filter(|_| c)) {
            if s.solver.vcs.is_empty() {
                s.remember();
            }
        }
        for k in 0..joints {
            for s in solves.iter_mut().zip(chosen).filter_map(|(s, c)| s.as_mut().filter(|_| c)) {
                if k < s.joint_count {
                    s.iterates[k].solve(s.velocities);
                }
            }
        }
        for s in solves.iter_mut().zip(chosen).filter_map(|(s, c)| s.as_mut().filter(|_| c)) {
            s.solver.solve_velocity_constraints(s.velocities);
        }
    }
}

impl<const NB: usize, const NC: usize, const NJ: usize> Island<NB, NC, NJ> {
    fn add_body<const NF: usize, const NP: usize>(&mut self, world: &mut World<NB, NF, NC, NJ, NP>, b: usize) {
        world.bodies[b].island_index = self.bodies.len();
        self.bodies.push_back(b as u16);
    }

    fn solve<const NF: usize, const NP: usize>(&self, world: &mut World<NB, NF, NC, NJ, NP>, step: &TimeStep) {
        SCRATCH.with_borrow_mut(|scratch| self.solve_with(world, step, scratch));
    }

    fn solve_with<const NF: usize, const NP: usize>(
        &self,
        world: &mut World<NB, NF, NC, NJ, NP>,
        step: &TimeStep,
        scratch: &mut Scratch,
    ) {
        let mut solve = self.solve_begin(world, step, scratch);
        solve.iterate_all(step.velocity_iterations);
        self.solve_finish(world, step, solve);
    }

    /// `b2Island::Solve` up to its velocity iterations.
    fn solve_begin<'s, const NF: usize, const NP: usize>(
        &self,
        world: &mut World<NB, NF, NC, NJ, NP>,
        step: &TimeStep,
        scratch: &'s mut Scratch,
    ) -> IslandSolve<'s, NJ> {
        let h = step.dt;
        let n = self.bodies.len();
        let (positions, velocities, vcs, pcs, cycle) = scratch.take(n, self.contacts.len(), self.joints.len());
        for (i, &b) in self.bodies.as_slice().iter().enumerate() {
            let body = &mut world.bodies[usize::from(b)];
            let c = body.sweep.c;
            let a = body.sweep.a;
            let mut v = body.linear_velocity;
            let mut w = body.angular_velocity;
            body.sweep.c0 = body.sweep.c;
            body.sweep.a0 = body.sweep.a;
            if body.kind == BodyType::Dynamic {
                v += h * (1.0 * world.gravity + body.inv_mass * body.force);
                w += h * body.inv_i * body.torque;
                v *= clamp(1.0 - h * 0.0, 0.0, 1.0);
                w *= clamp(1.0 - h * 0.0, 0.0, 1.0);
            }
            positions[i] = Position { c, a };
            velocities[i] = Velocity { v, w };
        }
        let mut solver = ContactSolver::new(world, self, step, vcs, pcs);
        solver.initialize_velocity_constraints(world, positions, velocities);
        if step.warm_starting {
            solver.warm_start(velocities);
        }
        let joints = self.joints;
        let mut iterates = [JointIterate::default(); NJ];
        for (k, &j) in joints.as_slice().iter().enumerate() {
            let mut joint = world.joints[usize::from(j)];
            joint.init_velocity_constraints(world, step, positions, velocities);
            iterates[k] = JointIterate::new(&joint, step);
            world.joints[usize::from(j)] = joint;
        }
        IslandSolve {
            positions,
            velocities,
            solver,
            cycle,
            prints: [0; HISTORY],
            iterates,
            joint_count: joints.len(),
            done: 0,
        }
    }

    /// `b2Island::Solve` after its velocity iterations.
    fn solve_finish<const NF: usize, const NP: usize>(
        &self,
        world: &mut World<NB, NF, NC, NJ, NP>,
        step: &TimeStep,
        solve: IslandSolve<'_, NJ>,
    ) {
        let h = step.dt;
        let IslandSolve { positions, velocities, solver, iterates, joint_count, .. } = solve;
        let joints = self.joints;
        for (joint, &j) in iterates[..joint_count].iter().zip(joints.as_slice()) {
            let j = &mut world.joints[usize::from(j)];
            j.impulse = joint.impulse;
            j.motor_impulse = joint.motor_impulse;
        }
        solver.store_impulses(world);
        integrate(positions, velocities, h);
        let mut position_solved = false;
        for _ in 0..step.position_iterations {
            let contacts_okay = solver.solve_position_constraints(positions, None);
            let mut joints_okay = true;
            for &j in joints.as_slice() {
                let joint_okay = world.joints[usize::from(j)].solve_position_constraints(positions);
                joints_okay = joints_okay && joint_okay;
            }
            if contacts_okay && joints_okay {
                position_solved = true;
                break;
            }
        }
        for (i, &b) in self.bodies.as_slice().iter().enumerate() {
            let b = usize::from(b);
            let body = &mut world.bodies[b];
            body.sweep.c = positions[i].c;
            body.sweep.a = positions[i].a;
            body.linear_velocity = velocities[i].v;
            body.angular_velocity = velocities[i].w;
            world.synchronize_transform(b);
        }
        // allowSleep
        let mut min_sleep_time = f32::MAX;
        let lin_tol_sqr = LINEAR_SLEEP_TOLERANCE * LINEAR_SLEEP_TOLERANCE;
        let ang_tol_sqr = ANGULAR_SLEEP_TOLERANCE * ANGULAR_SLEEP_TOLERANCE;
        for &b in self.bodies.as_slice() {
            let body = &mut world.bodies[usize::from(b)];
            if body.kind == BodyType::Static {
                continue;
            }
            if body.angular_velocity * body.angular_velocity > ang_tol_sqr
                || dot(body.linear_velocity, body.linear_velocity) > lin_tol_sqr
            {
                body.sleep_time = 0.0;
                min_sleep_time = 0.0;
            } else {
                body.sleep_time += h;
                min_sleep_time = min(min_sleep_time, body.sleep_time);
            }
        }
        if min_sleep_time >= TIME_TO_SLEEP && position_solved {
            for &b in self.bodies.as_slice() {
                world.sleep(usize::from(b));
            }
        }
    }

    fn solve_toi<const NF: usize, const NP: usize>(
        &self,
        world: &mut World<NB, NF, NC, NJ, NP>,
        sub_step: &TimeStep,
        toi_a: usize,
        toi_b: usize,
    ) {
        SCRATCH.with_borrow_mut(|scratch| self.solve_toi_with(world, sub_step, toi_a, toi_b, scratch));
    }

    fn solve_toi_with<const NF: usize, const NP: usize>(
        &self,
        world: &mut World<NB, NF, NC, NJ, NP>,
        sub_step: &TimeStep,
        toi_a: usize,
        toi_b: usize,
        scratch: &mut Scratch,
    ) {
        let n = self.bodies.len();
        let (positions, velocities, vcs, pcs, _) = scratch.take(n, self.contacts.len(), 0);
        for (i, &b) in self.bodies.as_slice().iter().enumerate() {
            let body = &world.bodies[usize::from(b)];
            positions[i] = Position { c: body.sweep.c, a: body.sweep.a };
            velocities[i] = Velocity { v: body.linear_velocity, w: body.angular_velocity };
        }
        let mut solver = ContactSolver::new(world, self, sub_step, vcs, pcs);
        for _ in 0..sub_step.position_iterations {
            if solver.solve_position_constraints(positions, Some((toi_a, toi_b))) {
                break;
            }
        }
        for t in [toi_a, toi_b] {
            let body = &mut world.bodies[usize::from(self.bodies.as_slice()[t])];
            body.sweep.c0 = positions[t].c;
            body.sweep.a0 = positions[t].a;
        }
        solver.initialize_velocity_constraints(world, positions, velocities);
        for _ in 0..sub_step.velocity_iterations {
            solver.solve_velocity_constraints(velocities);
        }
        let h = sub_step.dt;
        integrate(positions, velocities, h);
        for (i, &b) in self.bodies.as_slice().iter().enumerate() {
            let b = usize::from(b);
            let body = &mut world.bodies[b];
            body.sweep.c = positions[i].c;
            body.sweep.a = positions[i].a;
            body.linear_velocity = velocities[i].v;
            body.angular_velocity = velocities[i].w;
            world.synchronize_transform(b);
        }
    }
}

/// The relative velocity `v_b + w_b x r_b - v_a - w_a x r_a` at a contact point, in Box2D's
/// order; with a [`Fixed`] body (`FIX` 1: a, 2: b) its constant part read instead.
#[inline(always)]
fn relative_velocity<const FIX: u8>(vcp: &VelocityPoint, a: Velocity, b: Velocity) -> Vec2 {
    let (r_a, r_b) = (vcp.r_a, vcp.r_b);
    match FIX {
        // `- v_a` with `v_a` `+0.0` is the identity.
        1 => b.v + cross_sv(b.w, r_b) - vcp.fixed_dv,
        2 => vcp.fixed_dv - a.v - cross_sv(a.w, r_a),
        _ => b.v + cross_sv(b.w, r_b) - a.v - cross_sv(a.w, r_a),
    }
}

/// The impulse `p` at a contact point applied to its two bodies (`mass`: their inverse
/// masses and inertias, a's then b's), but not to a [`Fixed`] body (`FIX` 1: a, 2: b).
#[inline(always)]
fn apply_impulse<const FIX: u8>(
    mass: (f32, f32, f32, f32),
    vcp: &VelocityPoint,
    p: Vec2,
    a: &mut Velocity,
    b: &mut Velocity,
) {
    let (ma, ia, mb, ib) = mass;
    if FIX != 1 {
        a.v -= ma * p;
        a.w -= ia * cross(vcp.r_a, p);
    }
    if FIX != 2 {
        b.v += mb * p;
        b.w += ib * cross(vcp.r_b, p);
    }
}

/// `b2ContactSolver::SolveVelocityConstraints` for one contact (`FIX`: its [`Fixed`] body,
/// 0 none, 1 a, 2 b, whose updates are left out).
#[inline(always)]
fn solve_contact<const FIX: u8>(vc: &mut VelocityConstraint, velocities: &mut [Velocity]) {
    let vc_mass = (vc.inv_mass_a, vc.inv_i_a, vc.inv_mass_b, vc.inv_i_b);
    let (ma, ia, mb, ib) = vc_mass;
    let mut a = velocities[vc.index_a];
    let mut b = velocities[vc.index_b];
    let normal = vc.normal;
    let tangent = cross_vs(normal, 1.0);
    let friction = vc.friction;
    for vcp in &mut vc.points[..vc.point_count] {
        let dv = relative_velocity::<FIX>(vcp, a, b);
        let vt = dot(dv, tangent) - 0.0;
        let mut lambda = vcp.tangent_mass * (-vt);
        let max_friction = friction * vcp.normal_impulse;
        let new_impulse = clamp(vcp.tangent_impulse + lambda, -max_friction, max_friction);
        lambda = new_impulse - vcp.tangent_impulse;
        vcp.tangent_impulse = new_impulse;
        let p = lambda * tangent;
        apply_impulse::<FIX>(vc_mass, vcp, p, &mut a, &mut b);
    }
    if vc.point_count == 1 {
        let vcp = &mut vc.points[0];
        let dv = relative_velocity::<FIX>(vcp, a, b);
        let vn = dot(dv, normal);
        let mut lambda = -vcp.normal_mass * (vn - vcp.velocity_bias);
        let new_impulse = max(vcp.normal_impulse + lambda, 0.0);
        lambda = new_impulse - vcp.normal_impulse;
        vcp.normal_impulse = new_impulse;
        let p = lambda * normal;
        apply_impulse::<FIX>(vc_mass, vcp, p, &mut a, &mut b);
    } else {
        let (cp1, cp2) = (vc.points[0], vc.points[1]);
        let a0 = v2(cp1.normal_impulse, cp2.normal_impulse);
        let dv1 = relative_velocity::<FIX>(&cp1, a, b);
        let dv2 = relative_velocity::<FIX>(&cp2, a, b);
        let vn1 = dot(dv1, normal);
        let vn2 = dot(dv2, normal);
        let mut rhs = v2(vn1 - cp1.velocity_bias, vn2 - cp2.velocity_bias);
        rhs -= vc.k.mul(a0);
        // The block solver's four cases, in Box2D's order.
        let mut chosen = None;
        let x = -vc.normal_mass.mul(rhs);
        if x.x >= 0.0 && x.y >= 0.0 {
            chosen = Some(x);
        } else {
            let x = v2(-cp1.normal_mass * rhs.x, 0.0);
            let vn2 = vc.k.ex.y * x.x + rhs.y;
            if x.x >= 0.0 && vn2 >= 0.0 {
                chosen = Some(x);
            } else {
                let x = v2(0.0, -cp2.normal_mass * rhs.y);
                let vn1 = vc.k.ey.x * x.y + rhs.x;
                if x.y >= 0.0 && vn1 >= 0.0 {
                    chosen = Some(x);
                } else if rhs.x >= 0.0 && rhs.y >= 0.0 {
                    chosen = Some(v2(0.0, 0.0));
                }
            }
        }
        if let Some(x) = chosen {
            let d = x - a0;
            let p1 = d.x * normal;
            let p2 = d.y * normal;
            if FIX != 1 {
                a.v -= ma * (p1 + p2);
                a.w -= ia * (cross(cp1.r_a, p1) + cross(cp2.r_a, p2));
            }
            if FIX != 2 {
                b.v += mb * (p1 + p2);
                b.w += ib * (cross(cp1.r_b, p1) + cross(cp2.r_b, p2));
            }
            vc.points[0].normal_impulse = x.x;
            vc.points[1].normal_impulse = x.y;
        }
    }
    if FIX != 1 {
        velocities[vc.index_a] = a;
    }
    if FIX != 2 {
        velocities[vc.index_b] = b;
    }
}

/// The island's position integration, with Box2D's caps on translation and rotation.
fn integrate(positions: &mut [Position], velocities: &mut [Velocity], h: f32) {
    for (p, vel) in positions.iter_mut().zip(velocities.iter_mut()) {
        let (mut c, mut a, mut v, mut w) = (p.c, p.a, vel.v, vel.w);
        let translation = h * v;
        if dot(translation, translation) > MAX_TRANSLATION_SQUARED {
            let ratio = MAX_TRANSLATION / translation.length();
            v *= ratio;
        }
        let rotation = h * w;
        if rotation * rotation > MAX_ROTATION_SQUARED {
            let ratio = MAX_ROTATION / abs(rotation);
            w *= ratio;
        }
        c += h * v;
        a += h * w;
        *p = Position { c, a };
        *vel = Velocity { v, w };
    }
}

// The world as words, for pickling (`world/words.rs`).
mod words;

#[cfg(test)]
mod tests;
