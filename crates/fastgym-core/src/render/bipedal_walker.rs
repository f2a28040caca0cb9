//! BipedalWalker's picture, as Gymnasium 1.4 draws it: a surface as wide as the view plus
//! the scroll (`600 + max(0, scroll) * 30` pixels, the walker's hull 4 m from the view's
//! left edge), on which the sky, the clouds (at half the scroll: parallax), the terrain's
//! grass polygons near the view, one lidar ray (a sweep of ten rays out and back, one per
//! frame, then eighty frames without), every terrain body (the edges as anti-aliased lines,
//! the hardcore obstacles as outlined polygons, last made first), the legs, the hull and
//! the start flag are drawn in Gymnasium's order with pygame's primitives ([`super::gfx`]);
//! the surface is then flipped and its last 600 columns are the frame.
//!
//! Which lidar ray a frame shows is the count of frames drawn since the reset
//! (`State::lidar_render`, which [`rendered`] advances, as Gymnasium's `render` advances
//! its `lidar_render`). A ray's end is Box2D's hit point, `(1 - f) * p1 + f * p2` in
//! float32 for the fraction `f` the observation holds, or the ray's far end when it hit
//! nothing.

use super::gfx::{aapolygon, c_int, c_int_points, draw_aalines, draw_line, draw_polygon, sint16_points};
use super::{Canvas, Rgb};
use crate::box2d::collision::Shape;
use crate::box2d::math::Vec2;
use crate::box2d::world::BodyType;
use crate::envs::bipedal_walker::{
    BipedalWalker, State, LIDAR_RANGE, SCALE, TERRAIN_HEIGHT, TERRAIN_LENGTH, TERRAIN_STEP, VIEWPORT_H, VIEWPORT_W,
};

const SKY: Rgb = Rgb(215, 215, 255);
const WHITE: Rgb = Rgb(255, 255, 255);
const GRASS: Rgb = Rgb(102, 153, 76);
const LIDAR: Rgb = Rgb(255, 0, 0);
const OBSTACLE: (Rgb, Rgb) = (Rgb(255, 255, 255), Rgb(153, 153, 153));
const HULL: (Rgb, Rgb) = (Rgb(127, 51, 229), Rgb(76, 76, 127));
/// The legs' colours for Gymnasium's `i = -1` (the left legs) and `i = +1`.
const LEGS: [(Rgb, Rgb); 2] = [(Rgb(178, 101, 152), Rgb(127, 76, 101)), (Rgb(128, 51, 102), Rgb(77, 26, 51))];
const FLAG: Rgb = Rgb(230, 51, 0);
const BLACK: Rgb = Rgb(0, 0, 0);

/// `pygame.draw.polygon` then `gfxdraw.aapolygon` with the same points and colour.
fn polygon(c: &mut Canvas, points: &[(f64, f64)], color: Rgb) {
    if let Some(p) = c_int_points(points) {
        draw_polygon(c, &p, color);
    }
    if let Some(p) = sint16_points(points) {
        aapolygon(c, &p, color);
    }
}

/// `pygame.draw.lines(surface, color, closed, points)` (width 1): each segment a
/// `pygame.draw.line` between the points read as C `int`s, and the closing one if `closed`
/// (and there are more than two points).
fn lines(c: &mut Canvas, points: &[(f64, f64)], closed: bool, color: Rgb) {
    let Some(p) = c_int_points(points) else { return };
    for pair in p.windows(2) {
        draw_line(c, pair[0], pair[1], color);
    }
    if closed && p.len() > 2 {
        draw_line(c, p[p.len() - 1], p[0], color);
    }
}

/// A body's polygon as Gymnasium draws it: filled and anti-aliased in `color1`, then its
/// closed path (the first point repeated) outlined by `pygame.draw.polygon(..., width=1)`
/// (`lines`, closed) and anti-aliased in `color2`.
fn outlined(c: &mut Canvas, path: &[(f64, f64)], (color1, color2): (Rgb, Rgb)) {
    polygon(c, path, color1);
    let mut closed = path.to_vec();
    closed.push(path[0]);
    lines(c, &closed, true, color2);
    if let Some(p) = sint16_points(&closed) {
        aapolygon(c, &p, color2);
    }
}

/// A fixture's vertices as Gymnasium computes them: `body.transform * v * SCALE`, in
/// float32 (pybox2d's `b2Transform` and `b2Vec2` products).
fn path(xf: &crate::box2d::math::Transform, vertices: &[Vec2]) -> Vec<(f64, f64)> {
    vertices
        .iter()
        .map(|v| {
            let p = xf.mul(*v);
            (f64::from(p.x * SCALE as f32), f64::from(p.y * SCALE as f32))
        })
        .collect()
}

/// What drawing a frame changes: Gymnasium's `lidar_render = (lidar_render + 1) % 100`.
pub fn rendered(s: &mut State) {
    s.lidar_render = (s.lidar_render + 1) % 100;
}

/// The lidar ray drawn this frame (after [`rendered`]), from the hull to its end, in
/// metres; None on frames that draw none.
fn lidar_ray(s: &State) -> Option<((f64, f64), (f64, f64))> {
    let i = usize::from(s.lidar_render);
    if i >= 20 {
        return None;
    }
    let k = if i < 10 { i } else { 19 - i };
    let pos = s.world.bodies[usize::from(s.hull)].xf.p;
    let (px, py) = (f64::from(pos.x), f64::from(pos.y));
    let t = 1.5 * k as f64 / 10.0;
    let end = (px + t.sin() * LIDAR_RANGE, py - t.cos() * LIDAR_RANGE);
    let f = s.obs[14 + k];
    let p2 = if f < 1.0 {
        // b2World::RayCast's hit point, handed to the callback.
        let (ex, ey) = (end.0 as f32, end.1 as f32);
        let g = 1.0f32 - f;
        (f64::from(g * pos.x + f * ex), f64::from(g * pos.y + f * ey))
    } else {
        end
    };
    Some(((px, py), p2))
}

/// The `rgb_array` frame of `s` (drawn after [`rendered`] has counted it).
pub fn bipedal_walker_frame(_p: &BipedalWalker, s: &State) -> Canvas {
    let hull = &s.world.bodies[usize::from(s.hull)];
    let scroll = f64::from(hull.xf.p.x) - VIEWPORT_W / SCALE / 5.0;
    let width = c_int(VIEWPORT_W + scroll.max(0.0) * SCALE).unwrap_or(VIEWPORT_W as i32).max(1) as usize;
    let mut c = Canvas::new(width, VIEWPORT_H as usize);
    let left = scroll * SCALE;
    polygon_fill(&mut c, &[(left, 0.0), (left + VIEWPORT_W, 0.0), (left + VIEWPORT_W, VIEWPORT_H), (left, VIEWPORT_H)]);
    for cloud in &s.clouds {
        let x1 = cloud.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
        let x2 = cloud.iter().map(|p| p.0).fold(f64::NEG_INFINITY, f64::max);
        if x2 < scroll / 2.0 || x1 > scroll / 2.0 + VIEWPORT_W / SCALE {
            continue;
        }
        let pts: Vec<(f64, f64)> = cloud.iter().map(|p| (p.0 * SCALE + scroll * SCALE / 2.0, p.1 * SCALE)).collect();
        polygon(&mut c, &pts, WHITE);
    }
    for i in 0..TERRAIN_LENGTH - 1 {
        let (x0, y0, x1, y1) = (s.terrain_x[i], s.terrain_y[i], s.terrain_x[i + 1], s.terrain_y[i + 1]);
        if x1 < scroll || x0 > scroll + VIEWPORT_W / SCALE {
            continue;
        }
        let poly = [(x0, y0), (x1, y1), (x1, 0.0), (x0, 0.0)].map(|(x, y)| (x * SCALE, y * SCALE));
        polygon(&mut c, &poly, GRASS);
    }
    if let Some(((x1, y1), (x2, y2))) = lidar_ray(s) {
        lines(&mut c, &[(x1 * SCALE, y1 * SCALE), (x2 * SCALE, y2 * SCALE)], false, LIDAR);
    }
    // The terrain's bodies, last made first (Gymnasium reverses its list): each has one
    // fixture, an edge (coloured by its index among the edges) or an obstacle's polygon. A
    // reset destroys every body, so the new episode's fixtures fill the freed slots from the
    // first on, in the order they are made; slots past them may hold freed fixtures.
    let count = s.world.fixture_count();
    let terrain: Vec<usize> = (0..count)
        .filter(|&f| {
            let fixture = &s.world.fixtures[f];
            fixture.used && s.world.bodies[usize::from(fixture.body)].kind == BodyType::Static
        })
        .collect();
    let mut edge = terrain.iter().filter(|&&f| matches!(s.world.fixtures[f].def.shape, Shape::Edge { .. })).count();
    for &f in terrain.iter().rev() {
        let fixture = &s.world.fixtures[f];
        let xf = &s.world.bodies[usize::from(fixture.body)].xf;
        match fixture.def.shape {
            Shape::Edge { v1, v2 } => {
                edge -= 1;
                let color = Rgb(76, if edge % 2 == 0 { 255 } else { 204 }, 76);
                let p = path(xf, &[v1, v2]);
                draw_aalines(&mut c, &[(p[0].0 as f32, p[0].1 as f32), (p[1].0 as f32, p[1].1 as f32)], color);
            }
            Shape::Polygon(poly) => outlined(&mut c, &path(xf, &poly.vertices[..poly.count]), OBSTACLE),
            _ => {}
        }
    }
    let walker = s.legs.iter().enumerate().map(|(k, &b)| (b, LEGS[k / 2])).chain(std::iter::once((s.hull, HULL)));
    for (b, colors) in walker {
        let body = &s.world.bodies[usize::from(b)];
        for &f in body.fixtures.as_slice() {
            if let Shape::Polygon(poly) = s.world.fixtures[usize::from(f)].def.shape {
                outlined(&mut c, &path(&body.xf, &poly.vertices[..poly.count]), colors);
            }
        }
    }
    let flagy1 = TERRAIN_HEIGHT * SCALE;
    let flagy2 = flagy1 + 50.0;
    let x = TERRAIN_STEP * 3.0 * SCALE;
    draw_aalines(&mut c, &[(x as f32, flagy1 as f32), (x as f32, flagy2 as f32)], BLACK);
    let flag = [(x, flagy2), (x, flagy2 - 10.0), (x + 25.0, flagy2 - 5.0)];
    if let Some(p) = c_int_points(&flag) {
        draw_polygon(&mut c, &p, FLAG);
    }
    lines(&mut c, &[flag[0], flag[1], flag[2], flag[0]], false, BLACK);
    c.flip_vertical();
    crop_right(&c, VIEWPORT_W as usize)
}

/// `pygame.draw.polygon` alone (the sky).
fn polygon_fill(c: &mut Canvas, points: &[(f64, f64)]) {
    if let Some(p) = c_int_points(points) {
        draw_polygon(c, &p, SKY);
    }
}

/// The last `w` columns of `c` (NumPy's `frame[:, -w:]`: all of it if narrower).
fn crop_right(c: &Canvas, w: usize) -> Canvas {
    let w = w.min(c.width);
    let from = c.width - w;
    let mut out = Canvas::new(w, c.height);
    for y in 0..c.height {
        let src = (y * c.width + from) * 3;
        out.pixels[y * w * 3..(y + 1) * w * 3].copy_from_slice(&c.pixels[src..src + w * 3]);
    }
    out
}
