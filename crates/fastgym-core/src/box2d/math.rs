//! Box2D 2.3's vector algebra in float32, each operation in Box2D's order (no fused
//! multiply-adds: Rust never contracts, and the wheel of pybox2d 2.3.10 is built for plain
//! x86-64 SSE2, without FMA). `sinf`/`cosf` are the C library's, as Box2D calls them.

use std::ops::{Add, AddAssign, Mul, MulAssign, Neg, Sub, SubAssign};

/// `FLT_EPSILON`.
pub const EPSILON: f32 = f32::EPSILON;
/// `b2_pi` (`3.14159265359f`, which rounds to the same float32 as `std::f32::consts::PI`).
pub const PI: f32 = std::f32::consts::PI;
/// `b2Vec2`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Vec2 {
    pub x: f32,
    pub y: f32,
}

#[inline(always)]
pub const fn v2(x: f32, y: f32) -> Vec2 {
    Vec2 { x, y }
}

impl Vec2 {
    pub const ZERO: Vec2 = v2(0.0, 0.0);

    #[inline(always)]
    pub fn length(self) -> f32 {
        (self.x * self.x + self.y * self.y).sqrt()
    }

    #[inline(always)]
    pub fn length_squared(self) -> f32 {
        self.x * self.x + self.y * self.y
    }

    /// Normalises in place and returns the length (0 and unchanged below `FLT_EPSILON`).
    #[inline(always)]
    pub fn normalize(&mut self) -> f32 {
        let length = self.length();
        if length < EPSILON {
            return 0.0;
        }
        let inv = 1.0 / length;
        self.x *= inv;
        self.y *= inv;
        length
    }
}

impl Add for Vec2 {
    type Output = Vec2;
    #[inline(always)]
    fn add(self, b: Vec2) -> Vec2 {
        v2(self.x + b.x, self.y + b.y)
    }
}

impl Sub for Vec2 {
    type Output = Vec2;
    #[inline(always)]
    fn sub(self, b: Vec2) -> Vec2 {
        v2(self.x - b.x, self.y - b.y)
    }
}

impl Neg for Vec2 {
    type Output = Vec2;
    #[inline(always)]
    fn neg(self) -> Vec2 {
        v2(-self.x, -self.y)
    }
}

impl Mul<Vec2> for f32 {
    type Output = Vec2;
    #[inline(always)]
    fn mul(self, a: Vec2) -> Vec2 {
        v2(self * a.x, self * a.y)
    }
}

impl AddAssign for Vec2 {
    #[inline(always)]
    fn add_assign(&mut self, b: Vec2) {
        self.x += b.x;
        self.y += b.y;
    }
}

impl SubAssign for Vec2 {
    #[inline(always)]
    fn sub_assign(&mut self, b: Vec2) {
        self.x -= b.x;
        self.y -= b.y;
    }
}

impl MulAssign<f32> for Vec2 {
    #[inline(always)]
    fn mul_assign(&mut self, a: f32) {
        self.x *= a;
        self.y *= a;
    }
}

#[inline(always)]
pub fn dot(a: Vec2, b: Vec2) -> f32 {
    a.x * b.x + a.y * b.y
}

/// `b2Cross(a, b)` of two vectors.
#[inline(always)]
pub fn cross(a: Vec2, b: Vec2) -> f32 {
    a.x * b.y - a.y * b.x
}

/// `b2Cross(a, s)`.
#[inline(always)]
pub fn cross_vs(a: Vec2, s: f32) -> Vec2 {
    v2(s * a.y, -s * a.x)
}

/// `b2Cross(s, a)`.
#[inline(always)]
pub fn cross_sv(s: f32, a: Vec2) -> Vec2 {
    v2(-s * a.y, s * a.x)
}

#[inline(always)]
pub fn distance(a: Vec2, b: Vec2) -> f32 {
    (a - b).length()
}

#[inline(always)]
pub fn distance_squared(a: Vec2, b: Vec2) -> f32 {
    let c = a - b;
    dot(c, c)
}

/// `b2Min` (`a < b ? a : b`).
#[inline(always)]
pub fn min(a: f32, b: f32) -> f32 {
    if a < b {
        a
    } else {
        b
    }
}

/// `b2Max` (`a > b ? a : b`).
#[inline(always)]
pub fn max(a: f32, b: f32) -> f32 {
    if a > b {
        a
    } else {
        b
    }
}

#[inline(always)]
pub fn clamp(a: f32, low: f32, high: f32) -> f32 {
    max(low, min(a, high))
}

#[inline(always)]
pub fn abs(a: f32) -> f32 {
    if a > 0.0 {
        a
    } else {
        -a
    }
}

#[inline(always)]
pub fn vmin(a: Vec2, b: Vec2) -> Vec2 {
    v2(min(a.x, b.x), min(a.y, b.y))
}

#[inline(always)]
pub fn vmax(a: Vec2, b: Vec2) -> Vec2 {
    v2(max(a.x, b.x), max(a.y, b.y))
}

/// `b2Vec3`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Vec3 {
    pub x: f32,
    pub y: f32,
    pub z: f32,
}

impl Vec3 {
    #[inline(always)]
    pub fn new(x: f32, y: f32, z: f32) -> Vec3 {
        Vec3 { x, y, z }
    }
}

#[inline(always)]
fn dot3(a: Vec3, b: Vec3) -> f32 {
    a.x * b.x + a.y * b.y + a.z * b.z
}

#[inline(always)]
fn cross3(a: Vec3, b: Vec3) -> Vec3 {
    Vec3::new(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x)
}

/// `b2Mat22`, by columns.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Mat22 {
    pub ex: Vec2,
    pub ey: Vec2,
}

impl Mat22 {
    pub fn inverse(&self) -> Mat22 {
        let (a, b, c, d) = (self.ex.x, self.ey.x, self.ex.y, self.ey.y);
        let mut det = a * d - b * c;
        if det != 0.0 {
            det = 1.0 / det;
        }
        Mat22 { ex: v2(det * d, -det * c), ey: v2(-det * b, det * a) }
    }

    pub fn solve(&self, b: Vec2) -> Vec2 {
        let (a11, a12, a21, a22) = (self.ex.x, self.ey.x, self.ex.y, self.ey.y);
        let mut det = a11 * a22 - a12 * a21;
        if det != 0.0 {
            det = 1.0 / det;
        }
        v2(det * (a22 * b.x - a12 * b.y), det * (a11 * b.y - a21 * b.x))
    }

    #[inline(always)]
    pub fn mul(&self, v: Vec2) -> Vec2 {
        v2(self.ex.x * v.x + self.ey.x * v.y, self.ex.y * v.x + self.ey.y * v.y)
    }
}

/// `b2Mat33`, by columns.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Mat33 {
    pub ex: Vec3,
    pub ey: Vec3,
    pub ez: Vec3,
}

/// `Solve33` and `Solve22` of one matrix solved many times (a joint's mass in the velocity
/// iterations): what they compute from the matrix alone (`ey x ez` and the inverses of the
/// determinants) is worked out once. The same operations on the same values as
/// Box2D's `b2Mat33::Solve33` and `Solve22`, so the same bits (see the tests).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Mat33Solver {
    m: Mat33,
    yz: Vec3,
    inv_det33: f32,
    inv_det22: f32,
}

impl Mat33Solver {
    pub fn new(m: &Mat33) -> Mat33Solver {
        let yz = cross3(m.ey, m.ez);
        let mut inv_det33 = dot3(m.ex, yz);
        if inv_det33 != 0.0 {
            inv_det33 = 1.0 / inv_det33;
        }
        let mut inv_det22 = m.ex.x * m.ey.y - m.ey.x * m.ex.y;
        if inv_det22 != 0.0 {
            inv_det22 = 1.0 / inv_det22;
        }
        Mat33Solver { m: *m, yz, inv_det33, inv_det22 }
    }

    #[inline(always)]
    pub fn solve33(&self, b: Vec3) -> Vec3 {
        let (m, det) = (&self.m, self.inv_det33);
        Vec3::new(det * dot3(b, self.yz), det * dot3(m.ex, cross3(b, m.ez)), det * dot3(m.ex, cross3(m.ey, b)))
    }

    #[inline(always)]
    pub fn solve22(&self, b: Vec2) -> Vec2 {
        let (a11, a12, a21, a22) = (self.m.ex.x, self.m.ey.x, self.m.ex.y, self.m.ey.y);
        let det = self.inv_det22;
        v2(det * (a22 * b.x - a12 * b.y), det * (a11 * b.y - a21 * b.x))
    }
}

/// `b2Rot`: sine and cosine of an angle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rot {
    pub s: f32,
    pub c: f32,
}

impl Default for Rot {
    fn default() -> Self {
        Rot { s: 0.0, c: 1.0 }
    }
}

// `mul`/`mul_t` are Box2D's `b2Mul`/`b2MulT` of a rotation and a vector, not `*`.
#[allow(clippy::should_implement_trait)]
impl Rot {
    #[inline(always)]
    pub fn new(angle: f32) -> Rot {
        Rot { s: angle.sin(), c: angle.cos() }
    }

    /// `b2Mul(q, v)`.
    #[inline(always)]
    pub fn mul(self, v: Vec2) -> Vec2 {
        v2(self.c * v.x - self.s * v.y, self.s * v.x + self.c * v.y)
    }

    /// `b2MulT(q, v)`.
    #[inline(always)]
    pub fn mul_t(self, v: Vec2) -> Vec2 {
        v2(self.c * v.x + self.s * v.y, -self.s * v.x + self.c * v.y)
    }

    /// `b2MulT(q, r)`.
    #[inline(always)]
    pub fn mul_t_rot(self, r: Rot) -> Rot {
        Rot { s: self.c * r.s - self.s * r.c, c: self.c * r.c + self.s * r.s }
    }
}

/// `b2Transform`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Transform {
    pub p: Vec2,
    pub q: Rot,
}

#[allow(clippy::should_implement_trait)]
impl Transform {
    /// `b2Mul(T, v)`.
    #[inline(always)]
    pub fn mul(&self, v: Vec2) -> Vec2 {
        let x = (self.q.c * v.x - self.q.s * v.y) + self.p.x;
        let y = (self.q.s * v.x + self.q.c * v.y) + self.p.y;
        v2(x, y)
    }

    /// `b2MulT(T, v)`.
    #[inline(always)]
    pub fn mul_t(&self, v: Vec2) -> Vec2 {
        let px = v.x - self.p.x;
        let py = v.y - self.p.y;
        v2(self.q.c * px + self.q.s * py, -self.q.s * px + self.q.c * py)
    }

    /// `b2MulT(A, B)`.
    #[inline(always)]
    pub fn mul_t_xf(&self, b: &Transform) -> Transform {
        Transform { q: self.q.mul_t_rot(b.q), p: self.q.mul_t(b.p - self.p) }
    }
}

/// `b2Sweep`: a body's motion over a step, for continuous collision.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sweep {
    pub local_center: Vec2,
    pub c0: Vec2,
    pub c: Vec2,
    pub a0: f32,
    pub a: f32,
    pub alpha0: f32,
}

impl Sweep {
    pub fn transform(&self, beta: f32) -> Transform {
        let p = (1.0 - beta) * self.c0 + beta * self.c;
        let angle = (1.0 - beta) * self.a0 + beta * self.a;
        let q = Rot::new(angle);
        Transform { p: p - q.mul(self.local_center), q }
    }

    pub fn advance(&mut self, alpha: f32) {
        let beta = (alpha - self.alpha0) / (1.0 - self.alpha0);
        self.c0 = (1.0 - beta) * self.c0 + beta * self.c;
        self.a0 = (1.0 - beta) * self.a0 + beta * self.a;
        self.alpha0 = alpha;
    }

    pub fn normalize(&mut self) {
        let two_pi = 2.0 * PI;
        let d = two_pi * (self.a0 / two_pi).floor();
        self.a0 -= d;
        self.a -= d;
    }
}

/// `b2AABB`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Aabb {
    pub lower: Vec2,
    pub upper: Vec2,
}

impl Aabb {
    #[inline(always)]
    pub fn combine(a: &Aabb, b: &Aabb) -> Aabb {
        Aabb { lower: vmin(a.lower, b.lower), upper: vmax(a.upper, b.upper) }
    }

    #[inline(always)]
    pub fn contains(&self, b: &Aabb) -> bool {
        self.lower.x <= b.lower.x && self.lower.y <= b.lower.y && b.upper.x <= self.upper.x && b.upper.y <= self.upper.y
    }
}

/// `b2TestOverlap(a, b)` of two boxes.
#[inline(always)]
pub fn test_overlap(a: &Aabb, b: &Aabb) -> bool {
    let d1 = b.lower - a.upper;
    let d2 = a.lower - b.upper;
    !(d1.x > 0.0 || d1.y > 0.0 || d2.x > 0.0 || d2.y > 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Generator;

    /// `b2Mat33::Solve33` as Box2D 2.3 writes it.
    fn box2d_solve33(m: &Mat33, b: Vec3) -> Vec3 {
        let mut det = dot3(m.ex, cross3(m.ey, m.ez));
        if det != 0.0 {
            det = 1.0 / det;
        }
        Vec3::new(
            det * dot3(b, cross3(m.ey, m.ez)),
            det * dot3(m.ex, cross3(b, m.ez)),
            det * dot3(m.ex, cross3(m.ey, b)),
        )
    }

    /// `b2Mat33::Solve22` as Box2D 2.3 writes it.
    fn box2d_solve22(m: &Mat33, b: Vec2) -> Vec2 {
        let (a11, a12, a21, a22) = (m.ex.x, m.ey.x, m.ex.y, m.ey.y);
        let mut det = a11 * a22 - a12 * a21;
        if det != 0.0 {
            det = 1.0 / det;
        }
        v2(det * (a22 * b.x - a12 * b.y), det * (a11 * b.y - a21 * b.x))
    }

    fn bits3(v: Vec3) -> [u32; 3] {
        [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()]
    }

    /// The solver prepared once gives Box2D's `Solve33` and `Solve22` bit for bit: random
    /// matrices (general, symmetric as a revolute joint's mass, and singular ones, whose
    /// determinant Box2D leaves at 0) against random right-hand sides over many magnitudes.
    #[test]
    fn mat33_solver_gives_box2d_solves() {
        let mut g = Generator::from_seed(14);
        let f = |g: &mut Generator| {
            let scale = 10f64.powi(g.integers(-4, 5) as i32);
            (g.uniform(-1.0, 1.0) * scale) as f32
        };
        let (mut singular33, mut singular22) = (0, 0);
        for case in 0..20_000 {
            let mut m = Mat33 {
                ex: Vec3::new(f(&mut g), f(&mut g), f(&mut g)),
                ey: Vec3::new(f(&mut g), f(&mut g), f(&mut g)),
                ez: Vec3::new(f(&mut g), f(&mut g), f(&mut g)),
            };
            match case % 4 {
                1 => {
                    (m.ey.x, m.ez.x, m.ez.y) = (m.ex.y, m.ex.z, m.ey.z);
                }
                2 => m.ex = Vec3::new(0.0, 0.0, 0.0),
                3 => (m.ex.x, m.ey.x, m.ex.y, m.ey.y) = (0.0, 0.0, 0.0, 0.0),
                _ => {}
            }
            let solver = Mat33Solver::new(&m);
            singular33 += usize::from(solver.inv_det33 == 0.0);
            singular22 += usize::from(solver.inv_det22 == 0.0);
            for _ in 0..4 {
                let b = Vec3::new(f(&mut g), f(&mut g), f(&mut g));
                assert_eq!(bits3(solver.solve33(b)), bits3(box2d_solve33(&m, b)), "{m:?} {b:?}");
                let b2 = v2(b.x, b.y);
                let (got, want) = (solver.solve22(b2), box2d_solve22(&m, b2));
                assert_eq!([got.x.to_bits(), got.y.to_bits()], [want.x.to_bits(), want.y.to_bits()], "{m:?} {b2:?}");
            }
        }
        // Both zero-determinant branches were taken.
        assert!(singular33 >= 5_000 && singular22 >= 5_000, "{singular33} {singular22}");
    }
}
