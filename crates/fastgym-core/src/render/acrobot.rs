//! Acrobot-v1's picture: the two links hanging from the pivot, a joint at the top of each,
//! and the line the free end must swing above, pixel for pixel as Gymnasium 1.4's
//! `AcrobotEnv.render` draws them.
//!
//! The world spans `±(l1 + l2 + 0.2)` across the square picture, y up (drawn y down, then
//! flipped, as Gymnasium does); each link is a bar 0.2 wide (turned by
//! `pygame.math.Vector2.rotate_rad`, outlined with `gfxdraw.aapolygon` and filled with
//! `gfxdraw.filled_polygon`), each joint a disc of radius 0.1 (`aacircle`, `filled_circle`)
//! and the target line `pygame.draw.line` at height 1 (in world units) above the pivot.
//! The primitives are [`super::gfx`]'s, fed the numbers Gymnasium computes, in its order.

use super::canvas::{Canvas, Rgb};
use super::gfx::{c_int, circle_pair, draw_line, polygon_pair, sint16, turned_rect};
use std::f64::consts::PI;

/// Side of the square picture, in pixels (`AcrobotEnv.SCREEN_DIM`).
pub const SCREEN_DIM: usize = 500;
/// Largest side accepted, so that a mistaken size cannot allocate gigabytes.
pub const MAX_SCREEN_DIM: usize = 8192;
pub const BACKGROUND: Rgb = Rgb(255, 255, 255);
pub const LINK_COLOR: Rgb = Rgb(0, 204, 204);
pub const JOINT_COLOR: Rgb = Rgb(204, 204, 0);
pub const TARGET_LINE_COLOR: Rgb = Rgb(0, 0, 0);
/// World units beyond the reach of both links on each side of the picture.
pub const MARGIN: f64 = 0.2;
/// Half the width of a link, and the radius of a joint, in world units.
pub const LINK_HALF_WIDTH: f64 = 0.1;
pub const JOINT_RADIUS: f64 = 0.1;
/// The target line is at this height above the pivot and reaches this far to each side
/// (both in world units, fixed whatever the link lengths).
pub const TARGET_LINE_HEIGHT: f64 = 1.0;
pub const TARGET_LINE_HALF_LENGTH: f64 = 2.2;

/// The picture of the state with angles `theta1` (of the first link, 0 hanging down) and
/// `theta2` (of the second, relative to the first), as a `screen_dim` x `screen_dim` frame.
/// Sizes above [`MAX_SCREEN_DIM`] are drawn at that size.
pub fn frame(theta1: f64, theta2: f64, link_length_1: f64, link_length_2: f64, screen_dim: usize) -> Canvas {
    let dim = screen_dim.min(MAX_SCREEN_DIM);
    let mut canvas = Canvas::filled(dim, dim, BACKGROUND);
    let bound = link_length_1 + link_length_2 + MARGIN;
    let scale = dim as f64 / (bound * 2.0);
    let offset = dim as f64 / 2.0;

    // xys = np.array([[0, 0], p1])[:, ::-1], p1 = [-l1 cos(t1) scale, l1 sin(t1) scale].
    let p1 = (-link_length_1 * theta1.cos() * scale, link_length_1 * theta1.sin() * scale);
    let joints = [(0.0, 0.0), (p1.1, p1.0)];
    let thetas = [theta1 - PI / 2.0, theta1 + theta2 - PI / 2.0];
    let lengths = [link_length_1 * scale, link_length_2 * scale];

    let line_y = TARGET_LINE_HEIGHT * scale + offset;
    let ends = (c_int(-TARGET_LINE_HALF_LENGTH * scale + offset), c_int(TARGET_LINE_HALF_LENGTH * scale + offset));
    if let (Some(x0), Some(x1), Some(y)) = (ends.0, ends.1, c_int(line_y)) {
        draw_line(&mut canvas, (x0, y), (x1, y), TARGET_LINE_COLOR);
    }

    for (((x, y), th), llen) in joints.into_iter().zip(thetas).zip(lengths) {
        let (x, y) = (x + offset, y + offset);
        let sides = (0.0, llen, LINK_HALF_WIDTH * scale, -LINK_HALF_WIDTH * scale);
        let bar = turned_rect(sides, th, |(u, v)| (u + x, v + y));
        polygon_pair(&mut canvas, &bar, LINK_COLOR);
        if let (Some(jx), Some(jy), Some(r)) = (sint16(x), sint16(y), sint16(JOINT_RADIUS * scale)) {
            circle_pair(&mut canvas, jx, jy, r, JOINT_COLOR);
        }
    }
    canvas.flip_vertical();
    canvas
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hanging_down_draws_below_the_pivot_and_the_line_above() {
        let c = frame(0.0, 0.0, 1.0, 1.0, SCREEN_DIM);
        assert_eq!((c.width, c.height), (500, 500));
        // Gymnasium's line is row 136; the links run from the pivot (250) down to 477.
        assert_eq!(c.pixel(10, 136), Some(TARGET_LINE_COLOR));
        assert_eq!(c.pixel(250, 400), Some(LINK_COLOR));
        assert_eq!(c.pixel(250, 100), Some(BACKGROUND));
        assert_eq!(c.pixel(250, 250), Some(JOINT_COLOR));
    }

    #[test]
    fn bad_numbers_draw_only_what_they_can() {
        let c = frame(f64::NAN, 0.0, 1.0, 1.0, 64);
        assert_eq!((c.width, c.height), (64, 64));
        let c = frame(0.0, 0.0, 1.0, 1.0, 0);
        assert_eq!(c.pixels.len(), 0);
    }
}
