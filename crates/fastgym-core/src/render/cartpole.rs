//! CartPole's picture: the track, the cart, the pole and its axle, drawn as Gymnasium 1.4's
//! `CartPoleEnv.render` draws them (600 x 400 pixels, the track 100 pixels above the
//! bottom, the world `2 * x_threshold` metres wide), pixel for pixel.
//!
//! Gymnasium computes each shape's corners in doubles (the pole's turned by
//! `pygame.math.Vector2.rotate_rad`), hands them to `pygame.gfxdraw` (which truncates them
//! to integers), outlines each shape with `aapolygon` and fills it with `filled_polygon`,
//! draws the axle with `aacircle` and `filled_circle` and the track with `hline`, y
//! pointing up, and flips the picture at the end. [`super::gfx`] draws each of those
//! primitives exactly as pygame does, from the same numbers computed in the same order.

use super::canvas::{Canvas, Rgb};
use super::gfx::{circle_pair, hline, polygon_pair, sint16, turned_rect};

/// Size of the picture, in pixels.
pub const SCREEN_WIDTH: usize = 600;
pub const SCREEN_HEIGHT: usize = 400;
/// Colours: the background, the cart (and the track), the pole and the axle.
pub const BACKGROUND: Rgb = Rgb::WHITE;
pub const CART_COLOR: Rgb = Rgb::BLACK;
pub const POLE_COLOR: Rgb = Rgb(202, 152, 101);
pub const AXLE_COLOR: Rgb = Rgb(129, 132, 203);
/// The pole's width, in pixels (its length is the world's `2 * length` metres, scaled).
pub const POLE_WIDTH: f64 = 10.0;
/// The cart's size, in pixels.
pub const CART_WIDTH: f64 = 50.0;
pub const CART_HEIGHT: f64 = 30.0;
/// Height of the cart's centre (and of the track) above the bottom of the picture.
pub const CART_Y: f64 = 100.0;
/// How far above the cart's centre the pole's axle is.
pub const AXLE_OFFSET: f64 = CART_HEIGHT / 4.0;

/// CartPole's `rgb_array` frame for cart position `x` and pole angle `theta` (radians,
/// positive leaning right), with Gymnasium's `x_threshold` (half the width of the world
/// shown) and `length` (half the pole's length). Positions off the picture are clipped as
/// pygame clips them; a shape whose corners are not finite numbers is left out (Gymnasium
/// raises on it). Nothing here panics.
pub fn cartpole_frame(x: f64, theta: f64, x_threshold: f64, length: f64) -> Canvas {
    let mut canvas = Canvas::filled(SCREEN_WIDTH, SCREEN_HEIGHT, BACKGROUND);
    let width = SCREEN_WIDTH as f64;
    let world_width = x_threshold * 2.0;
    let scale = width / world_width;
    let pole_len = scale * (2.0 * length);

    let cart_x = x * scale + width / 2.0;
    let (l, r, t, b) = (-CART_WIDTH / 2.0, CART_WIDTH / 2.0, CART_HEIGHT / 2.0, -CART_HEIGHT / 2.0);
    let cart = [(l, b), (l, t), (r, t), (r, b)].map(|(px, py)| (px + cart_x, py + CART_Y));
    polygon_pair(&mut canvas, &cart, CART_COLOR);

    let sides = (-POLE_WIDTH / 2.0, POLE_WIDTH / 2.0, pole_len - POLE_WIDTH / 2.0, -POLE_WIDTH / 2.0);
    let pole = turned_rect(sides, -theta, |(px, py)| (px + cart_x, py + CART_Y + AXLE_OFFSET));
    polygon_pair(&mut canvas, &pole, POLE_COLOR);

    if let Some(axle_x) = sint16(cart_x) {
        let axle_y = (CART_Y + AXLE_OFFSET) as i16;
        circle_pair(&mut canvas, axle_x, axle_y, (POLE_WIDTH / 2.0) as i16, AXLE_COLOR);
    }

    hline(&mut canvas, 0, SCREEN_WIDTH as i16, CART_Y as i16, CART_COLOR);
    canvas.flip_vertical();
    canvas
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dark_rows(c: &Canvas, col: usize) -> Vec<usize> {
        (0..c.height).filter(|&y| c.pixel(col, y) == Some(Rgb::BLACK)).collect()
    }

    #[test]
    fn the_centred_cart_sits_on_the_track() {
        let c = cartpole_frame(0.0, 0.0, 2.4, 0.5);
        assert_eq!((c.width, c.height), (SCREEN_WIDTH, SCREEN_HEIGHT));
        // The track is row 100 from the bottom; the cart spans rows 85..=115 from the bottom.
        let track = SCREEN_HEIGHT - 1 - 100;
        assert_eq!(c.pixel(10, track), Some(Rgb::BLACK));
        let rows = dark_rows(&c, 280);
        assert_eq!(rows, ((SCREEN_HEIGHT - 1 - 115)..=(SCREEN_HEIGHT - 1 - 85)).collect::<Vec<_>>());
        // The upright pole rises above the cart.
        assert_eq!(c.pixel(300, 200), Some(POLE_COLOR));
    }

    #[test]
    fn the_pole_leans_the_way_theta_says() {
        let c = cartpole_frame(0.0, 0.2, 2.4, 0.5);
        let row = 200;
        let pole: Vec<usize> = (0..c.width).filter(|&x| c.pixel(x, row) == Some(POLE_COLOR)).collect();
        assert!(pole.iter().all(|&x| x > 300), "positive theta leans right");
    }

    #[test]
    fn wild_states_do_not_panic() {
        for v in [f64::NAN, f64::INFINITY, -1e300, 1e9] {
            let c = cartpole_frame(v, v, 2.4, 0.5);
            assert_eq!(c.pixels.len(), SCREEN_WIDTH * SCREEN_HEIGHT * 3);
        }
        cartpole_frame(0.0, 0.0, 0.0, 0.5);
    }
}
