//! The picture of both mountain cars (MountainCar-v0 and MountainCarContinuous-v0): the
//! valley's curve, the car tilted along it with its two wheels, and the flag, laid out as
//! Gymnasium 1.4 lays them out (600 x 400 pixels, the track from `MIN_POSITION` to
//! `MAX_POSITION` across the width, y pointing up and the picture flipped at the end).
//!
//! Gymnasium draws the curve with `pygame.draw.aalines` through 100 points and the shapes
//! with `gfxdraw`; see [`super::cartpole`] for how those are drawn here.

use super::canvas::{Canvas, Edges, FillRule, Point, Rgb};
use super::cartpole::{gfx_circle, gfx_polygon, rotate};
use crate::envs::mountain_car::{height, HILL_FREQUENCY, MAX_POSITION, MIN_POSITION};

/// Size of the picture, in pixels.
pub const SCREEN_WIDTH: usize = 600;
pub const SCREEN_HEIGHT: usize = 400;
pub const BACKGROUND: Rgb = Rgb::WHITE;
/// Colours of the curve and the car, of the wheels, and of the flag.
pub const CAR_COLOR: Rgb = Rgb::BLACK;
pub const WHEEL_COLOR: Rgb = Rgb(128, 128, 128);
pub const FLAG_COLOR: Rgb = Rgb(204, 204, 0);
/// How many points the curve is drawn through (`np.linspace(min, max, 100)`).
pub const CURVE_POINTS: usize = 100;
/// Width of the curve's line, in pixels.
pub const CURVE_WIDTH: f64 = 1.0;
/// The car's size, in pixels, and how far above the curve its bottom rides.
pub const CAR_WIDTH: f64 = 40.0;
pub const CAR_HEIGHT: f64 = 20.0;
pub const CLEARANCE: f64 = 10.0;
/// The wheels' radius (`int(carheight / 2.5)`) and their distance from the car's centre.
pub const WHEEL_RADIUS: i64 = (CAR_HEIGHT / 2.5) as i64;
pub const WHEEL_OFFSET: f64 = CAR_WIDTH / 4.0;
/// The flagpole's height, and the flag's length and height, in pixels.
pub const FLAGPOLE_HEIGHT: i64 = 50;
pub const FLAG_LENGTH: i64 = 25;
pub const FLAG_HEIGHT: i64 = 10;

/// `np.linspace(start, stop, n)`, computed as NumPy computes it (`start + i * step`, the
/// last point set to `stop`).
fn linspace(start: f64, stop: f64, n: usize) -> Vec<f64> {
    let div = (n - 1) as f64;
    let step = (stop - start) / div;
    let mut out: Vec<f64> = (0..n).map(|i| i as f64 * step + start).collect();
    if let Some(last) = out.last_mut() {
        *last = stop;
    }
    out
}

/// The outline of the curve through `points` as pygame's anti-aliased lines ink it.
/// Wu's algorithm spreads one pixel's worth of ink over each step along the line's major
/// axis, so a line at angle `a` to that axis is `cos(a)` pixels thick, not one: the ribbon
/// is [`CURVE_WIDTH`] times that wide about each point, with flat ends.
fn wu_ribbon(points: &[Point]) -> Vec<Point> {
    let n = points.len();
    if n < 2 {
        return Vec::new();
    }
    let mut left = Vec::with_capacity(n);
    let mut right = Vec::with_capacity(n);
    for i in 0..n {
        let (a, b) = (points[i.saturating_sub(1)], points[(i + 1).min(n - 1)]);
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let len = (dx * dx + dy * dy).sqrt();
        if !(len > 0.0 && len.is_finite()) {
            continue;
        }
        let (tx, ty) = (dx / len, dy / len);
        let half = CURVE_WIDTH * tx.abs().max(ty.abs()) / 2.0;
        let p = points[i];
        left.push((p.0 - ty * half, p.1 + tx * half));
        right.push((p.0 + ty * half, p.1 - tx * half));
    }
    left.extend(right.into_iter().rev());
    left
}

/// The `rgb_array` frame of a mountain car at `position` with the flag at `goal_position`
/// (0.5 for MountainCar-v0, 0.45 for MountainCarContinuous-v0). Positions off the picture
/// and NaN draw what falls inside it, without panicking.
pub fn mountain_car_frame(position: f64, goal_position: f64) -> Canvas {
    let mut canvas = Canvas::filled(SCREEN_WIDTH, SCREEN_HEIGHT, BACKGROUND);
    let world_width = MAX_POSITION - MIN_POSITION;
    let scale = SCREEN_WIDTH as f64 / world_width;

    // pygame's anti-aliased lines run through pixel centres.
    let curve: Vec<Point> = linspace(MIN_POSITION, MAX_POSITION, CURVE_POINTS)
        .into_iter()
        .map(|x| ((x - MIN_POSITION) * scale + 0.5, height(x) * scale + 0.5))
        .collect();
    canvas.fill_polygon(&wu_ribbon(&curve), CAR_COLOR, FillRule::NonZero, Edges::Smooth);

    let tilt = (HILL_FREQUENCY * position).cos();
    let base = ((position - MIN_POSITION) * scale, CLEARANCE + height(position) * scale);
    let (l, r, t, b) = (-CAR_WIDTH / 2.0, CAR_WIDTH / 2.0, CAR_HEIGHT, 0.0);
    let car: Vec<Point> = [(l, b), (l, t), (r, t), (r, b)]
        .iter()
        .map(|&p| {
            let (x, y) = rotate(p, tilt);
            (x + base.0, y + base.1)
        })
        .collect();
    gfx_polygon(&mut canvas, &car, CAR_COLOR);

    for offset in [WHEEL_OFFSET, -WHEEL_OFFSET] {
        let (x, y) = rotate((offset, 0.0), tilt);
        gfx_circle(&mut canvas, (x + base.0) as i64, (y + base.1) as i64, WHEEL_RADIUS, WHEEL_COLOR);
    }

    let flag_x = ((goal_position - MIN_POSITION) * scale) as i64;
    let flag_y1 = (height(goal_position) * scale) as i64;
    let flag_y2 = flag_y1.saturating_add(FLAGPOLE_HEIGHT);
    canvas.fill_rect(flag_x, flag_y1, 1, FLAGPOLE_HEIGHT + 1, CAR_COLOR);
    let flag = [
        (flag_x as f64, flag_y2 as f64),
        (flag_x as f64, flag_y2.saturating_sub(FLAG_HEIGHT) as f64),
        (flag_x.saturating_add(FLAG_LENGTH) as f64, flag_y2.saturating_sub(FLAG_HEIGHT / 2) as f64),
    ];
    gfx_polygon(&mut canvas, &flag, FLAG_COLOR);

    canvas.flip_vertical();
    canvas
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linspace_ends_where_it_should() {
        let xs = linspace(MIN_POSITION, MAX_POSITION, CURVE_POINTS);
        assert_eq!(xs.len(), 100);
        assert_eq!((xs[0], xs[99]), (MIN_POSITION, MAX_POSITION));
    }

    #[test]
    fn the_flag_and_the_car_are_where_they_should_be() {
        let c = mountain_car_frame(-0.5, 0.5);
        assert_eq!((c.width, c.height), (SCREEN_WIDTH, SCREEN_HEIGHT));
        let yellow = c.iter_pixels().filter(|&p| p == FLAG_COLOR).count();
        assert!(yellow > 100);
        // The flag is on the right, the car (at -0.5) left of the middle.
        let flag_x = ((0.5 - MIN_POSITION) / (MAX_POSITION - MIN_POSITION) * 600.0) as usize;
        assert!((0..c.height).any(|y| c.pixel(flag_x + 5, y) == Some(FLAG_COLOR)));
        let car_x = ((-0.5 - MIN_POSITION) / (MAX_POSITION - MIN_POSITION) * 600.0) as usize;
        let dark = (0..c.height).filter(|&y| c.pixel(car_x, y) == Some(Rgb::BLACK)).count();
        assert!(dark >= 15, "the car's body is drawn at its position ({dark} dark pixels)");
        assert!((0..c.height).any(|y| c.pixel(car_x + 8, y) == Some(WHEEL_COLOR)));
    }

    #[test]
    fn wild_positions_do_not_panic() {
        for v in [f64::NAN, f64::INFINITY, -1e300, 1e9] {
            let c = mountain_car_frame(v, v);
            assert_eq!(c.pixels.len(), SCREEN_WIDTH * SCREEN_HEIGHT * 3);
        }
    }
}
