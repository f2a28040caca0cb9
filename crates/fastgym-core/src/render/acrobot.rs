//! Acrobot-v1's picture: the two links hanging from the pivot, a joint at the top of each,
//! and the line the free end must swing above.
//!
//! The scene, its scale and its colours are Gymnasium 1.4's `AcrobotEnv.render`: the world
//! spans `±(l1 + l2 + 0.2)` across the square picture, y up (drawn y down, then flipped, as
//! Gymnasium does); each link is a bar 0.2 wide, each joint a disc of radius 0.1, and the
//! target line is one pixel thick at height 1 (in world units) above the pivot.

use super::canvas::{Canvas, Edges, FillRule, Point, Rgb};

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

    // The target line, one pixel row (Gymnasium's `pygame.draw.line`, which truncates).
    let row = (TARGET_LINE_HEIGHT * scale + offset).floor();
    let x0 = (-TARGET_LINE_HALF_LENGTH * scale + offset).floor();
    let x1 = (TARGET_LINE_HALF_LENGTH * scale + offset).floor();
    if row.is_finite() && x0.is_finite() && x1.is_finite() {
        canvas.fill_rect(x0 as i64, row as i64, (x1 - x0) as i64 + 1, 1, TARGET_LINE_COLOR);
    }

    // Each link starts at its joint and points along its angle from straight down.
    let elbow = (link_length_1 * theta1.sin() * scale, -link_length_1 * theta1.cos() * scale);
    let links = [
        ((0.0, 0.0), theta1 - std::f64::consts::FRAC_PI_2, link_length_1 * scale),
        (elbow, theta1 + theta2 - std::f64::consts::FRAC_PI_2, link_length_2 * scale),
    ];
    let half = LINK_HALF_WIDTH * scale;
    // Gymnasium's circles are centred on a whole pixel, `r` pixels out from its centre.
    let joint_radius = (JOINT_RADIUS * scale).trunc() + 0.5;
    for ((x, y), angle, length) in links {
        let (x, y) = (x + offset, y + offset);
        let (c, s) = (angle.cos(), angle.sin());
        let corner = |u: f64, v: f64| -> Point { (u * c - v * s + x, u * s + v * c + y) };
        let bar = [corner(0.0, -half), corner(0.0, half), corner(length, half), corner(length, -half)];
        canvas.fill_polygon(&bar, LINK_COLOR, FillRule::NonZero, Edges::Smooth);
        if x.is_finite() && y.is_finite() {
            canvas.fill_circle(x.trunc() + 0.5, y.trunc() + 0.5, joint_radius, JOINT_COLOR, Edges::Smooth);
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
