//! `b2CollidePolygons` (Box2D 2.3.0's `b2CollidePolygon.cpp`): the manifold of two convex
//! polygons, in Box2D's order of float32 operations. BipedalWalkerHardcore's walker meets
//! its stumps, stairs and pit walls (static polygons) through it.

use super::collision::{clip_segment_to_line, ClipVertex, Manifold, ManifoldType, Polygon, FACE, VERTEX};
use super::collision::{feature, feature_parts, POLYGON_RADIUS};
use super::math::*;

/// `b2EdgeSeparation`: the separation of `poly2` from edge `edge1`'s normal of `poly1`.
fn edge_separation(poly1: &Polygon, xf1: &Transform, edge1: usize, poly2: &Polygon, xf2: &Transform) -> f32 {
    let normal1_world = xf1.q.mul(poly1.normals[edge1]);
    let normal1 = xf2.q.mul_t(normal1_world);
    let mut index = 0;
    let mut min_dot = f32::MAX;
    for i in 0..poly2.count {
        let d = dot(poly2.vertices[i], normal1);
        if d < min_dot {
            min_dot = d;
            index = i;
        }
    }
    let v1 = xf1.mul(poly1.vertices[edge1]);
    let v2_ = xf2.mul(poly2.vertices[index]);
    dot(v2_ - v1, normal1_world)
}

/// `b2FindMaxSeparation`: the edge of `poly1` of largest separation, by Box2D 2.3.0's local
/// search from the normal closest to the centroids' direction.
fn find_max_separation(poly1: &Polygon, xf1: &Transform, poly2: &Polygon, xf2: &Transform) -> (usize, f32) {
    let count1 = poly1.count;
    let d = xf2.mul(poly2.centroid) - xf1.mul(poly1.centroid);
    let d_local1 = xf1.q.mul_t(d);
    let mut edge = 0;
    let mut max_dot = -f32::MAX;
    for i in 0..count1 {
        let v = dot(poly1.normals[i], d_local1);
        if v > max_dot {
            max_dot = v;
            edge = i;
        }
    }
    let s = edge_separation(poly1, xf1, edge, poly2, xf2);
    let prev_edge = if edge >= 1 { edge - 1 } else { count1 - 1 };
    let s_prev = edge_separation(poly1, xf1, prev_edge, poly2, xf2);
    let next_edge = if edge + 1 < count1 { edge + 1 } else { 0 };
    let s_next = edge_separation(poly1, xf1, next_edge, poly2, xf2);
    let (backwards, mut best_edge, mut best_separation) = if s_prev > s && s_prev > s_next {
        (true, prev_edge, s_prev)
    } else if s_next > s {
        (false, next_edge, s_next)
    } else {
        return (edge, s);
    };
    loop {
        let edge = if backwards {
            if best_edge >= 1 {
                best_edge - 1
            } else {
                count1 - 1
            }
        } else if best_edge + 1 < count1 {
            best_edge + 1
        } else {
            0
        };
        let s = edge_separation(poly1, xf1, edge, poly2, xf2);
        if s > best_separation {
            best_edge = edge;
            best_separation = s;
        } else {
            break;
        }
    }
    (best_edge, best_separation)
}

/// `b2FindIncidentEdge`: the edge of `poly2` most anti-parallel to `poly1`'s `edge1`.
fn find_incident_edge(
    poly1: &Polygon,
    xf1: &Transform,
    edge1: usize,
    poly2: &Polygon,
    xf2: &Transform,
) -> [ClipVertex; 2] {
    let normal1 = xf2.q.mul_t(xf1.q.mul(poly1.normals[edge1]));
    let mut index = 0;
    let mut min_dot = f32::MAX;
    for i in 0..poly2.count {
        let d = dot(normal1, poly2.normals[i]);
        if d < min_dot {
            min_dot = d;
            index = i;
        }
    }
    let i1 = index;
    let i2 = if i1 + 1 < poly2.count { i1 + 1 } else { 0 };
    [
        ClipVertex { v: xf2.mul(poly2.vertices[i1]), id: feature(edge1 as u8, i1 as u8, FACE, VERTEX) },
        ClipVertex { v: xf2.mul(poly2.vertices[i2]), id: feature(edge1 as u8, i2 as u8, FACE, VERTEX) },
    ]
}

/// `b2CollidePolygons(manifold, polyA, xfA, polyB, xfB)`; the normal points from A to B.
pub fn collide_polygons(poly_a: &Polygon, xf_a: &Transform, poly_b: &Polygon, xf_b: &Transform) -> Manifold {
    let mut manifold = Manifold::default();
    let total_radius = POLYGON_RADIUS + POLYGON_RADIUS;
    let (edge_a, separation_a) = find_max_separation(poly_a, xf_a, poly_b, xf_b);
    if separation_a > total_radius {
        return manifold;
    }
    let (edge_b, separation_b) = find_max_separation(poly_b, xf_b, poly_a, xf_a);
    if separation_b > total_radius {
        return manifold;
    }
    const RELATIVE_TOL: f32 = 0.98;
    const ABSOLUTE_TOL: f32 = 0.001;
    let (poly1, poly2, xf1, xf2, edge1, flip) = if separation_b > RELATIVE_TOL * separation_a + ABSOLUTE_TOL {
        manifold.kind = ManifoldType::FaceB;
        (poly_b, poly_a, xf_b, xf_a, edge_b, true)
    } else {
        manifold.kind = ManifoldType::FaceA;
        (poly_a, poly_b, xf_a, xf_b, edge_a, false)
    };
    let incident = find_incident_edge(poly1, xf1, edge1, poly2, xf2);
    let count1 = poly1.count;
    let iv1 = edge1;
    let iv2 = if edge1 + 1 < count1 { edge1 + 1 } else { 0 };
    let mut v11 = poly1.vertices[iv1];
    let mut v12 = poly1.vertices[iv2];
    let mut local_tangent = v12 - v11;
    local_tangent.normalize();
    let local_normal = cross_vs(local_tangent, 1.0);
    let plane_point = 0.5 * (v11 + v12);
    let tangent = xf1.q.mul(local_tangent);
    let normal = cross_vs(tangent, 1.0);
    v11 = xf1.mul(v11);
    v12 = xf1.mul(v12);
    let front_offset = dot(normal, v11);
    let side_offset1 = -dot(tangent, v11) + total_radius;
    let side_offset2 = dot(tangent, v12) + total_radius;
    let (clip1, np) = clip_segment_to_line(&incident, -tangent, side_offset1, iv1);
    if np < 2 {
        return manifold;
    }
    let (clip2, np) = clip_segment_to_line(&clip1, tangent, side_offset2, iv2);
    if np < 2 {
        return manifold;
    }
    manifold.local_normal = local_normal;
    manifold.local_point = plane_point;
    let mut point_count = 0;
    for c in &clip2 {
        let separation = dot(normal, c.v) - front_offset;
        if separation <= total_radius {
            let cp = &mut manifold.points[point_count];
            cp.local_point = xf2.mul_t(c.v);
            cp.id = if flip {
                let (ia, ib, ta, tb) = feature_parts(c.id);
                feature(ib, ia, tb, ta)
            } else {
                c.id
            };
            point_count += 1;
        }
    }
    manifold.point_count = point_count;
    manifold
}
