//! Pendulum-v1's picture: the rod from the axle, a round end at each side of it, the axle,
//! and, once a torque has been applied, a curved arrow showing it.
//!
//! The scene, its scale and its colours are Gymnasium 1.4's `PendulumEnv.render`: the world
//! spans `±2.2` across the square picture, y up (drawn y down and flipped, as Gymnasium
//! does); the rod is 1 long and 0.2 wide. Gymnasium pastes a picture of a clockwise arrow
//! (`assets/clockwise.png`), scaled to a square of side `scale * |u| / 2` and mirrored for a
//! counter-clockwise (positive) torque, centred on the axle; fastgym draws the same arrow
//! with shapes: three quarters of a ring from the top round to the left, ending in an
//! arrowhead, laid out on the image's own pixel grid and scaled the same way.

use super::canvas::{Canvas, Edges, FillRule, Point, Rgb};
use std::f64::consts::{FRAC_PI_2, PI};

/// Side of the square picture, in pixels (`PendulumEnv.screen_dim`).
pub const SCREEN_DIM: usize = 500;
/// Largest side accepted, so that a mistaken size cannot allocate gigabytes.
pub const MAX_SCREEN_DIM: usize = 8192;
/// Half the width of the world shown, in world units.
pub const BOUND: f64 = 2.2;
pub const BACKGROUND: Rgb = Rgb(255, 255, 255);
pub const ROD_COLOR: Rgb = Rgb(204, 77, 77);
pub const AXLE_COLOR: Rgb = Rgb(0, 0, 0);
pub const ARROW_COLOR: Rgb = Rgb(0, 0, 0);
/// Rod length and width, and the axle's radius, in world units.
pub const ROD_LENGTH: f64 = 1.0;
pub const ROD_WIDTH: f64 = 0.2;
pub const AXLE_RADIUS: f64 = 0.05;

/// Gymnasium's arrow picture is this many pixels wide and high; the arrow's geometry
/// below is in its pixels (x right, y down).
const ARROW_IMAGE_WIDTH: f64 = 329.0;
const ARROW_IMAGE_HEIGHT: f64 = 312.0;
/// Centre, mid-line radius and half-thickness of the ring.
const RING_CENTER: Point = (172.5, 155.75);
const RING_RADIUS: f64 = 151.0;
const RING_HALF_WIDTH: f64 = 5.0;
/// The ring runs clockwise on screen from straight up round to the far left.
const RING_START: f64 = -FRAC_PI_2;
const RING_END: f64 = PI;
/// The arrowhead at the ring's end, pointing up: tip, left barb, notch, right barb.
const HEAD: [Point; 4] = [(21.5, 110.5), (-0.5, 170.5), (22.0, 153.0), (45.5, 170.5)];
/// Segments of the ring's outline.
const RING_SEGMENTS: usize = 96;

/// The picture of the pendulum at angle `theta` (0 upright, counter-clockwise positive),
/// with the arrow for the last (clipped) torque `last_u` if there is one, as a
/// `screen_dim` x `screen_dim` frame. Sizes above [`MAX_SCREEN_DIM`] are drawn at that size.
pub fn frame(theta: f64, last_u: Option<f64>, screen_dim: usize) -> Canvas {
    let dim = screen_dim.min(MAX_SCREEN_DIM);
    let mut canvas = Canvas::filled(dim, dim, BACKGROUND);
    let scale = dim as f64 / (BOUND * 2.0);
    let offset = (dim / 2) as f64;
    let rod_length = ROD_LENGTH * scale;
    let half = ROD_WIDTH * scale / 2.0;

    // The rod, turned by theta + pi/2 from the x axis: straight up for theta = 0.
    let angle = theta + FRAC_PI_2;
    let (c, s) = (angle.cos(), angle.sin());
    let turn = |u: f64, v: f64| -> Point { (u * c - v * s + offset, u * s + v * c + offset) };
    let rod = [turn(0.0, -half), turn(0.0, half), turn(rod_length, half), turn(rod_length, -half)];
    canvas.fill_polygon(&rod, ROD_COLOR, FillRule::NonZero, Edges::Smooth);
    // Gymnasium's circles are centred on a whole pixel, `r` pixels out from its centre.
    let end_radius = half.trunc() + 0.5;
    canvas.fill_circle(offset + 0.5, offset + 0.5, end_radius, ROD_COLOR, Edges::Smooth);
    let (ex, ey) = turn(rod_length, 0.0);
    if ex.is_finite() && ey.is_finite() {
        canvas.fill_circle(ex.trunc() + 0.5, ey.trunc() + 0.5, end_radius, ROD_COLOR, Edges::Smooth);
    }

    if let Some(u) = last_u.filter(|u| u.is_finite()) {
        draw_arrow(&mut canvas, u, scale, offset);
    }

    let axle = (AXLE_RADIUS * scale).trunc() + 0.5;
    canvas.fill_circle(offset + 0.5, offset + 0.5, axle, AXLE_COLOR, Edges::Smooth);
    canvas.flip_vertical();
    canvas
}

/// The torque arrow, placed as Gymnasium blits its picture: scaled to a `side` x `side`
/// square (`side = int(scale * |u| / 2)`), flipped vertically (and horizontally for a
/// positive torque) and centred on the axle, on the picture before its final flip.
fn draw_arrow(canvas: &mut Canvas, u: f64, scale: f64, offset: f64) {
    let side = (scale * u.abs() / 2.0).trunc().min(4.0 * canvas.width as f64);
    if side.is_nan() || side < 1.0 {
        return;
    }
    let corner = offset - (side / 2.0).floor();
    let mirror = u > 0.0;
    let place = |(px, py): Point| -> Point {
        let (sx, sy) = (px * side / ARROW_IMAGE_WIDTH, py * side / ARROW_IMAGE_HEIGHT);
        let x = if mirror { side - sx } else { sx };
        (corner + x, corner + side - sy)
    };
    let (cx, cy) = RING_CENTER;
    let at = |r: f64, a: f64| -> Point { (cx + r * a.cos(), cy + r * a.sin()) };
    let mut ring: Vec<Point> = Vec::with_capacity(2 * RING_SEGMENTS + 2);
    for k in 0..=RING_SEGMENTS {
        let a = RING_START + (RING_END - RING_START) * k as f64 / RING_SEGMENTS as f64;
        ring.push(place(at(RING_RADIUS + RING_HALF_WIDTH, a)));
    }
    for k in (0..=RING_SEGMENTS).rev() {
        let a = RING_START + (RING_END - RING_START) * k as f64 / RING_SEGMENTS as f64;
        ring.push(place(at(RING_RADIUS - RING_HALF_WIDTH, a)));
    }
    let head: Vec<Point> = HEAD.iter().map(|&p| place(p)).collect();
    canvas.fill_union(&[&ring, &head], ARROW_COLOR, Edges::Smooth);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn upright_rod_points_up_from_the_axle() {
        let c = frame(0.0, None, SCREEN_DIM);
        assert_eq!((c.width, c.height), (500, 500));
        assert_eq!(c.pixel(250, 200), Some(ROD_COLOR));
        assert_eq!(c.pixel(250, 300), Some(BACKGROUND));
        assert_eq!(c.pixel(250, 250), Some(AXLE_COLOR));
    }

    #[test]
    fn the_arrow_is_mirrored_by_the_torque_sign() {
        let cw = frame(PI, Some(-2.0), SCREEN_DIM);
        let ccw = frame(PI, Some(2.0), SCREEN_DIM);
        let none = frame(PI, None, SCREEN_DIM);
        assert_ne!(cw.pixels, ccw.pixels);
        assert_ne!(cw.pixels, none.pixels);
        // The clockwise arrow leaves its top-left quarter open (the ring runs from the top
        // round by the right to the arrowhead on the left); mirrored, the top-right one.
        let dark = |c: &Canvas, x0: usize, x1: usize| {
            (195..228)
                .flat_map(|y| (x0..x1).map(move |x| (x, y)))
                .filter(|&(x, y)| c.pixel(x, y) == Some(ARROW_COLOR))
                .count()
        };
        assert!(dark(&cw, 195, 245) < 5 && dark(&cw, 255, 305) > 50);
        assert!(dark(&ccw, 255, 305) < 5 && dark(&ccw, 195, 245) > 50);
        // A zero torque draws no arrow, as Gymnasium's zero-size picture does not.
        assert_eq!(frame(PI, Some(0.0), SCREEN_DIM).pixels, none.pixels);
    }
}
