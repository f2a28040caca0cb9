//! Sensor fixtures on static bodies, beside a [`World`]: what CarRacing's tiles are (static
//! polygon sensors, many of them, touched by the fixtures of the world's dynamic bodies).
//!
//! A sensor contact takes no part in the solver, the islands or the time of impact (Box2D
//! skips sensors in all three), so the tiles need not be in the world's storage: only the
//! contacts' life cycle is reproduced here, as `b2ContactManager` runs it:
//! - a contact is made by `FindNewContacts` for a pair whose fat boxes overlap, when one of
//!   the two proxies moved (the world's first step after fixtures were made, or a dynamic
//!   fixture whose box left its fat box in the last `SynchronizeFixtures`); the pairs of one
//!   call are made in the order of their sorted proxy ids, each put first in the list;
//! - `Collide` walks the list from the newest: a contact of a sleeping body is skipped, one
//!   whose fat boxes no longer overlap is destroyed (an `EndContact` if it was touching),
//!   the others are updated: touching is `b2TestOverlap` of the two shapes (GJK with the
//!   polygons' radii), and a change of it is a `BeginContact` or an `EndContact`.
//!
//! The proxy ids that order the pairs of one call are those of the broad phase of the world
//! the sensors would share with the fixtures: [`ProxyIds`] keeps that `b2DynamicTree` (the
//! sensors' leaves and the fixtures', made, moved and destroyed in the reference's order),
//! so the ids are the reference's whatever the world's history (a world kept across
//! episodes hands new proxies the nodes the last episode freed).

use super::collision::{distance_cores, Polygon, Proxy, Shape, SimplexCache};
use super::math::{test_overlap as boxes_overlap, Aabb, Rot, Transform, EPSILON};
use super::snapshot::{Reader, Words};
use super::tree::Tree;
use super::world::World;

/// The proxy ids of a broad phase holding `S` sensors and `F` world fixtures (`N` tree
/// nodes: twice the proxies), as the reference's one world numbers them. The world keeps its
/// own tree for its own pairs; this one only numbers the proxies, which orders the pairs of
/// one `FindNewContacts`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProxyIds<const N: usize, const S: usize, const F: usize> {
    tree: Tree<N>,
    sensors: [u16; S],
    fixtures: [u16; F],
}

impl<const N: usize, const S: usize, const F: usize> Default for ProxyIds<N, S, F> {
    fn default() -> Self {
        ProxyIds { tree: Tree::default(), sensors: [0; S], fixtures: [0; F] }
    }
}

impl<const N: usize, const S: usize, const F: usize> ProxyIds<N, S, F> {
    /// `CreateProxy` for sensor `i`'s polygon on a static body at the origin; its fat box.
    pub fn create_sensor(&mut self, i: usize, polygon: &Polygon) -> Aabb {
        assert!(self.tree.has_room(1), "N holds S + F proxies");
        let aabb = Shape::Polygon(*polygon).compute_aabb(&Transform::default());
        let id = self.tree.create_proxy(&aabb, i as u16);
        self.sensors[i] = id;
        self.tree.nodes[usize::from(id)].aabb
    }

    /// `CreateProxy` for the world's `fixture`, the `k`-th of `F` (its body where it is now).
    pub fn create_fixture(&mut self, k: usize, world: &World, fixture: u16) {
        assert!(self.tree.has_room(1), "N holds S + F proxies");
        let fx = &world.fixtures[usize::from(fixture)];
        let aabb = fx.def.shape.compute_aabb(&world.bodies[usize::from(fx.body)].xf);
        self.fixtures[k] = self.tree.create_proxy(&aabb, (S + k) as u16);
    }

    /// `b2Body::SynchronizeFixtures`' `MoveProxy` of the world's `fixture`, the `k`-th,
    /// after a step: whether its proxy moved (the world's own proxy moved alike).
    pub fn synchronize(&mut self, k: usize, world: &World, fixture: u16) -> bool {
        let fx = &world.fixtures[usize::from(fixture)];
        let body = &world.bodies[usize::from(fx.body)];
        let q1 = Rot::new(body.sweep.a0);
        let xf1 = Transform { p: body.sweep.c0 - q1.mul(body.sweep.local_center), q: q1 };
        let aabb = Aabb::combine(&fx.def.shape.compute_aabb(&xf1), &fx.def.shape.compute_aabb(&body.xf));
        self.tree.move_proxy(self.fixtures[k], &aabb, body.xf.p - xf1.p)
    }

    /// `DestroyProxy` of sensor `i`.
    pub fn destroy_sensor(&mut self, i: usize) {
        self.tree.destroy_proxy(self.sensors[i]);
    }

    /// `DestroyProxy` of the `k`-th fixture.
    pub fn destroy_fixture(&mut self, k: usize) {
        self.tree.destroy_proxy(self.fixtures[k]);
    }

    /// The pair of sensor `i` and fixture `k` as `UpdatePairs` sorts it: (lower id, higher).
    pub fn pair(&self, i: usize, k: usize) -> (u16, u16) {
        let (a, b) = (self.sensors[i], self.fixtures[k]);
        (a.min(b), a.max(b))
    }
}

/// `b2TestOverlap(shapeA, 0, shapeB, 0, xfA, xfB)`: whether two shapes, with their radii,
/// are less than `10 * b2_epsilon` apart (`b2Distance` from an empty cache).
pub fn shapes_overlap(a: &Shape, xf_a: &Transform, b: &Shape, xf_b: &Transform) -> bool {
    let (pa, pb) = (Proxy::of(a), Proxy::of(b));
    let mut cache = SimplexCache::default();
    let mut d = distance_cores(&mut cache, &pa, xf_a, &pb, xf_b);
    let r = pa.radius + pb.radius;
    if d > r && d > EPSILON {
        d -= r;
    } else {
        d = 0.0;
    }
    d < 10.0 * EPSILON
}

/// A contact between a world fixture and a sensor.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SensorContact {
    pub fixture: u16,
    pub sensor: u16,
    pub touching: bool,
}

/// A listener's call: `BeginContact` (`begin`) or `EndContact` between `fixture` and `sensor`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SensorEvent {
    pub fixture: u16,
    pub sensor: u16,
    pub begin: bool,
}

/// The sensor contacts, newest first. The list grows as contacts are made: a world
/// fixture can touch every sensor at once, so no fixed bound would hold every case.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SensorContacts {
    items: Vec<SensorContact>,
}

impl SensorContacts {
    pub fn as_slice(&self) -> &[SensorContact] {
        &self.items
    }

    fn exists(&self, fixture: u16, sensor: u16) -> bool {
        self.items.iter().any(|c| c.fixture == fixture && c.sensor == sensor)
    }

    /// `FindNewContacts` for the pairs of the world fixtures whose proxies `moved` (all of
    /// them in the first step after they were made) with the sensors whose fat boxes
    /// `sensor_fat` holds: those not in contact yet are made in the order of their proxy ids
    /// (`ids`), each put first.
    pub fn find_new<const NT: usize, const S: usize, const F: usize>(
        &mut self,
        world: &World,
        fixtures: &[u16; F],
        moved: &[bool; F],
        sensor_fat: &[Aabb],
        ids: &ProxyIds<NT, S, F>,
    ) {
        // Empty (no allocation) in the steps that make no contact, most of them.
        let mut pairs: Vec<((u16, u16), u16, u16)> = Vec::new();
        for (s, fat) in sensor_fat.iter().enumerate() {
            for (k, &f) in fixtures.iter().enumerate() {
                if !moved[k] || !boxes_overlap(&world.fat_box(f), fat) || self.exists(f, s as u16) {
                    continue;
                }
                pairs.push((ids.pair(s, k), f, s as u16));
            }
        }
        if pairs.is_empty() {
            return;
        }
        pairs.sort_unstable_by_key(|p| p.0);
        // Each is put first: the list begins with the last pair, backwards.
        let made = pairs.iter().rev().map(|&(_, f, s)| SensorContact { fixture: f, sensor: s, touching: false });
        self.items.splice(0..0, made);
    }

    /// `Collide` over the sensor contacts: `sensor_fat` and `sensor_polygon` give each
    /// sensor's fat box and polygon (at the origin); the listener's calls go to `on_event`
    /// in order.
    pub fn collide(
        &mut self,
        world: &World,
        sensor_fat: &[Aabb],
        sensor_polygon: impl Fn(u16) -> Polygon,
        mut on_event: impl FnMut(SensorEvent),
    ) {
        let mut i = 0;
        while i < self.items.len() {
            let c = self.items[i];
            let fx = &world.fixtures[usize::from(c.fixture)];
            let body = &world.bodies[usize::from(fx.body)];
            if !body.awake {
                i += 1;
                continue;
            }
            if !boxes_overlap(&world.fat_box(c.fixture), &sensor_fat[usize::from(c.sensor)]) {
                if c.touching {
                    on_event(SensorEvent { fixture: c.fixture, sensor: c.sensor, begin: false });
                }
                self.items.remove(i);
                continue;
            }
            let tile = Shape::Polygon(sensor_polygon(c.sensor));
            let touching = shapes_overlap(&fx.def.shape, &body.xf, &tile, &Transform::default());
            if touching != c.touching {
                self.items[i].touching = touching;
                on_event(SensorEvent { fixture: c.fixture, sensor: c.sensor, begin: touching });
            }
            i += 1;
        }
    }
}

// The snapshot (an env's pickle) of the sensors' state, word for word.

crate::box2d::snapshot::words_struct!(SensorContact { fixture, sensor, touching });

impl<const N: usize, const S: usize, const F: usize> Words for ProxyIds<N, S, F> {
    fn put(&self, out: &mut Vec<u32>) {
        let ProxyIds { tree, sensors, fixtures } = self;
        tree.put(out);
        sensors.put(out);
        fixtures.put(out);
    }
    fn take(r: &mut Reader) -> Option<Self> {
        let p = ProxyIds { tree: Words::take(r)?, sensors: Words::take(r)?, fixtures: Words::take(r)? };
        p.sensors.iter().chain(&p.fixtures).all(|&id| usize::from(id) < N || id == super::tree::NULL).then_some(p)
    }
}

/// The count, then the contacts newest first (only those made).
impl Words for SensorContacts {
    fn put(&self, out: &mut Vec<u32>) {
        let SensorContacts { items } = self;
        items.put(out);
    }
    fn take(r: &mut Reader) -> Option<Self> {
        Some(SensorContacts { items: Words::take(r)? })
    }
}

#[cfg(test)]
mod tests {
    use super::super::collision::POLYGON_RADIUS;
    use super::super::math::v2;
    use super::*;

    #[test]
    fn squares_overlap_within_the_radii_and_not_beyond() {
        let a = Shape::Polygon(Polygon::boxed(1.0, 1.0));
        let at = |x: f32| Transform { p: v2(x, 0.0), ..Transform::default() };
        assert!(shapes_overlap(&a, &at(0.0), &a, &at(1.5)));
        // Edges 0.015 apart: inside the two radii (0.02).
        assert!(shapes_overlap(&a, &at(0.0), &a, &at(2.015)));
        assert!(!shapes_overlap(&a, &at(0.0), &a, &at(2.03)));
        assert_eq!(2.0 * POLYGON_RADIUS, 0.02);
    }
}
