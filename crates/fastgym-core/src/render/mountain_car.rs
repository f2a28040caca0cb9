//! The picture of both mountain cars (MountainCar-v0 and MountainCarContinuous-v0): the
//! valley's curve, the car tilted along it with its two wheels, and the flag, pixel for
//! pixel as Gymnasium 1.4's `render` draws them (600 x 400 pixels, the track from
//! `MIN_POSITION` to `MAX_POSITION` across the width, y pointing up and the picture
//! flipped at the end).
//!
//! Gymnasium draws the curve with `pygame.draw.aalines` through 100 points, the car with
//! `gfxdraw.aapolygon` + `filled_polygon` (its corners turned by
//! `pygame.math.Vector2.rotate_rad`), the wheels with `aacircle` + `filled_circle`, the
//! flagpole with `vline` and the flag as a polygon; [`super::gfx`] draws each primitive
//! as pygame does. MountainCarContinuous keeps its state in float32, and NumPy 2 then
//! computes the car's place in float32 too: [`mountain_car_frame_f32`] does the same.

use super::canvas::{Canvas, Rgb};
use super::gfx::{circle_pair, draw_aalines, polygon_pair, rotate_rad, sint16, turned_rect, vline};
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
/// The car's size, in pixels, and how far above the curve its bottom rides.
pub const CAR_WIDTH: f64 = 40.0;
pub const CAR_HEIGHT: f64 = 20.0;
pub const CLEARANCE: f64 = 10.0;
/// The wheels' radius (`int(carheight / 2.5)`) and their distance from the car's centre.
pub const WHEEL_RADIUS: i16 = (CAR_HEIGHT / 2.5) as i16;
pub const WHEEL_OFFSET: f64 = CAR_WIDTH / 4.0;
/// The flagpole's height, and the flag's length and height, in pixels.
pub const FLAGPOLE_HEIGHT: i64 = 50;
pub const FLAG_LENGTH: i64 = 25;
pub const FLAG_HEIGHT: i64 = 10;

/// `np.linspace(start, stop, n)`, computed as NumPy computes it (`i * step + start`, the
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

fn scale() -> f64 {
    SCREEN_WIDTH as f64 / (MAX_POSITION - MIN_POSITION)
}

/// The `rgb_array` frame of a mountain car at `position` (a float64, as MountainCar-v0
/// keeps it) with the flag at `goal_position` (0.5 for MountainCar-v0, 0.45 for
/// MountainCarContinuous-v0). Positions off the picture are clipped as pygame clips them;
/// a NaN position leaves the car out (Gymnasium raises on it).
pub fn mountain_car_frame(position: f64, goal_position: f64) -> Canvas {
    let scale = scale();
    let tilt = (HILL_FREQUENCY * position).cos();
    let x = (position - MIN_POSITION) * scale;
    let y = height(position) * scale;
    draw(tilt, goal_position, |(cx, cy)| (cx + x, cy + CLEARANCE + y))
}

/// [`mountain_car_frame`] for a float32 `position`, as MountainCarContinuous-v0 keeps it
/// after a step: Gymnasium's `math.cos(3 * pos)`, `(pos - min_position) * scale` and
/// `np.sin(3 * pos) * 0.45 + 0.55` then run in single precision (NumPy 2 keeps the type
/// of the float32 against Python's floats), and so does adding them to the corners.
pub fn mountain_car_frame_f32(position: f32, goal_position: f64) -> Canvas {
    let scale = scale() as f32;
    let three_pos = HILL_FREQUENCY as f32 * position;
    let tilt = (three_pos as f64).cos();
    let x = (position - MIN_POSITION as f32) * scale;
    // NumPy's float32 sine, taken here as the float64 sine rounded to float32.
    let h = ((three_pos as f64).sin() as f32) * 0.45f32 + 0.55f32;
    let y = h * scale;
    draw(tilt, goal_position, |(cx, cy)| ((cx as f32 + x) as f64, ((cy + CLEARANCE) as f32 + y) as f64))
}

fn draw(tilt: f64, goal_position: f64, place: impl Fn((f64, f64)) -> (f64, f64)) -> Canvas {
    let mut canvas = Canvas::filled(SCREEN_WIDTH, SCREEN_HEIGHT, BACKGROUND);
    let scale = scale();

    // pygame reads each point of the curve as two floats (single precision).
    let curve: Vec<(f32, f32)> = linspace(MIN_POSITION, MAX_POSITION, CURVE_POINTS)
        .into_iter()
        .map(|x| (((x - MIN_POSITION) * scale) as f32, (height(x) * scale) as f32))
        .collect();
    draw_aalines(&mut canvas, &curve, CAR_COLOR);

    let car = turned_rect((-CAR_WIDTH / 2.0, CAR_WIDTH / 2.0, CAR_HEIGHT, 0.0), tilt, &place);
    polygon_pair(&mut canvas, &car, CAR_COLOR);

    for offset in [WHEEL_OFFSET, -WHEEL_OFFSET] {
        let (x, y) = place(rotate_rad((offset, 0.0), tilt));
        if let (Some(x), Some(y)) = (sint16(x), sint16(y)) {
            circle_pair(&mut canvas, x, y, WHEEL_RADIUS, WHEEL_COLOR);
        }
    }

    let flag_x = sint16((goal_position - MIN_POSITION) * scale);
    let flag_y1 = sint16(height(goal_position) * scale);
    if let (Some(fx), Some(fy1)) = (flag_x, flag_y1) {
        let (fx, fy1) = (fx as i64, fy1 as i64);
        let fy2 = fy1 + FLAGPOLE_HEIGHT;
        vline(&mut canvas, fx as i16, fy1 as i16, fy2 as i16, CAR_COLOR);
        let flag = [
            (fx as f64, fy2 as f64),
            (fx as f64, (fy2 - FLAG_HEIGHT) as f64),
            ((fx + FLAG_LENGTH) as f64, (fy2 - FLAG_HEIGHT / 2) as f64),
        ];
        polygon_pair(&mut canvas, &flag, FLAG_COLOR);
    }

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
