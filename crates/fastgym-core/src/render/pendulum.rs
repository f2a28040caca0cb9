//! Pendulum-v1's picture: the rod from the axle, a round end at each side of it, the axle,
//! and, once a torque has been applied, Gymnasium's own arrow picture showing it, pixel
//! for pixel as Gymnasium 1.4's `PendulumEnv.render` draws them.
//!
//! The world spans `±2.2` across the square picture, y up (drawn y down and flipped, as
//! Gymnasium does); the rod is 1 long and 0.2 wide, turned by
//! `pygame.math.Vector2.rotate_rad`, outlined with `gfxdraw.aapolygon` and filled with
//! `gfxdraw.filled_polygon`; the round ends and the axle are `aacircle` + `filled_circle`.
//! The arrow is `assets/clockwise.png` from the installed gymnasium package, passed
//! through `pygame.transform.smoothscale` to a square of side `int(scale * |u| / 2)`,
//! flipped (also left to right for a positive torque) and blitted centred on the axle;
//! [`super::sprite`] reproduces each step.

use super::canvas::{Canvas, Rgb};
use super::gfx::{circle_pair, polygon_pair, rotate_rad, sint16, turned_rect};
use super::sprite::{asset, blit, missing_picture_frame, SpriteError};
use std::f64::consts::PI;

/// Side of the square picture, in pixels (`PendulumEnv.screen_dim`).
pub const SCREEN_DIM: usize = 500;
/// Largest side accepted, so that a mistaken size cannot allocate gigabytes.
pub const MAX_SCREEN_DIM: usize = 8192;
/// Half the width of the world shown, in world units.
pub const BOUND: f64 = 2.2;
pub const BACKGROUND: Rgb = Rgb(255, 255, 255);
pub const ROD_COLOR: Rgb = Rgb(204, 77, 77);
pub const AXLE_COLOR: Rgb = Rgb(0, 0, 0);
/// Rod length and width, and the axle's radius, in world units.
pub const ROD_LENGTH: f64 = 1.0;
pub const ROD_WIDTH: f64 = 0.2;
pub const AXLE_RADIUS: f64 = 0.05;
/// Gymnasium's arrow picture, inside the gymnasium package.
pub const ARROW_PICTURE: &str = "envs/classic_control/assets/clockwise.png";
/// The arrow is never drawn wider than this many screens (a wild torque cannot make a
/// picture of gigabytes; Gymnasium would try).
const MAX_ARROW_SCREENS: f64 = 4.0;

/// The picture of the pendulum at angle `theta` (0 upright, counter-clockwise positive),
/// with the arrow for the last (clipped) torque `last_u` if there is one, as a
/// `screen_dim` x `screen_dim` frame (sizes above [`MAX_SCREEN_DIM`] are drawn at that
/// size). If Gymnasium's arrow picture cannot be read the frame is plain magenta; see
/// [`try_frame`] for the error.
pub fn frame(theta: f64, last_u: Option<f64>, screen_dim: usize) -> Canvas {
    let dim = screen_dim.min(MAX_SCREEN_DIM);
    try_frame(theta, last_u, dim).unwrap_or_else(|_| missing_picture_frame(dim, dim))
}

/// [`frame`], or why Gymnasium's arrow picture could not be had (asked for only when a
/// torque is shown).
pub fn try_frame(theta: f64, last_u: Option<f64>, screen_dim: usize) -> Result<Canvas, SpriteError> {
    let dim = screen_dim.min(MAX_SCREEN_DIM);
    let mut canvas = Canvas::filled(dim, dim, BACKGROUND);
    let scale = dim as f64 / (BOUND * 2.0);
    let offset = (dim / 2) as f64;
    let rod_length = ROD_LENGTH * scale;
    let rod_width = ROD_WIDTH * scale;
    let angle = theta + PI / 2.0;

    let sides = (0.0, rod_length, rod_width / 2.0, -rod_width / 2.0);
    let rod = turned_rect(sides, angle, |(x, y)| (x + offset, y + offset));
    polygon_pair(&mut canvas, &rod, ROD_COLOR);
    let o = offset as i16;
    let end_radius = (rod_width / 2.0) as i16;
    circle_pair(&mut canvas, o, o, end_radius, ROD_COLOR);
    let (ex, ey) = rotate_rad((rod_length, 0.0), angle);
    if let (Some(ex), Some(ey)) = (sint16(ex + offset), sint16(ey + offset)) {
        circle_pair(&mut canvas, ex, ey, end_radius, ROD_COLOR);
    }

    if let Some(u) = last_u {
        let side = arrow_side(scale, u);
        if side > 0 {
            let side = side.min((MAX_ARROW_SCREENS * dim as f64) as usize);
            let arrow = asset(ARROW_PICTURE)?.smoothscaled(side, side).flipped(u > 0.0, true);
            let corner = offset as i64 - (side / 2) as i64;
            blit(&mut canvas, &arrow, corner, corner);
        }
    }

    circle_pair(&mut canvas, o, o, (AXLE_RADIUS * scale) as i16, AXLE_COLOR);
    canvas.flip_vertical();
    Ok(canvas)
}

/// The arrow's side, `int(float(scale * np.abs(last_u) / 2))` as Gymnasium computes it:
/// in single precision when the torque is a float32 (what Gymnasium's Box actions are,
/// NumPy 2 keeping the type through the product), in double precision otherwise.
fn arrow_side(scale: f64, u: f64) -> usize {
    let side =
        if (u as f32) as f64 == u { ((scale as f32) * (u as f32).abs() / 2.0) as f64 } else { scale * u.abs() / 2.0 };
    if side.is_finite() && side >= 1.0 {
        side.min(1e9) as usize
    } else {
        0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::sprite::use_installed_gymnasium;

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
        if !use_installed_gymnasium() {
            return;
        }
        let cw = frame(PI, Some(-2.0), SCREEN_DIM);
        let ccw = frame(PI, Some(2.0), SCREEN_DIM);
        let none = frame(PI, None, SCREEN_DIM);
        assert_ne!(cw.pixels, ccw.pixels);
        assert_ne!(cw.pixels, none.pixels);
        let mut mirrored = ccw.clone();
        for y in 0..mirrored.height {
            for x in 0..mirrored.width {
                let p = ccw.pixel(mirrored.width - 1 - x, y).unwrap();
                mirrored.pixels[(y * mirrored.width + x) * 3..][..3].copy_from_slice(&[p.0, p.1, p.2]);
            }
        }
        // Mirrored about the axle's column (250 of 500, so one pixel off the picture's middle).
        let differing = (0..500 * 500).filter(|&i| {
            let (x, y) = (i % 500, i / 500);
            x > 0 && cw.pixel(x, y) != mirrored.pixel(x - 1, y)
        });
        assert!(differing.count() < 500, "the two arrows mirror each other");
        // A zero torque, or one too small for a pixel, draws no arrow.
        assert_eq!(frame(PI, Some(0.0), SCREEN_DIM).pixels, none.pixels);
        assert_eq!(frame(PI, Some(0.01), SCREEN_DIM).pixels, none.pixels);
        assert_eq!(frame(PI, Some(f64::NAN), SCREEN_DIM).pixels, none.pixels);
    }

    #[test]
    fn the_arrow_side_is_gymnasiums() {
        let scale = 500.0 / 4.4;
        assert_eq!(arrow_side(scale, -2.0), 113);
        assert_eq!(arrow_side(scale, 0.5), 28);
        assert_eq!(arrow_side(scale, f64::INFINITY), 0);
        assert_eq!(arrow_side(scale, 1e-3), 0);
    }
}
