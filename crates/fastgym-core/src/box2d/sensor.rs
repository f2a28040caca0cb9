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
//! The proxy ids that order the pairs of one call are those of a fresh `b2DynamicTree`
//! where the sensors were made first: sensor `i` before every world fixture, in order. This
//! is what a world gets whose bodies were never destroyed.

use super::collision::{distance_cores, Polygon, Proxy, Shape, SimplexCache};
use super::math::{test_overlap as boxes_overlap, v2, Aabb, Transform, EPSILON};
use super::world::World;

const AABB_EXTENSION: f32 = 0.1;

/// The fat box of a sensor's polygon on a static body at the origin (its proxy's box).
pub fn static_fat_box(polygon: &Polygon) -> Aabb {
    let aabb = Shape::Polygon(*polygon).compute_aabb(&Transform::default());
    let r = v2(AABB_EXTENSION, AABB_EXTENSION);
    Aabb { lower: aabb.lower - r, upper: aabb.upper + r }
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
    pub fixture: u8,
    pub sensor: u16,
    pub touching: bool,
}

/// A listener's call: `BeginContact` (`begin`) or `EndContact` between `fixture` and `sensor`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SensorEvent {
    pub fixture: u8,
    pub sensor: u16,
    pub begin: bool,
}

/// The sensor contacts, newest first, in fixed storage.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorContacts<const N: usize> {
    len: usize,
    items: [SensorContact; N],
}

impl<const N: usize> Default for SensorContacts<N> {
    fn default() -> Self {
        SensorContacts { len: 0, items: [SensorContact::default(); N] }
    }
}

/// Why the contacts cannot be kept: more than the storage holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TooManyContacts;

impl<const N: usize> SensorContacts<N> {
    pub fn as_slice(&self) -> &[SensorContact] {
        &self.items[..self.len]
    }

    fn exists(&self, fixture: u8, sensor: u16) -> bool {
        self.as_slice().iter().any(|c| c.fixture == fixture && c.sensor == sensor)
    }

    /// `FindNewContacts` for the pairs of the world fixtures `moved` (or, `all`, every
    /// fixture of the world: the first step after fixtures were made) with the sensors whose
    /// fat boxes `sensor_fat` holds.
    pub fn find_new(
        &mut self,
        world: &World,
        fixtures: &[u8],
        moved: &[bool],
        sensor_fat: &[Aabb],
    ) -> Result<(), TooManyContacts> {
        // Sensor proxies come before every fixture's, so pairs sort by sensor, then fixture.
        for (s, fat) in sensor_fat.iter().enumerate() {
            for (k, &f) in fixtures.iter().enumerate() {
                if !moved[k] || !boxes_overlap(&world.fat_box(f), fat) || self.exists(f, s as u16) {
                    continue;
                }
                if self.len == N {
                    return Err(TooManyContacts);
                }
                self.items.copy_within(0..self.len, 1);
                self.items[0] = SensorContact { fixture: f, sensor: s as u16, touching: false };
                self.len += 1;
            }
        }
        Ok(())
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
        while i < self.len {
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
                self.items.copy_within(i + 1..self.len, i);
                self.len -= 1;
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

#[cfg(test)]
mod tests {
    use super::super::collision::POLYGON_RADIUS;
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
