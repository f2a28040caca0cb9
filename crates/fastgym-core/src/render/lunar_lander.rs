//! LunarLander's picture: the sky above the terrain, the lander and its legs, the flags,
//! drawn in Gymnasium's order on a 600x400 surface and flipped, each shape as Gymnasium
//! draws it (`pygame.draw.polygon` then `gfxdraw.aapolygon`, the lander's outline with
//! `pygame.draw.aalines`, the flagpoles with `pygame.draw.line`), the flags once per
//! fixture drawn as Gymnasium's loop draws them.
//!
//! The engines' particles come first, each a `pygame.draw.circle` (twice, as Gymnasium
//! draws its `color1` and `color2`, the same colour from the particle's `ttl`), each followed
//! by the flags as Gymnasium's loop draws them after every fixture.

use super::gfx::{aapolygon, c_int_points, draw_aalines, draw_line, draw_polygon, set_pixel, sint16_points};
use super::{Canvas, Rgb};
use crate::envs::lunar_lander::{LunarLander, State, CHUNKS, SCALE, VIEWPORT_H, VIEWPORT_W};

const BLACK: Rgb = Rgb(0, 0, 0);
const LANDER_FILL: Rgb = Rgb(128, 102, 230);
const LANDER_EDGE: Rgb = Rgb(77, 77, 128);

/// `pygame.draw.polygon` then `gfxdraw.aapolygon` with the same points and colour.
fn polygon(c: &mut Canvas, points: &[(f64, f64)], color: Rgb) {
    if let Some(p) = c_int_points(points) {
        draw_polygon(c, &p, color);
    }
    if let Some(p) = sint16_points(points) {
        aapolygon(c, &p, color);
    }
}

/// `pygame.draw.circle` with Gymnasium's particle radius (`2 / SCALE` in float32, times
/// `SCALE`: 2.0000001, which pygame takes as 2) at `center`, which pygame truncates: the
/// 12 pixels of pygame's filled circle of radius 2.
fn particle_circle(c: &mut Canvas, center: (f32, f32), color: Rgb) {
    let (x, y) = (center.0 as i32, center.1 as i32);
    for dy in -2..=1 {
        let reach = if dy == -2 || dy == 1 { -1..=0 } else { -2..=1 };
        for dx in reach {
            set_pixel(c, x.saturating_add(dx), y.saturating_add(dy), color);
        }
    }
}

/// A particle's colour: `int(max(0.2, 0.15 + ttl) * 255)`, `int(max(0.2, 0.5 * ttl) * 255)` twice.
fn particle_color(ttl: f64) -> Rgb {
    let red = (0.2f64.max(0.15 + ttl) * 255.0) as u8;
    let other = (0.2f64.max(0.5 * ttl) * 255.0) as u8;
    Rgb(red, other, other)
}

/// The flags, as Gymnasium draws them after each fixture.
fn flags(c: &mut Canvas, s: &State) {
    for x in [s.helipad_x1, s.helipad_x2] {
        let x = x * SCALE;
        let flagy1 = s.helipad_y * SCALE;
        let flagy2 = flagy1 + 50.0;
        draw_line(c, (x as i32, flagy1 as i32), (x as i32, flagy2 as i32), Rgb(255, 255, 255));
        polygon(c, &[(x, flagy2), (x, flagy2 - 10.0), (x + 25.0, flagy2 - 5.0)], Rgb(204, 204, 0));
    }
}

/// The `rgb_array` frame of `s`, with its engines' particles (oldest first, as Gymnasium's
/// `render()` has aged them).
pub fn lunar_lander_frame(_p: &LunarLander, s: &State) -> Canvas {
    let (w, h) = (VIEWPORT_W as usize, VIEWPORT_H as usize);
    let mut c = Canvas::filled(w, h, Rgb(255, 255, 255));
    let chunk_x = crate::envs::lunar_lander::chunk_x();
    let top = VIEWPORT_H / SCALE;
    for i in 0..CHUNKS - 1 {
        let (p1, p2) = ((chunk_x[i], s.smooth_y[i]), (chunk_x[i + 1], s.smooth_y[i + 1]));
        let poly = [p1, p2, (p2.0, top), (p1.0, top)].map(|(x, y)| (x * SCALE, y * SCALE));
        polygon(&mut c, &poly, BLACK);
    }
    for (at, ttl) in s.particles.iter().map(|q| (q.position(), q.ttl)) {
        // `trans * f.shape.pos * SCALE`: the body's position (the circle is at its centre)
        // times SCALE in float32, as pybox2d's b2Vec2 computes it.
        let center = (at.x * SCALE as f32, at.y * SCALE as f32);
        let color = particle_color(ttl);
        particle_circle(&mut c, center, color);
        particle_circle(&mut c, center, color);
        flags(&mut c, s);
    }
    for &b in [s.lander, s.legs[0], s.legs[1]].iter() {
        let body = &s.world.bodies[usize::from(b)];
        for &f in body.fixtures.as_slice() {
            if let crate::box2d::collision::Shape::Polygon(poly) = s.world.fixtures[usize::from(f)].def.shape {
                let path: Vec<(f32, f32)> = poly.vertices[..poly.count]
                    .iter()
                    .map(|v| {
                        let p = body.xf.mul(*v);
                        (p.x * SCALE as f32, p.y * SCALE as f32)
                    })
                    .collect();
                let path64: Vec<(f64, f64)> = path.iter().map(|&(x, y)| (f64::from(x), f64::from(y))).collect();
                polygon(&mut c, &path64, LANDER_FILL);
                let mut closed = path.clone();
                closed.push(path[0]);
                draw_aalines(&mut c, &closed, LANDER_EDGE);
            }
            flags(&mut c, s);
        }
    }
    c.flip_vertical();
    c
}
