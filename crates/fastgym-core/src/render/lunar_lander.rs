//! LunarLander's picture: the sky above the terrain, the lander and its legs, the flags,
//! drawn in Gymnasium's order on a 600x400 surface and flipped, each shape as Gymnasium
//! draws it (`pygame.draw.polygon` then `gfxdraw.aapolygon`, the lander's outline with
//! `pygame.draw.aalines`, the flagpoles with `pygame.draw.line`), the flags once per
//! fixture drawn as Gymnasium's loop draws them.
//!
//! Not drawn: the engines' particles. Gymnasium adds them to its Box2D world as bodies
//! (circles that fall and bounce on the terrain, and that its `render()` ages and removes);
//! this port's world cannot destroy bodies yet, so frames taken while particles live (up to
//! seven frames after an engine fires) lack them. Everything else is Gymnasium's frame.

use super::gfx::{aapolygon, c_int_points, draw_aalines, draw_line, draw_polygon, sint16_points};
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

/// The `rgb_array` frame of `s`.
pub fn lunar_lander_frame(_p: &LunarLander, s: &State) -> Canvas {
    let (w, h) = (VIEWPORT_W as usize, VIEWPORT_H as usize);
    let mut c = Canvas::filled(w, h, Rgb(255, 255, 255));
    let chunk_x: [f64; CHUNKS] = std::array::from_fn(|i| VIEWPORT_W / SCALE / (CHUNKS - 1) as f64 * i as f64);
    let top = VIEWPORT_H / SCALE;
    for i in 0..CHUNKS - 1 {
        let (p1, p2) = ((chunk_x[i], s.smooth_y[i]), (chunk_x[i + 1], s.smooth_y[i + 1]));
        let poly = [p1, p2, (p2.0, top), (p1.0, top)].map(|(x, y)| (x * SCALE, y * SCALE));
        polygon(&mut c, &poly, BLACK);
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
            for x in [s.helipad_x1, s.helipad_x2] {
                let x = x * SCALE;
                let flagy1 = s.helipad_y * SCALE;
                let flagy2 = flagy1 + 50.0;
                draw_line(&mut c, (x as i32, flagy1 as i32), (x as i32, flagy2 as i32), Rgb(255, 255, 255));
                polygon(&mut c, &[(x, flagy2), (x, flagy2 - 10.0), (x + 25.0, flagy2 - 5.0)], Rgb(204, 204, 0));
            }
        }
    }
    c.flip_vertical();
    c
}
