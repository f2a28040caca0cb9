//! CartPole's picture: the track, the cart, the pole and its axle, laid out as Gymnasium 1.4
//! lays them out (600 x 400 pixels, the track 100 pixels above the bottom, the world
//! `2 * x_threshold` metres wide).
//!
//! Gymnasium draws with pygame's `gfxdraw` on integer pixel coordinates (it truncates the
//! vertices), filling each shape and tracing its outline with a one-pixel anti-aliased
//! line, y pointing up, and flips the picture at the end. Here each shape is drawn from the
//! same truncated vertices, taken as pixel centres, grown by half a pixel (what the outline
//! adds) and filled with anti-aliased edges, on a canvas flipped the same way.

use super::canvas::{Canvas, Edges, FillRule, Point, Rgb};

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

/// The pixel-centre point of pygame's pixel `(x, y)` after it truncates the coordinates.
pub(crate) fn pixel_centre((x, y): Point) -> Point {
    ((x as i64) as f64 + 0.5, (y as i64) as f64 + 0.5)
}

/// A convex polygon grown outwards by `d` pixels (each edge moved out by `d`, the vertices
/// where the moved edges meet). Vertices may run either way round; a degenerate polygon
/// comes back unchanged.
pub(crate) fn grow_convex(points: &[Point], d: f64) -> Vec<Point> {
    let n = points.len();
    let area: f64 = (0..n)
        .map(|k| {
            let (a, b) = (points[k], points[(k + 1) % n]);
            a.0 * b.1 - b.0 * a.1
        })
        .sum();
    if n < 3 || area == 0.0 || !area.is_finite() {
        return points.to_vec();
    }
    let turn = area.signum();
    // The outward normal of the edge from point k to point k + 1.
    let normal = |k: usize| {
        let (a, b) = (points[k % n], points[(k + 1) % n]);
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let len = (dx * dx + dy * dy).sqrt();
        if len == 0.0 {
            (0.0, 0.0)
        } else {
            (turn * dy / len, -turn * dx / len)
        }
    };
    (0..n)
        .map(|k| {
            let (n1, n2) = (normal(k + n - 1), normal(k));
            let (sx, sy) = (n1.0 + n2.0, n1.1 + n2.1);
            let dot = 1.0 + n1.0 * n2.0 + n1.1 * n2.1;
            let p = points[k];
            if dot < 1e-9 {
                (p.0 + n2.0 * d, p.1 + n2.1 * d)
            } else {
                (p.0 + sx * d / dot, p.1 + sy * d / dot)
            }
        })
        .collect()
}

/// A polygon as `gfxdraw.filled_polygon` and `gfxdraw.aapolygon` draw it together.
pub(crate) fn gfx_polygon(canvas: &mut Canvas, points: &[Point], color: Rgb) {
    let centres: Vec<Point> = points.iter().map(|&p| pixel_centre(p)).collect();
    canvas.fill_polygon(&grow_convex(&centres, 0.5), color, FillRule::NonZero, Edges::Smooth);
}

/// A disc as `gfxdraw.filled_circle` and `gfxdraw.aacircle` draw it together about pixel
/// `(x, y)` with radius `r` (integers, as pygame takes them).
pub(crate) fn gfx_circle(canvas: &mut Canvas, x: i64, y: i64, r: i64, color: Rgb) {
    canvas.fill_circle(x as f64 + 0.5, y as f64 + 0.5, r as f64 + 0.5, color, Edges::Smooth);
}

/// `pygame.math.Vector2(p).rotate_rad(angle)`: anticlockwise with y up.
pub(crate) fn rotate((x, y): Point, angle: f64) -> Point {
    let (s, c) = angle.sin_cos();
    (x * c - y * s, x * s + y * c)
}

/// CartPole's `rgb_array` frame for cart position `x` and pole angle `theta` (radians,
/// positive leaning right), with Gymnasium's `x_threshold` (half the width of the world
/// shown) and `length` (half the pole's length). Positions off the picture and NaN draw
/// what falls inside it, without panicking.
pub fn cartpole_frame(x: f64, theta: f64, x_threshold: f64, length: f64) -> Canvas {
    let mut canvas = Canvas::filled(SCREEN_WIDTH, SCREEN_HEIGHT, BACKGROUND);
    let width = SCREEN_WIDTH as f64;
    let world_width = x_threshold * 2.0;
    let scale = width / world_width;
    let pole_len = scale * (2.0 * length);

    let cart_x = x * scale + width / 2.0;
    let (l, r, t, b) = (-CART_WIDTH / 2.0, CART_WIDTH / 2.0, CART_HEIGHT / 2.0, -CART_HEIGHT / 2.0);
    let cart: Vec<Point> =
        [(l, b), (l, t), (r, t), (r, b)].iter().map(|&(px, py)| (px + cart_x, py + CART_Y)).collect();
    gfx_polygon(&mut canvas, &cart, CART_COLOR);

    let (l, r, t, b) = (-POLE_WIDTH / 2.0, POLE_WIDTH / 2.0, pole_len - POLE_WIDTH / 2.0, -POLE_WIDTH / 2.0);
    let pole: Vec<Point> = [(l, b), (l, t), (r, t), (r, b)]
        .iter()
        .map(|&p| {
            let (px, py) = rotate(p, -theta);
            (px + cart_x, py + CART_Y + AXLE_OFFSET)
        })
        .collect();
    gfx_polygon(&mut canvas, &pole, POLE_COLOR);

    let axle_r = (POLE_WIDTH / 2.0) as i64;
    gfx_circle(&mut canvas, cart_x as i64, (CART_Y + AXLE_OFFSET) as i64, axle_r, AXLE_COLOR);

    canvas.fill_rect(0, CART_Y as i64, SCREEN_WIDTH as i64, 1, CART_COLOR);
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

    #[test]
    fn growing_a_square_by_half_a_pixel() {
        let g = grow_convex(&[(0.0, 0.0), (0.0, 2.0), (2.0, 2.0), (2.0, 0.0)], 0.5);
        assert_eq!(g, vec![(-0.5, -0.5), (-0.5, 2.5), (2.5, 2.5), (2.5, -0.5)]);
        let g = grow_convex(&[(0.0, 0.0), (2.0, 0.0), (2.0, 2.0), (0.0, 2.0)], 0.5);
        assert_eq!(g, vec![(-0.5, -0.5), (2.5, -0.5), (2.5, 2.5), (-0.5, 2.5)]);
    }
}
