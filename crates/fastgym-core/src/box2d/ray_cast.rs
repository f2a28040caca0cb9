//! Ray casts (Box2D 2.3.0's `b2EdgeShape::RayCast`, `b2PolygonShape::RayCast` and the
//! world's `RayCast` with a callback that clips the ray to each hit), for BipedalWalker's
//! lidar.
//!
//! `b2World::RayCast` walks the broad phase's tree and reports every fixture the ray (as
//! clipped so far) hits; a callback that returns the hit's fraction clips the ray there, so
//! later fixtures are hit only nearer. Gymnasium's lidar callback does that for fixtures
//! in category 1 (and returns -1, "ignore", for others): what it keeps is the nearest hit.
//! Each shape's test takes the current clip (`maxFraction`) and its fraction does not
//! depend on it, so testing the fixtures in any order with the same clipping keeps the
//! same nearest fraction; the tree's own order is not needed.

use super::collision::{Polygon, Shape};
use super::math::*;

/// `b2EdgeShape::RayCast`: the fraction along `p1 -> p2` where the ray crosses the edge, if
/// it does at a fraction in `[0, max_fraction]`.
// Box2D's comparisons as written (a range's `contains` would differ for a NaN).
#[allow(clippy::manual_range_contains)]
pub fn ray_cast_edge(v1: Vec2, v2_: Vec2, xf: &Transform, p1: Vec2, p2: Vec2, max_fraction: f32) -> Option<f32> {
    let p1 = xf.q.mul_t(p1 - xf.p);
    let p2 = xf.q.mul_t(p2 - xf.p);
    let d = p2 - p1;
    let e = v2_ - v1;
    let mut normal = v2(e.y, -e.x);
    normal.normalize();
    let numerator = dot(normal, v1 - p1);
    let denominator = dot(normal, d);
    if denominator == 0.0 {
        return None;
    }
    let t = numerator / denominator;
    if t < 0.0 || max_fraction < t {
        return None;
    }
    let q = p1 + t * d;
    let r = v2_ - v1;
    let rr = dot(r, r);
    if rr == 0.0 {
        return None;
    }
    let s = dot(q - v1, r) / rr;
    if s < 0.0 || 1.0 < s {
        return None;
    }
    Some(t)
}

/// `b2PolygonShape::RayCast`: the fraction where the ray enters the polygon, if it does in
/// `[0, max_fraction]` (a ray starting inside reports nothing).
pub fn ray_cast_polygon(poly: &Polygon, xf: &Transform, p1: Vec2, p2: Vec2, max_fraction: f32) -> Option<f32> {
    let p1 = xf.q.mul_t(p1 - xf.p);
    let p2 = xf.q.mul_t(p2 - xf.p);
    let d = p2 - p1;
    let mut lower = 0.0f32;
    let mut upper = max_fraction;
    let mut entered = false;
    for i in 0..poly.count {
        let numerator = dot(poly.normals[i], poly.vertices[i] - p1);
        let denominator = dot(poly.normals[i], d);
        if denominator == 0.0 {
            if numerator < 0.0 {
                return None;
            }
        } else if denominator < 0.0 && numerator < lower * denominator {
            lower = numerator / denominator;
            entered = true;
        } else if denominator > 0.0 && numerator < upper * denominator {
            upper = numerator / denominator;
        }
        if upper < lower {
            return None;
        }
    }
    entered.then_some(lower)
}

/// A shape's ray cast (circles are not needed by the envs and report nothing).
pub fn ray_cast_shape(shape: &Shape, xf: &Transform, p1: Vec2, p2: Vec2, max_fraction: f32) -> Option<f32> {
    match shape {
        Shape::Edge { v1, v2 } => ray_cast_edge(*v1, *v2, xf, p1, p2, max_fraction),
        Shape::Polygon(poly) => ray_cast_polygon(poly, xf, p1, p2, max_fraction),
        Shape::Circle { .. } => None,
    }
}

impl<const NB: usize, const NF: usize, const NC: usize, const NJ: usize, const NP: usize>
    super::world::World<NB, NF, NC, NJ, NP>
{
    /// `b2World::RayCast(callback, p1, p2)` with Gymnasium's lidar callback: the fraction of
    /// the nearest hit on a fixture whose category has a bit of `category_mask` (1.0 if none).
    pub fn ray_cast_nearest(&self, p1: Vec2, p2: Vec2, category_mask: u16) -> f32 {
        self.ray_casts_nearest(p1, &[p2], category_mask)[0]
    }

    /// [`Self::ray_cast_nearest`] from `p1` to each of `ends` (the lidar's rays share their
    /// start), each the same fraction as the ray alone.
    ///
    /// Like `b2World::RayCast`, which walks only the tree's boxes the ray crosses, a fixture
    /// is tested only if its fat box (the broad phase's, which holds the fixture's shape
    /// where its body is) overlaps the ray's bounding box. That test is looser than Box2D's
    /// (a box, not the segment against the box) and the fat box has a 0.1 m margin, so it
    /// drops only fixtures the ray cannot hit; the fraction kept is the nearest hit whatever
    /// the order (see the module docs), so it is the same as testing every fixture.
    pub fn ray_casts_nearest<const R: usize>(&self, p1: Vec2, ends: &[Vec2; R], category_mask: u16) -> [f32; R] {
        let finite = |v: Vec2| v.x.is_finite() && v.y.is_finite();
        if !(finite(p1) && ends.iter().all(|&e| finite(e))) {
            // The boxes below assume ordered coordinates; a NaN ray tests every fixture.
            return std::array::from_fn(|r| self.nearest_hit(p1, ends[r], category_mask, None));
        }
        // The fixtures whose fat box meets the box around all the rays.
        let all = ends
            .iter()
            .fold(Aabb { lower: p1, upper: p1 }, |b, &e| Aabb { lower: vmin(b.lower, e), upper: vmax(b.upper, e) });
        let mut near = [0u16; NF];
        let mut count = 0;
        for (i, f) in self.fixtures[..self.fixture_count()].iter().enumerate() {
            if f.used && f.def.category_bits & category_mask != 0 && test_overlap(self.fat_aabb(i), &all) {
                near[count] = i as u16;
                count += 1;
            }
        }
        let near = &near[..count];
        std::array::from_fn(|r| self.nearest_hit(p1, ends[r], category_mask, Some(near)))
    }

    /// One ray's nearest hit among `candidates` (every fixture if None).
    fn nearest_hit(&self, p1: Vec2, p2: Vec2, category_mask: u16, candidates: Option<&[u16]>) -> f32 {
        let ray = Aabb { lower: vmin(p1, p2), upper: vmax(p1, p2) };
        let mut fraction = 1.0f32;
        let mut test = |i: usize| {
            let f = &self.fixtures[i];
            if !f.used || f.def.category_bits & category_mask == 0 {
                return false;
            }
            if candidates.is_some() && !test_overlap(self.fat_aabb(i), &ray) {
                return false;
            }
            let xf = &self.bodies[usize::from(f.body)].xf;
            if let Some(t) = ray_cast_shape(&f.def.shape, xf, p1, p2, fraction) {
                fraction = t;
                // The tree stops at a callback's 0.
                return t == 0.0;
            }
            false
        };
        match candidates {
            Some(near) => {
                for &i in near {
                    if test(usize::from(i)) {
                        break;
                    }
                }
            }
            None => {
                for i in 0..self.fixture_count() {
                    if test(i) {
                        break;
                    }
                }
            }
        }
        fraction
    }
}

#[cfg(test)]
mod tests {
    use super::super::collision::{Polygon, Shape};
    use super::super::math::{v2, Vec2};
    use super::super::world::{BodyType, FixtureDef, World};

    /// A world built here: static ground edges and boxes, and dynamic boxes and circles
    /// dropped onto them (some in category 2), so that the dynamic fixtures move and their
    /// fat boxes lag behind them as the broad phase keeps them.
    fn falling_world(seed: u32) -> (World<16, 32, 64, 4, 64>, Vec<u8>) {
        let mut w = World::<16, 32, 64, 4, 64>::new(v2(0.0, -10.0));
        let ground = w.create_body(BodyType::Static, Vec2::ZERO, 0.0).unwrap();
        for i in 0..10 {
            let (x0, x1) = (i as f32 * 2.0, (i + 1) as f32 * 2.0);
            let (y0, y1) =
                (((i * 7 + seed as usize) % 5) as f32 * 0.3, (((i + 1) * 7 + seed as usize) % 5) as f32 * 0.3);
            w.create_fixture(ground, FixtureDef::new(Shape::Edge { v1: v2(x0, y0), v2: v2(x1, y1) })).unwrap();
        }
        let post = w.create_body(BodyType::Static, v2(9.0, 2.0), 0.3).unwrap();
        w.create_fixture(post, FixtureDef::new(Shape::Polygon(Polygon::boxed(0.4, 1.2)))).unwrap();
        let mut dynamic = Vec::new();
        for k in 0..6u32 {
            let x = 1.5 + 3.0 * k as f32 + 0.1 * seed as f32;
            let b = w.create_body(BodyType::Dynamic, v2(x, 4.0 + k as f32 * 0.7), 0.2 * k as f32).unwrap();
            let shape = if k % 3 == 2 {
                Shape::Circle { p: Vec2::ZERO, radius: 0.5 }
            } else {
                Shape::Polygon(Polygon::boxed(0.6, 0.3 + 0.1 * k as f32))
            };
            let def =
                FixtureDef { density: 1.0, category_bits: if k % 2 == 0 { 1 } else { 2 }, ..FixtureDef::new(shape) };
            w.create_fixture(b, def).unwrap();
            dynamic.push(b);
        }
        (w, dynamic)
    }

    /// The pruned casts keep the fraction that testing every fixture gives, bit for bit:
    /// rays in every direction, from points along the ground and from above each dynamic
    /// body, at every step of the bodies' fall, for each category mask (mask 2 sees only
    /// dynamic boxes, so its hits are on fixtures that moved).
    #[test]
    fn pruned_ray_casts_equal_testing_every_fixture() {
        let (mut hits, mut misses, mut dynamic_hits) = (0, 0, 0);
        for seed in 0..3 {
            let (mut w, dynamic) = falling_world(seed);
            for step in 0..90 {
                w.step(1.0 / 50.0, 8, 3).unwrap();
                let mut starts: Vec<Vec2> = (0..12).map(|i| v2(i as f32 * 1.7, 2.5 + (i % 4) as f32 * 0.6)).collect();
                starts.extend(dynamic.iter().map(|&b| w.bodies[usize::from(b)].xf.p + v2(0.3, 2.0)));
                for (i, &p1) in starts.iter().enumerate() {
                    let ends: [Vec2; 16] = std::array::from_fn(|k| {
                        let t = k as f32 * 0.4 + 0.05 * step as f32;
                        p1 + 6.0 * v2(t.sin(), -t.cos())
                    });
                    for mask in [1u16, 2, 3] {
                        let pruned = w.ray_casts_nearest(p1, &ends, mask);
                        for (k, &end) in ends.iter().enumerate() {
                            let every = w.nearest_hit(p1, end, mask, None);
                            assert_eq!(pruned[k].to_bits(), every.to_bits(), "seed {seed}, step {step}, ray {i}/{k}");
                            if every < 1.0 {
                                hits += 1;
                                // Only the dynamic boxes are in category 2.
                                if mask == 2 {
                                    dynamic_hits += 1;
                                }
                            } else {
                                misses += 1;
                            }
                        }
                    }
                }
            }
        }
        assert!(hits > 5_000 && misses > 5_000 && dynamic_hits > 500, "{hits} {misses} {dynamic_hits}");
    }
}
