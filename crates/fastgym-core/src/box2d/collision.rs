//! Box2D 2.3's shapes and narrow phase as the envs use them: polygons, edges (without ghost
//! vertices) and circles; the edge-polygon and edge-circle manifolds; GJK distance and the
//! time of impact. Each function follows Box2D's own order of float32 operations.

use super::math::*;

/// `b2_linearSlop`.
pub const LINEAR_SLOP: f32 = 0.005;
/// `b2_angularSlop`.
pub const ANGULAR_SLOP: f32 = 2.0 / 180.0 * PI;
/// `b2_polygonRadius`: the skin of polygons and edges.
pub const POLYGON_RADIUS: f32 = 2.0 * LINEAR_SLOP;
/// pybox2d 2.3.10 builds Box2D with `b2_maxPolygonVertices` 16 (upstream has 8); the time
/// of impact's push-back loop is bounded by it.
pub const MAX_POLYGON_VERTICES: usize = 16;
/// The vertices a polygon here can hold (the envs' polygons have at most 8).
pub const POLYGON_CAPACITY: usize = 8;

/// `b2PolygonShape`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Polygon {
    pub count: usize,
    pub vertices: [Vec2; POLYGON_CAPACITY],
    pub normals: [Vec2; POLYGON_CAPACITY],
    pub centroid: Vec2,
}

/// A shape and its radius.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape {
    Circle { p: Vec2, radius: f32 },
    Edge { v1: Vec2, v2: Vec2 },
    Polygon(Polygon),
}

impl Default for Shape {
    fn default() -> Self {
        Shape::Circle { p: Vec2::ZERO, radius: 0.0 }
    }
}

/// `b2MassData`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MassData {
    pub mass: f32,
    pub center: Vec2,
    pub i: f32,
}

impl Polygon {
    /// `b2PolygonShape::SetAsBox(hx, hy)`.
    pub fn boxed(hx: f32, hy: f32) -> Polygon {
        let mut p = Polygon { count: 4, ..Default::default() };
        p.vertices[..4].copy_from_slice(&[v2(-hx, -hy), v2(hx, -hy), v2(hx, hy), v2(-hx, hy)]);
        p.normals[..4].copy_from_slice(&[v2(0.0, -1.0), v2(1.0, 0.0), v2(0.0, 1.0), v2(-1.0, 0.0)]);
        p
    }

    /// `b2PolygonShape::Set`: the convex hull (gift wrapping) of 3 to 8 points, as Box2D
    /// 2.3.0 computes it (no welding of near points).
    pub fn hull(points: &[Vec2]) -> Polygon {
        let n = points.len().min(POLYGON_CAPACITY);
        if n < 3 {
            return Polygon::boxed(1.0, 1.0);
        }
        let ps = &points[..n];
        let mut i0 = 0;
        let mut x0 = ps[0].x;
        for (i, p) in ps.iter().enumerate().skip(1) {
            if p.x > x0 || (p.x == x0 && p.y < ps[i0].y) {
                i0 = i;
                x0 = p.x;
            }
        }
        let mut hull = [0usize; POLYGON_CAPACITY + 1];
        let mut m = 0;
        let mut ih = i0;
        loop {
            hull[m] = ih;
            let mut ie = 0;
            for j in 1..n {
                if ie == ih {
                    ie = j;
                    continue;
                }
                let r = ps[ie] - ps[hull[m]];
                let v = ps[j] - ps[hull[m]];
                let c = cross(r, v);
                if c < 0.0 {
                    ie = j;
                }
                if c == 0.0 && v.length_squared() > r.length_squared() {
                    ie = j;
                }
            }
            m += 1;
            ih = ie;
            if ie == i0 || m == POLYGON_CAPACITY {
                break;
            }
        }
        let mut p = Polygon { count: m, ..Default::default() };
        for i in 0..m {
            p.vertices[i] = ps[hull[i]];
        }
        for i in 0..m {
            let i2 = if i + 1 < m { i + 1 } else { 0 };
            let edge = p.vertices[i2] - p.vertices[i];
            p.normals[i] = cross_vs(edge, 1.0);
            p.normals[i].normalize();
        }
        p.centroid = centroid(&p.vertices[..m]);
        p
    }

    pub fn compute_mass(&self, density: f32) -> MassData {
        let count = self.count;
        let mut center = Vec2::ZERO;
        let mut area = 0.0f32;
        let mut inertia = 0.0f32;
        let mut s = Vec2::ZERO;
        for v in &self.vertices[..count] {
            s += *v;
        }
        s *= 1.0 / count as f32;
        let k_inv3 = 1.0f32 / 3.0;
        for i in 0..count {
            let e1 = self.vertices[i] - s;
            let e2 = if i + 1 < count { self.vertices[i + 1] - s } else { self.vertices[0] - s };
            let d = cross(e1, e2);
            let triangle_area = 0.5 * d;
            area += triangle_area;
            center += (triangle_area * k_inv3) * (e1 + e2);
            let (ex1, ey1, ex2, ey2) = (e1.x, e1.y, e2.x, e2.y);
            let intx2 = ex1 * ex1 + ex2 * ex1 + ex2 * ex2;
            let inty2 = ey1 * ey1 + ey2 * ey1 + ey2 * ey2;
            inertia += (0.25 * k_inv3 * d) * (intx2 + inty2);
        }
        let mass = density * area;
        center *= 1.0 / area;
        let mc = center + s;
        let mut i = density * inertia;
        i += mass * (dot(mc, mc) - dot(center, center));
        MassData { mass, center: mc, i }
    }
}

fn centroid(vs: &[Vec2]) -> Vec2 {
    let count = vs.len();
    let mut c = Vec2::ZERO;
    let mut area = 0.0f32;
    let p_ref = Vec2::ZERO;
    let inv3 = 1.0f32 / 3.0;
    for i in 0..count {
        let p1 = p_ref;
        let p2 = vs[i];
        let p3 = if i + 1 < count { vs[i + 1] } else { vs[0] };
        let e1 = p2 - p1;
        let e2 = p3 - p1;
        let d = cross(e1, e2);
        let triangle_area = 0.5 * d;
        area += triangle_area;
        c += (triangle_area * inv3) * (p1 + p2 + p3);
    }
    c *= 1.0 / area;
    c
}

impl Shape {
    pub fn radius(&self) -> f32 {
        match *self {
            Shape::Circle { radius, .. } => radius,
            _ => POLYGON_RADIUS,
        }
    }

    pub fn compute_aabb(&self, xf: &Transform) -> Aabb {
        match self {
            Shape::Circle { p, radius } => {
                let p = xf.p + xf.q.mul(*p);
                Aabb { lower: v2(p.x - radius, p.y - radius), upper: v2(p.x + radius, p.y + radius) }
            }
            Shape::Edge { v1, v2: w } => {
                let a = xf.mul(*v1);
                let b = xf.mul(*w);
                let r = v2(POLYGON_RADIUS, POLYGON_RADIUS);
                Aabb { lower: vmin(a, b) - r, upper: vmax(a, b) + r }
            }
            Shape::Polygon(poly) => {
                let mut lower = xf.mul(poly.vertices[0]);
                let mut upper = lower;
                for v in &poly.vertices[1..poly.count] {
                    let v = xf.mul(*v);
                    lower = vmin(lower, v);
                    upper = vmax(upper, v);
                }
                let r = v2(POLYGON_RADIUS, POLYGON_RADIUS);
                Aabb { lower: lower - r, upper: upper + r }
            }
        }
    }

    pub fn compute_mass(&self, density: f32) -> MassData {
        match self {
            Shape::Circle { p, radius } => {
                let mass = density * PI * radius * radius;
                MassData { mass, center: *p, i: mass * (0.5 * radius * radius + dot(*p, *p)) }
            }
            Shape::Edge { v1, v2: w } => MassData { mass: 0.0, center: 0.5 * (*v1 + *w), i: 0.0 },
            Shape::Polygon(poly) => poly.compute_mass(density),
        }
    }

    /// `b2Shape::Type` numbers, for the contact registers.
    pub fn type_index(&self) -> u8 {
        match self {
            Shape::Circle { .. } => 0,
            Shape::Edge { .. } => 1,
            Shape::Polygon(_) => 2,
        }
    }
}

/// `b2Manifold::Type`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ManifoldType {
    #[default]
    Circles,
    FaceA,
    FaceB,
}

/// `b2ManifoldPoint`; `id` is `b2ContactID::key` (indexA, indexB, typeA, typeB bytes).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ManifoldPoint {
    pub local_point: Vec2,
    pub normal_impulse: f32,
    pub tangent_impulse: f32,
    pub id: u32,
}

/// `b2Manifold`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Manifold {
    pub points: [ManifoldPoint; 2],
    pub local_normal: Vec2,
    pub local_point: Vec2,
    pub kind: ManifoldType,
    pub point_count: usize,
}

pub(super) const VERTEX: u8 = 0;
pub(super) const FACE: u8 = 1;

/// `b2ContactFeature` as its key.
#[inline(always)]
pub(super) fn feature(index_a: u8, index_b: u8, type_a: u8, type_b: u8) -> u32 {
    u32::from(index_a) | u32::from(index_b) << 8 | u32::from(type_a) << 16 | u32::from(type_b) << 24
}

#[inline(always)]
pub(super) fn feature_parts(id: u32) -> (u8, u8, u8, u8) {
    (id as u8, (id >> 8) as u8, (id >> 16) as u8, (id >> 24) as u8)
}

/// `b2CollideEdgeAndCircle` for an edge without ghost vertices.
pub fn collide_edge_circle(
    v1: Vec2,
    v2_: Vec2,
    xf_a: &Transform,
    p: Vec2,
    radius_b: f32,
    xf_b: &Transform,
) -> Manifold {
    let mut m = Manifold::default();
    let q = xf_a.mul_t(xf_b.mul(p));
    let (a, b) = (v1, v2_);
    let e = b - a;
    let u = dot(e, b - q);
    let v = dot(e, q - a);
    let radius = POLYGON_RADIUS + radius_b;
    let circles = |m: &mut Manifold, index_a: u8, at: Vec2| {
        m.point_count = 1;
        m.kind = ManifoldType::Circles;
        m.local_normal = Vec2::ZERO;
        m.local_point = at;
        m.points[0].id = feature(index_a, 0, VERTEX, VERTEX);
        m.points[0].local_point = p;
    };
    if v <= 0.0 {
        let d = q - a;
        if dot(d, d) > radius * radius {
            return m;
        }
        circles(&mut m, 0, a);
        return m;
    }
    if u <= 0.0 {
        let d = q - b;
        if dot(d, d) > radius * radius {
            return m;
        }
        circles(&mut m, 1, b);
        return m;
    }
    let den = dot(e, e);
    let pp = (1.0 / den) * (u * a + v * b);
    let d = q - pp;
    if dot(d, d) > radius * radius {
        return m;
    }
    let mut n = v2(-e.y, e.x);
    if dot(n, q - a) < 0.0 {
        n = v2(-n.x, -n.y);
    }
    n.normalize();
    m.point_count = 1;
    m.kind = ManifoldType::FaceA;
    m.local_normal = n;
    m.local_point = a;
    m.points[0].id = feature(0, 0, FACE, VERTEX);
    m.points[0].local_point = p;
    m
}

#[derive(Clone, Copy)]
pub(super) struct ClipVertex {
    pub(super) v: Vec2,
    pub(super) id: u32,
}

/// `b2ClipSegmentToLine`.
pub(super) fn clip_segment_to_line(
    v_in: &[ClipVertex; 2],
    normal: Vec2,
    offset: f32,
    vertex_index_a: usize,
) -> ([ClipVertex; 2], usize) {
    let mut out = [v_in[0], v_in[0]];
    let mut n = 0;
    let d0 = dot(normal, v_in[0].v) - offset;
    let d1 = dot(normal, v_in[1].v) - offset;
    if d0 <= 0.0 {
        out[n] = v_in[0];
        n += 1;
    }
    if d1 <= 0.0 {
        out[n] = v_in[1];
        n += 1;
    }
    if d0 * d1 < 0.0 {
        let interp = d0 / (d0 - d1);
        let v = v_in[0].v + interp * (v_in[1].v - v_in[0].v);
        let (_, index_b, _, _) = feature_parts(v_in[0].id);
        out[n] = ClipVertex { v, id: feature(vertex_index_a as u8, index_b, VERTEX, FACE) };
        n += 1;
    }
    (out, n)
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum AxisType {
    Unknown,
    EdgeA,
    EdgeB,
}

#[derive(Clone, Copy)]
struct EpAxis {
    kind: AxisType,
    index: i32,
    separation: f32,
}

/// `b2CollideEdgeAndPolygon` (Box2D's `b2EPCollider`) for an edge without ghost vertices.
pub fn collide_edge_polygon(v1: Vec2, v2_: Vec2, xf_a: &Transform, poly: &Polygon, xf_b: &Transform) -> Manifold {
    let mut manifold = Manifold::default();
    let xf = xf_a.mul_t_xf(xf_b);
    let centroid_b = xf.mul(poly.centroid);
    let mut edge1 = v2_ - v1;
    edge1.normalize();
    let normal1 = v2(edge1.y, -edge1.x);
    let offset1 = dot(normal1, centroid_b - v1);
    let front = offset1 >= 0.0;
    let (normal, lower_limit, upper_limit) =
        if front { (normal1, -normal1, -normal1) } else { (-normal1, normal1, normal1) };
    let count = poly.count;
    let mut vertices = [Vec2::ZERO; POLYGON_CAPACITY];
    let mut normals = [Vec2::ZERO; POLYGON_CAPACITY];
    for i in 0..count {
        vertices[i] = xf.mul(poly.vertices[i]);
        normals[i] = xf.q.mul(poly.normals[i]);
    }
    let radius = 2.0 * POLYGON_RADIUS;

    // ComputeEdgeSeparation
    let mut edge_axis = EpAxis { kind: AxisType::EdgeA, index: if front { 0 } else { 1 }, separation: f32::MAX };
    for v in &vertices[..count] {
        let s = dot(normal, *v - v1);
        if s < edge_axis.separation {
            edge_axis.separation = s;
        }
    }
    if edge_axis.separation > radius {
        return manifold;
    }
    // ComputePolygonSeparation
    let polygon_axis = {
        let mut axis = EpAxis { kind: AxisType::Unknown, index: -1, separation: -f32::MAX };
        let perp = v2(-normal.y, normal.x);
        let mut found = None;
        for i in 0..count {
            let n = -normals[i];
            let s1 = dot(n, vertices[i] - v1);
            let s2 = dot(n, vertices[i] - v2_);
            let s = min(s1, s2);
            if s > radius {
                found = Some(EpAxis { kind: AxisType::EdgeB, index: i as i32, separation: s });
                break;
            }
            if dot(n, perp) >= 0.0 {
                if dot(n - upper_limit, normal) < -ANGULAR_SLOP {
                    continue;
                }
            } else if dot(n - lower_limit, normal) < -ANGULAR_SLOP {
                continue;
            }
            if s > axis.separation {
                axis = EpAxis { kind: AxisType::EdgeB, index: i as i32, separation: s };
            }
        }
        found.unwrap_or(axis)
    };
    if polygon_axis.kind != AxisType::Unknown && polygon_axis.separation > radius {
        return manifold;
    }
    let k_relative_tol = 0.98f32;
    let k_absolute_tol = 0.001f32;
    let primary = if polygon_axis.kind == AxisType::Unknown {
        edge_axis
    } else if polygon_axis.separation > k_relative_tol * edge_axis.separation + k_absolute_tol {
        polygon_axis
    } else {
        edge_axis
    };
    let ie: [ClipVertex; 2];
    let (rf_i1, rf_i2, rf_v1, rf_v2, rf_normal);
    if primary.kind == AxisType::EdgeA {
        manifold.kind = ManifoldType::FaceA;
        let mut best_index = 0;
        let mut best_value = dot(normal, normals[0]);
        for (i, n) in normals[..count].iter().enumerate().skip(1) {
            let value = dot(normal, *n);
            if value < best_value {
                best_value = value;
                best_index = i;
            }
        }
        let i1 = best_index;
        let i2 = if i1 + 1 < count { i1 + 1 } else { 0 };
        ie = [
            ClipVertex { v: vertices[i1], id: feature(0, i1 as u8, FACE, VERTEX) },
            ClipVertex { v: vertices[i2], id: feature(0, i2 as u8, FACE, VERTEX) },
        ];
        if front {
            (rf_i1, rf_i2, rf_v1, rf_v2, rf_normal) = (0usize, 1usize, v1, v2_, normal1);
        } else {
            (rf_i1, rf_i2, rf_v1, rf_v2, rf_normal) = (1, 0, v2_, v1, -normal1);
        }
    } else {
        manifold.kind = ManifoldType::FaceB;
        let index = primary.index as u8;
        ie = [
            ClipVertex { v: v1, id: feature(0, index, VERTEX, FACE) },
            ClipVertex { v: v2_, id: feature(0, index, VERTEX, FACE) },
        ];
        rf_i1 = primary.index as usize;
        rf_i2 = if rf_i1 + 1 < count { rf_i1 + 1 } else { 0 };
        rf_v1 = vertices[rf_i1];
        rf_v2 = vertices[rf_i2];
        rf_normal = normals[rf_i1];
    }
    let side_normal1 = v2(rf_normal.y, -rf_normal.x);
    let side_normal2 = -side_normal1;
    let side_offset1 = dot(side_normal1, rf_v1);
    let side_offset2 = dot(side_normal2, rf_v2);
    let (clip1, np) = clip_segment_to_line(&ie, side_normal1, side_offset1, rf_i1);
    if np < 2 {
        return manifold;
    }
    let (clip2, np) = clip_segment_to_line(&clip1, side_normal2, side_offset2, rf_i2);
    if np < 2 {
        return manifold;
    }
    if primary.kind == AxisType::EdgeA {
        manifold.local_normal = rf_normal;
        manifold.local_point = rf_v1;
    } else {
        manifold.local_normal = poly.normals[rf_i1];
        manifold.local_point = poly.vertices[rf_i1];
    }
    let mut point_count = 0;
    for c in &clip2 {
        let separation = dot(rf_normal, c.v - rf_v1);
        if separation <= radius {
            let cp = &mut manifold.points[point_count];
            if primary.kind == AxisType::EdgeA {
                cp.local_point = xf.mul_t(c.v);
                cp.id = c.id;
            } else {
                cp.local_point = c.v;
                let (ia, ib, ta, tb) = feature_parts(c.id);
                cp.id = feature(ib, ia, tb, ta);
            }
            point_count += 1;
        }
    }
    manifold.point_count = point_count;
    manifold
}

/// `b2WorldManifold::Initialize`: the world normal and points.
pub fn world_manifold(
    m: &Manifold,
    xf_a: &Transform,
    radius_a: f32,
    xf_b: &Transform,
    radius_b: f32,
) -> (Vec2, [Vec2; 2]) {
    let mut normal = Vec2::ZERO;
    let mut points = [Vec2::ZERO; 2];
    if m.point_count == 0 {
        return (normal, points);
    }
    match m.kind {
        ManifoldType::Circles => {
            normal = v2(1.0, 0.0);
            let point_a = xf_a.mul(m.local_point);
            let point_b = xf_b.mul(m.points[0].local_point);
            if distance_squared(point_a, point_b) > EPSILON * EPSILON {
                normal = point_b - point_a;
                normal.normalize();
            }
            let c_a = point_a + radius_a * normal;
            let c_b = point_b - radius_b * normal;
            points[0] = 0.5 * (c_a + c_b);
        }
        ManifoldType::FaceA => {
            normal = xf_a.q.mul(m.local_normal);
            let plane_point = xf_a.mul(m.local_point);
            for i in 0..m.point_count {
                let clip_point = xf_b.mul(m.points[i].local_point);
                let c_a = clip_point + (radius_a - dot(clip_point - plane_point, normal)) * normal;
                let c_b = clip_point - radius_b * normal;
                points[i] = 0.5 * (c_a + c_b);
            }
        }
        ManifoldType::FaceB => {
            normal = xf_b.q.mul(m.local_normal);
            let plane_point = xf_b.mul(m.local_point);
            for i in 0..m.point_count {
                let clip_point = xf_a.mul(m.points[i].local_point);
                let c_b = clip_point + (radius_b - dot(clip_point - plane_point, normal)) * normal;
                let c_a = clip_point - radius_a * normal;
                points[i] = 0.5 * (c_a + c_b);
            }
            normal = -normal;
        }
    }
    (normal, points)
}

/// `b2DistanceProxy`: a shape's vertices (at most 8) and radius.
#[derive(Clone, Copy, Debug)]
pub struct Proxy {
    pub vertices: [Vec2; POLYGON_CAPACITY],
    pub count: usize,
    pub radius: f32,
}

impl Proxy {
    pub fn of(shape: &Shape) -> Proxy {
        let mut vertices = [Vec2::ZERO; POLYGON_CAPACITY];
        match shape {
            Shape::Circle { p, radius } => {
                vertices[0] = *p;
                Proxy { vertices, count: 1, radius: *radius }
            }
            Shape::Edge { v1, v2: w } => {
                vertices[0] = *v1;
                vertices[1] = *w;
                Proxy { vertices, count: 2, radius: POLYGON_RADIUS }
            }
            Shape::Polygon(p) => Proxy { vertices: p.vertices, count: p.count, radius: POLYGON_RADIUS },
        }
    }

    #[inline(always)]
    fn support(&self, d: Vec2) -> usize {
        let mut best_index = 0;
        let mut best_value = dot(self.vertices[0], d);
        for i in 1..self.count {
            let value = dot(self.vertices[i], d);
            if value > best_value {
                best_index = i;
                best_value = value;
            }
        }
        best_index
    }
}

/// `b2SimplexCache`.
#[derive(Clone, Copy, Debug, Default)]
pub struct SimplexCache {
    pub metric: f32,
    pub count: usize,
    pub index_a: [u8; 3],
    pub index_b: [u8; 3],
}

#[derive(Clone, Copy, Default)]
struct SimplexVertex {
    w_a: Vec2,
    w_b: Vec2,
    w: Vec2,
    a: f32,
    index_a: usize,
    index_b: usize,
}

#[derive(Clone, Copy, Default)]
struct Simplex {
    v: [SimplexVertex; 3],
    count: usize,
}

impl Simplex {
    fn metric(&self) -> f32 {
        match self.count {
            2 => distance(self.v[0].w, self.v[1].w),
            3 => cross(self.v[1].w - self.v[0].w, self.v[2].w - self.v[0].w),
            _ => 0.0,
        }
    }

    fn read_cache(cache: &SimplexCache, pa: &Proxy, xf_a: &Transform, pb: &Proxy, xf_b: &Transform) -> Simplex {
        let mut s = Simplex { count: cache.count, ..Default::default() };
        for i in 0..s.count {
            let v = &mut s.v[i];
            v.index_a = usize::from(cache.index_a[i]);
            v.index_b = usize::from(cache.index_b[i]);
            v.w_a = xf_a.mul(pa.vertices[v.index_a]);
            v.w_b = xf_b.mul(pb.vertices[v.index_b]);
            v.w = v.w_b - v.w_a;
            v.a = 0.0;
        }
        if s.count > 1 {
            let metric1 = cache.metric;
            let metric2 = s.metric();
            if metric2 < 0.5 * metric1 || 2.0 * metric1 < metric2 || metric2 < EPSILON {
                s.count = 0;
            }
        }
        if s.count == 0 {
            let v = &mut s.v[0];
            v.index_a = 0;
            v.index_b = 0;
            v.w_a = xf_a.mul(pa.vertices[0]);
            v.w_b = xf_b.mul(pb.vertices[0]);
            v.w = v.w_b - v.w_a;
            v.a = 1.0;
            s.count = 1;
        }
        s
    }

    fn write_cache(&self, cache: &mut SimplexCache) {
        cache.metric = self.metric();
        cache.count = self.count;
        for i in 0..self.count {
            cache.index_a[i] = self.v[i].index_a as u8;
            cache.index_b[i] = self.v[i].index_b as u8;
        }
    }

    fn search_direction(&self) -> Vec2 {
        match self.count {
            1 => -self.v[0].w,
            2 => {
                let e12 = self.v[1].w - self.v[0].w;
                let sgn = cross(e12, -self.v[0].w);
                if sgn > 0.0 {
                    cross_sv(1.0, e12)
                } else {
                    cross_vs(e12, 1.0)
                }
            }
            _ => Vec2::ZERO,
        }
    }

    fn closest_point(&self) -> Vec2 {
        match self.count {
            1 => self.v[0].w,
            2 => self.v[0].a * self.v[0].w + self.v[1].a * self.v[1].w,
            _ => Vec2::ZERO,
        }
    }

    fn witness_points(&self) -> (Vec2, Vec2) {
        let v = &self.v;
        match self.count {
            1 => (v[0].w_a, v[0].w_b),
            2 => (v[0].a * v[0].w_a + v[1].a * v[1].w_a, v[0].a * v[0].w_b + v[1].a * v[1].w_b),
            3 => {
                let p = v[0].a * v[0].w_a + v[1].a * v[1].w_a + v[2].a * v[2].w_a;
                (p, p)
            }
            _ => (Vec2::ZERO, Vec2::ZERO),
        }
    }

    fn solve2(&mut self) {
        let w1 = self.v[0].w;
        let w2 = self.v[1].w;
        let e12 = w2 - w1;
        let d12_2 = -dot(w1, e12);
        if d12_2 <= 0.0 {
            self.v[0].a = 1.0;
            self.count = 1;
            return;
        }
        let d12_1 = dot(w2, e12);
        if d12_1 <= 0.0 {
            self.v[1].a = 1.0;
            self.count = 1;
            self.v[0] = self.v[1];
            return;
        }
        let inv_d12 = 1.0 / (d12_1 + d12_2);
        self.v[0].a = d12_1 * inv_d12;
        self.v[1].a = d12_2 * inv_d12;
        self.count = 2;
    }

    fn solve3(&mut self) {
        let (w1, w2, w3) = (self.v[0].w, self.v[1].w, self.v[2].w);
        let e12 = w2 - w1;
        let w1e12 = dot(w1, e12);
        let w2e12 = dot(w2, e12);
        let d12_1 = w2e12;
        let d12_2 = -w1e12;
        let e13 = w3 - w1;
        let w1e13 = dot(w1, e13);
        let w3e13 = dot(w3, e13);
        let d13_1 = w3e13;
        let d13_2 = -w1e13;
        let e23 = w3 - w2;
        let w2e23 = dot(w2, e23);
        let w3e23 = dot(w3, e23);
        let d23_1 = w3e23;
        let d23_2 = -w2e23;
        let n123 = cross(e12, e13);
        let d123_1 = n123 * cross(w2, w3);
        let d123_2 = n123 * cross(w3, w1);
        let d123_3 = n123 * cross(w1, w2);
        if d12_2 <= 0.0 && d13_2 <= 0.0 {
            self.v[0].a = 1.0;
            self.count = 1;
            return;
        }
        if d12_1 > 0.0 && d12_2 > 0.0 && d123_3 <= 0.0 {
            let inv_d12 = 1.0 / (d12_1 + d12_2);
            self.v[0].a = d12_1 * inv_d12;
            self.v[1].a = d12_2 * inv_d12;
            self.count = 2;
            return;
        }
        if d13_1 > 0.0 && d13_2 > 0.0 && d123_2 <= 0.0 {
            let inv_d13 = 1.0 / (d13_1 + d13_2);
            self.v[0].a = d13_1 * inv_d13;
            self.v[2].a = d13_2 * inv_d13;
            self.count = 2;
            self.v[1] = self.v[2];
            return;
        }
        if d12_1 <= 0.0 && d23_2 <= 0.0 {
            self.v[1].a = 1.0;
            self.count = 1;
            self.v[0] = self.v[1];
            return;
        }
        if d13_1 <= 0.0 && d23_1 <= 0.0 {
            self.v[2].a = 1.0;
            self.count = 1;
            self.v[0] = self.v[2];
            return;
        }
        if d23_1 > 0.0 && d23_2 > 0.0 && d123_1 <= 0.0 {
            let inv_d23 = 1.0 / (d23_1 + d23_2);
            self.v[1].a = d23_1 * inv_d23;
            self.v[2].a = d23_2 * inv_d23;
            self.count = 2;
            self.v[0] = self.v[2];
            return;
        }
        let inv_d123 = 1.0 / (d123_1 + d123_2 + d123_3);
        self.v[0].a = d123_1 * inv_d123;
        self.v[1].a = d123_2 * inv_d123;
        self.v[2].a = d123_3 * inv_d123;
        self.count = 3;
    }
}

/// `b2Distance` without radii (what the time of impact asks): the distance of the two
/// cores, updating `cache`.
pub fn distance_cores(cache: &mut SimplexCache, pa: &Proxy, xf_a: &Transform, pb: &Proxy, xf_b: &Transform) -> f32 {
    let mut simplex = Simplex::read_cache(cache, pa, xf_a, pb, xf_b);
    let k_max_iters = 20;
    let mut save_a = [0usize; 3];
    let mut save_b = [0usize; 3];
    let mut iter = 0;
    while iter < k_max_iters {
        let save_count = simplex.count;
        for i in 0..save_count {
            save_a[i] = simplex.v[i].index_a;
            save_b[i] = simplex.v[i].index_b;
        }
        match simplex.count {
            2 => simplex.solve2(),
            3 => simplex.solve3(),
            _ => {}
        }
        if simplex.count == 3 {
            break;
        }
        let _p = simplex.closest_point();
        let d = simplex.search_direction();
        if d.length_squared() < EPSILON * EPSILON {
            break;
        }
        let k = simplex.count;
        let vertex = &mut simplex.v[k];
        vertex.index_a = pa.support(xf_a.q.mul_t(-d));
        vertex.w_a = xf_a.mul(pa.vertices[vertex.index_a]);
        vertex.index_b = pb.support(xf_b.q.mul_t(d));
        vertex.w_b = xf_b.mul(pb.vertices[vertex.index_b]);
        vertex.w = vertex.w_b - vertex.w_a;
        iter += 1;
        let (ia, ib) = (vertex.index_a, vertex.index_b);
        if (0..save_count).any(|i| ia == save_a[i] && ib == save_b[i]) {
            break;
        }
        simplex.count += 1;
    }
    let (point_a, point_b) = simplex.witness_points();
    let dist = distance(point_a, point_b);
    simplex.write_cache(cache);
    dist
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum SepType {
    Points,
    FaceA,
    FaceB,
}

struct SeparationFunction<'a> {
    pa: &'a Proxy,
    pb: &'a Proxy,
    sweep_a: Sweep,
    sweep_b: Sweep,
    kind: SepType,
    local_point: Vec2,
    axis: Vec2,
}

impl<'a> SeparationFunction<'a> {
    fn new(cache: &SimplexCache, pa: &'a Proxy, sweep_a: Sweep, pb: &'a Proxy, sweep_b: Sweep, t1: f32) -> Self {
        let xf_a = sweep_a.transform(t1);
        let xf_b = sweep_b.transform(t1);
        let mut f = SeparationFunction {
            pa,
            pb,
            sweep_a,
            sweep_b,
            kind: SepType::Points,
            local_point: Vec2::ZERO,
            axis: Vec2::ZERO,
        };
        if cache.count == 1 {
            let point_a = xf_a.mul(pa.vertices[usize::from(cache.index_a[0])]);
            let point_b = xf_b.mul(pb.vertices[usize::from(cache.index_b[0])]);
            f.axis = point_b - point_a;
            f.axis.normalize();
        } else if cache.index_a[0] == cache.index_a[1] {
            f.kind = SepType::FaceB;
            let b1 = pb.vertices[usize::from(cache.index_b[0])];
            let b2 = pb.vertices[usize::from(cache.index_b[1])];
            f.axis = cross_vs(b2 - b1, 1.0);
            f.axis.normalize();
            let normal = xf_b.q.mul(f.axis);
            f.local_point = 0.5 * (b1 + b2);
            let point_b = xf_b.mul(f.local_point);
            let point_a = xf_a.mul(pa.vertices[usize::from(cache.index_a[0])]);
            let s = dot(point_a - point_b, normal);
            if s < 0.0 {
                f.axis = -f.axis;
            }
        } else {
            f.kind = SepType::FaceA;
            let a1 = pa.vertices[usize::from(cache.index_a[0])];
            let a2 = pa.vertices[usize::from(cache.index_a[1])];
            f.axis = cross_vs(a2 - a1, 1.0);
            f.axis.normalize();
            let normal = xf_a.q.mul(f.axis);
            f.local_point = 0.5 * (a1 + a2);
            let point_a = xf_a.mul(f.local_point);
            let point_b = xf_b.mul(pb.vertices[usize::from(cache.index_b[0])]);
            let s = dot(point_b - point_a, normal);
            if s < 0.0 {
                f.axis = -f.axis;
            }
        }
        f
    }

    fn find_min_separation(&self, t: f32) -> (usize, usize, f32) {
        let xf_a = self.sweep_a.transform(t);
        let xf_b = self.sweep_b.transform(t);
        match self.kind {
            SepType::Points => {
                let axis_a = xf_a.q.mul_t(self.axis);
                let axis_b = xf_b.q.mul_t(-self.axis);
                let ia = self.pa.support(axis_a);
                let ib = self.pb.support(axis_b);
                let point_a = xf_a.mul(self.pa.vertices[ia]);
                let point_b = xf_b.mul(self.pb.vertices[ib]);
                (ia, ib, dot(point_b - point_a, self.axis))
            }
            SepType::FaceA => {
                let normal = xf_a.q.mul(self.axis);
                let point_a = xf_a.mul(self.local_point);
                let axis_b = xf_b.q.mul_t(-normal);
                let ib = self.pb.support(axis_b);
                let point_b = xf_b.mul(self.pb.vertices[ib]);
                (usize::MAX, ib, dot(point_b - point_a, normal))
            }
            SepType::FaceB => {
                let normal = xf_b.q.mul(self.axis);
                let point_b = xf_b.mul(self.local_point);
                let axis_a = xf_a.q.mul_t(-normal);
                let ia = self.pa.support(axis_a);
                let point_a = xf_a.mul(self.pa.vertices[ia]);
                (ia, usize::MAX, dot(point_a - point_b, normal))
            }
        }
    }

    fn evaluate(&self, ia: usize, ib: usize, t: f32) -> f32 {
        let xf_a = self.sweep_a.transform(t);
        let xf_b = self.sweep_b.transform(t);
        match self.kind {
            SepType::Points => {
                let point_a = xf_a.mul(self.pa.vertices[ia]);
                let point_b = xf_b.mul(self.pb.vertices[ib]);
                dot(point_b - point_a, self.axis)
            }
            SepType::FaceA => {
                let normal = xf_a.q.mul(self.axis);
                let point_a = xf_a.mul(self.local_point);
                let point_b = xf_b.mul(self.pb.vertices[ib]);
                dot(point_b - point_a, normal)
            }
            SepType::FaceB => {
                let normal = xf_b.q.mul(self.axis);
                let point_b = xf_b.mul(self.local_point);
                let point_a = xf_a.mul(self.pa.vertices[ia]);
                dot(point_a - point_b, normal)
            }
        }
    }
}

/// `b2TOIOutput::State`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ToiState {
    Unknown,
    Failed,
    Overlapped,
    Touching,
    Separated,
}

/// `b2TimeOfImpact` with `tMax` 1.
pub fn time_of_impact(pa: &Proxy, sweep_a: Sweep, pb: &Proxy, sweep_b: Sweep) -> (ToiState, f32) {
    let t_max = 1.0f32;
    let mut state = ToiState::Unknown;
    let mut out_t;
    let (mut sweep_a, mut sweep_b) = (sweep_a, sweep_b);
    sweep_a.normalize();
    sweep_b.normalize();
    let total_radius = pa.radius + pb.radius;
    let target = max(LINEAR_SLOP, total_radius - 3.0 * LINEAR_SLOP);
    let tolerance = 0.25 * LINEAR_SLOP;
    let mut t1 = 0.0f32;
    let k_max_iterations = 20;
    let mut iter = 0;
    let mut cache = SimplexCache::default();
    loop {
        let xf_a = sweep_a.transform(t1);
        let xf_b = sweep_b.transform(t1);
        let dist = distance_cores(&mut cache, pa, &xf_a, pb, &xf_b);
        if dist <= 0.0 {
            state = ToiState::Overlapped;
            out_t = 0.0;
            break;
        }
        if dist < target + tolerance {
            state = ToiState::Touching;
            out_t = t1;
            break;
        }
        let fcn = SeparationFunction::new(&cache, pa, sweep_a, pb, sweep_b, t1);
        let mut done = false;
        let mut t2 = t_max;
        let mut push_back_iter = 0;
        out_t = t_max;
        loop {
            let (ia, ib, mut s2) = fcn.find_min_separation(t2);
            if s2 > target + tolerance {
                state = ToiState::Separated;
                out_t = t_max;
                done = true;
                break;
            }
            if s2 > target - tolerance {
                t1 = t2;
                break;
            }
            let mut s1 = fcn.evaluate(ia, ib, t1);
            if s1 < target - tolerance {
                state = ToiState::Failed;
                out_t = t1;
                done = true;
                break;
            }
            if s1 <= target + tolerance {
                state = ToiState::Touching;
                out_t = t1;
                done = true;
                break;
            }
            let mut root_iter_count = 0;
            let (mut a1, mut a2) = (t1, t2);
            loop {
                let t =
                    if root_iter_count & 1 != 0 { a1 + (target - s1) * (a2 - a1) / (s2 - s1) } else { 0.5 * (a1 + a2) };
                root_iter_count += 1;
                let s = fcn.evaluate(ia, ib, t);
                if abs(s - target) < tolerance {
                    t2 = t;
                    break;
                }
                if s > target {
                    a1 = t;
                    s1 = s;
                } else {
                    a2 = t;
                    s2 = s;
                }
                if root_iter_count == 50 {
                    break;
                }
            }
            push_back_iter += 1;
            if push_back_iter == MAX_POLYGON_VERTICES {
                break;
            }
        }
        iter += 1;
        if done {
            break;
        }
        if iter == k_max_iterations {
            state = ToiState::Failed;
            out_t = t1;
            break;
        }
    }
    (state, out_t)
}
