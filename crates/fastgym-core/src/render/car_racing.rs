//! CarRacing's picture, as Gymnasium 1.4's `_render` draws it on its 1000x800 surface: the
//! field, the grass patches and the road polygons (tiles and red-white borders) turned by
//! the hull's angle, zoomed (the first second zooms in) and moved so that the car sits at
//! the middle of the width and a quarter of the height, each drawn with `gfxdraw.aapolygon`
//! and `filled_polygon` unless all its corners are far off the surface; the car
//! (`car_dynamics.draw`: each wheel and its turning white stripe, then the hull, with
//! `pygame.draw.polygon`); the vertical flip; the indicators (speed, the wheels' spins, the
//! steering and the hull's turning, `pygame.draw.polygon`); the reward `f"{reward:04.0f}"` in
//! pygame's default font at size 42 (white on black, centred at `(60, 750)`); and
//! `smoothscale` to 96x96 (`state_pixels`, the observation) or 600x400 (`rgb_array`); the
//! `human` window shows the surface unscaled.
//!
//! The text is composed from `car_racing_glyphs.bin`, the glyphs `-` and `0`-`9` as
//! pygame 2.6's SDL_ttf renders them (written and checked against pygame by
//! `scripts/car_racing_glyphs.py`): each glyph's coverage at the pen position rounded down,
//! the pen moving by the hinted advance plus the pair's kerning in 1/64 pixel.
//!
//! The `rgb_array` and `human` frames (not `state_pixels`) also show the skid marks
//! (`car.particles`, which the car makes while a wheel slides), drawn before the car with
//! `pygame.draw.lines(..., width=2)`.

use super::gfx::{
    c_int_points, draw_lines_width, draw_polygon, draw_polygon_upside_down, filled_polygon_covers, polygon_pair_below,
    sint16_array, Turn,
};
use super::sprite::smoothscale_rgb;
use super::{Canvas, Rgb};
use crate::box2d::math::{v2, Transform};
use crate::envs::car_racing::{sign, State, PLAYFIELD, SCALE, SIZE, TRACK_DETAIL_STEP, TRACK_WIDTH, WHEEL_R, WHEEL_W};

pub const WINDOW_W: usize = 1000;
pub const WINDOW_H: usize = 800;
pub const STATE_W: usize = 96;
pub const STATE_H: usize = 96;
pub const VIDEO_W: usize = 600;
pub const VIDEO_H: usize = 400;
const ZOOM: f64 = 2.7;
const GRASS_DIM: f64 = PLAYFIELD / 20.0;
const HULL: Rgb = Rgb(204, 0, 0);
const WHEEL: Rgb = Rgb(0, 0, 0);
const WHEEL_WHITE: Rgb = Rgb(77, 77, 77);
const MUD: Rgb = Rgb(102, 102, 0);

fn max_shape_dim() -> f64 {
    GRASS_DIM.max(TRACK_WIDTH).max(TRACK_DETAIL_STEP) * 2f64.sqrt() * ZOOM * SCALE
}

/// pygame's reading of a float colour channel (`int()`, truncation).
fn channel(c: f64) -> u8 {
    c as u8
}

fn rgb(c: [f64; 3]) -> Rgb {
    Rgb(channel(c[0]), channel(c[1]), channel(c[2]))
}

/// The view: `zoom`, `translation` and `angle` of `_render` (its turn found once).
struct View {
    zoom: f64,
    trans: (f64, f64),
    turn: Turn,
}

impl View {
    fn of(s: &State) -> View {
        let hull = &s.world.bodies[usize::from(s.car.hull)];
        let angle = -f64::from(hull.sweep.a);
        let zoom = 0.1 * SCALE * (1.0 - s.t).max(0.0) + ZOOM * SCALE * s.t.min(1.0);
        let scroll_x = -f64::from(hull.xf.p.x) * zoom;
        let scroll_y = -f64::from(hull.xf.p.y) * zoom;
        let turn = Turn::new(angle);
        let t = turn.apply((scroll_x, scroll_y)); // `rotate_rad`
        View { zoom, trans: (WINDOW_W as f64 / 2.0 + t.0, WINDOW_H as f64 / 4.0 + t.1), turn }
    }

    /// A point turned (`rotate_rad`), zoomed and moved.
    fn at(&self, p: (f64, f64)) -> (f64, f64) {
        let c = self.turn.apply(p);
        (c.0 * self.zoom + self.trans.0, c.1 * self.zoom + self.trans.1)
    }

    fn place(&self, points: &[(f64, f64)]) -> Vec<(f64, f64)> {
        points.iter().map(|&p| self.at(p)).collect()
    }
}

/// The rows of the upside-down surface that the indicators' black band (`_render_indicators`'
/// first polygon, the flipped surface's rows `H - 5 H / 40 .. H`, the whole width) covers:
/// what the field, the grass and the road draw there (plain or blended) never shows, and
/// is not drawn.
const BAND_ROWS: usize = WINDOW_H * 5 / 40;

/// `_draw_colored_polygon`: turned, zoomed, moved, skipped when clipped and no corner is
/// within `MAX_SHAPE_DIM` of the surface; not drawn on the [`BAND_ROWS`].
/// (Every polygon it is given has four corners, kept in arrays: a frame draws some thousand.)
fn colored_polygon(c: &mut Canvas, poly: &[(f64, f64); 4], color: Rgb, view: &View, clip: bool) {
    let poly = poly.map(|p| view.at(p));
    let m = max_shape_dim();
    let near = |&(x, y): &(f64, f64)| (-m <= x && x <= WINDOW_W as f64 + m) && (-m <= y && y <= WINDOW_H as f64 + m);
    if !clip || poly.iter().any(near) {
        polygon_pair_below(c, &poly, color, BAND_ROWS);
    }
}

/// The field on the black surface: `_draw_colored_polygon` of the whole playfield,
/// unclipped. When its fill sets every pixel (whenever the view is not near the field's
/// edge), neither the black nor the field's outline can show, and the surface is filled
/// with its colour at once, whatever it held. The [`BAND_ROWS`] are left as they were
/// (the band covers them).
fn draw_field(c: &mut Canvas, s: &State, view: &View) {
    let b = PLAYFIELD;
    let field = [(b, b), (b, -b), (-b, -b), (-b, b)];
    let color = rgb(s.colors.bg);
    if sint16_array(&field.map(|p| view.at(p))).is_some_and(|p| filled_polygon_covers(c, &p)) {
        c.fill_below(BAND_ROWS, color);
        return;
    }
    c.fill_below(BAND_ROWS, Rgb::BLACK);
    colored_polygon(c, &field, color, view, false);
}

fn draw_road(c: &mut Canvas, s: &State, view: &View) {
    draw_field(c, s, view);
    let grass = rgb(s.colors.grass);
    for x in (-20..20).step_by(2) {
        for y in (-20..20).step_by(2) {
            let (x, y) = (f64::from(x), f64::from(y));
            let poly = [
                (GRASS_DIM * x + GRASS_DIM, GRASS_DIM * y + 0.0),
                (GRASS_DIM * x + 0.0, GRASS_DIM * y + 0.0),
                (GRASS_DIM * x + 0.0, GRASS_DIM * y + GRASS_DIM),
                (GRASS_DIM * x + GRASS_DIM, GRASS_DIM * y + GRASS_DIM),
            ];
            colored_polygon(c, &poly, grass, view, true);
        }
    }
    for p in s.road_polys() {
        colored_polygon(c, &p.points.map(|q| (q[0], q[1])), rgb(p.color), view, true);
    }
}

/// `pygame.draw.polygon` of float points (read as C ints).
fn filled(c: &mut Canvas, points: &[(f64, f64)], color: Rgb) {
    if let Some(p) = c_int_points(points) {
        draw_polygon(c, &p, color);
    }
}

/// [`filled`] on the surface turned the other way up (see [`draw_upside_down`]).
fn filled_upside_down(c: &mut Canvas, points: &[(f64, f64)], color: Rgb) {
    if let Some(p) = c_int_points(points) {
        draw_polygon_upside_down(c, &p, color);
    }
}

/// `trans * v` in pybox2d: the float32 product, read back as Python floats.
fn transformed(xf: &Transform, points: impl Iterator<Item = (f64, f64)>) -> Vec<(f64, f64)> {
    points
        .map(|(x, y)| {
            let p = xf.mul(v2(x as f32, y as f32));
            (f64::from(p.x), f64::from(p.y))
        })
        .collect()
}

/// `car.draw(..., draw_particles=True)`'s particles: each mark's points turned, zoomed and
/// moved, then `pygame.draw.lines` 2 pixels wide, black on the road and mud on the grass.
fn draw_particles(c: &mut Canvas, s: &State, view: &View) {
    for p in &s.car.particles {
        let points: Vec<(f64, f64)> = p.points.iter().map(|q| (f64::from(q[0]), f64::from(q[1]))).collect();
        if let Some(points) = c_int_points(&view.place(&points)) {
            draw_lines_width(c, &points, 2, if p.grass { MUD } else { WHEEL });
        }
    }
}

/// `car.draw(...)` without the particles: the wheels (each with its white stripe) then the
/// hull, each fixture newest first (pybox2d's `body.fixtures`).
fn draw_car(c: &mut Canvas, s: &State, view: &View) {
    let w = &s.world;
    let mut objects: Vec<(u8, Vec<u16>, Option<f64>)> = Vec::with_capacity(5);
    for k in 0..4 {
        objects.push((s.car.wheels[k], vec![s.car.fixtures[4 + k]], Some(s.car.wheel[k].phase)));
    }
    objects.push((s.car.hull, s.car.fixtures[..4].iter().rev().copied().collect(), None));
    for (body, fixtures, phase) in objects {
        let xf = w.bodies[usize::from(body)].xf;
        for f in fixtures {
            let shape = &w.fixtures[usize::from(f)].def.shape;
            let crate::box2d::collision::Shape::Polygon(poly) = shape else { continue };
            let vertices = poly.vertices[..poly.count].iter().map(|v| (f64::from(v.x), f64::from(v.y)));
            let path = view.place(&transformed(&xf, vertices));
            filled(c, &path, if phase.is_some() { WHEEL } else { HULL });
            let Some(phase) = phase else { continue };
            let (a1, a2) = (phase, phase + 1.2);
            let (s1, s2) = (a1.sin(), a2.sin());
            let (mut c1, mut c2) = (a1.cos(), a2.cos());
            if s1 > 0.0 && s2 > 0.0 {
                continue;
            }
            if s1 > 0.0 {
                c1 = sign(c1);
            }
            if s2 > 0.0 {
                c2 = sign(c2);
            }
            let white = [
                (-WHEEL_W * SIZE, WHEEL_R * c1 * SIZE),
                (WHEEL_W * SIZE, WHEEL_R * c1 * SIZE),
                (WHEEL_W * SIZE, WHEEL_R * c2 * SIZE),
                (-WHEEL_W * SIZE, WHEEL_R * c2 * SIZE),
            ];
            let path = view.place(&transformed(&xf, white.into_iter()));
            filled(c, &path, WHEEL_WHITE);
        }
    }
}

/// `_render_indicators(W, H)` on the flipped surface, drawn the other way up onto the
/// upside-down one (see [`draw_upside_down`]).
fn draw_indicators(c: &mut Canvas, s: &State) {
    let (w, h) = (WINDOW_W as f64, WINDOW_H as f64);
    let sx = w / 40.0;
    let hh = h / 40.0;
    filled_upside_down(c, &[(w, h), (w, h - 5.0 * hh), (0.0, h - 5.0 * hh), (0.0, h)], Rgb(0, 0, 0));
    let vertical = |place: f64, val: f64| {
        [
            (place * sx, h - (hh + hh * val)),
            ((place + 1.0) * sx, h - (hh + hh * val)),
            ((place + 1.0) * sx, h - hh),
            ((place + 0.0) * sx, h - hh),
        ]
    };
    let horizontal = |place: f64, val: f64| {
        [
            ((place + 0.0) * sx, h - 4.0 * hh),
            ((place + val) * sx, h - 4.0 * hh),
            ((place + val) * sx, h - 2.0 * hh),
            ((place + 0.0) * sx, h - 2.0 * hh),
        ]
    };
    let world = &s.world;
    let hull = &world.bodies[usize::from(s.car.hull)];
    let (vx, vy) = (f64::from(hull.linear_velocity.x), f64::from(hull.linear_velocity.y));
    let true_speed = (vx * vx + vy * vy).sqrt();
    let mut if_min = |value: f64, points: [(f64, f64); 4], color: Rgb| {
        if value.abs() > 1e-4 {
            filled_upside_down(c, &points, color);
        }
    };
    if_min(true_speed, vertical(5.0, 0.02 * true_speed), Rgb(255, 255, 255));
    let omega = |k: usize| s.car.wheel[k].omega;
    if_min(omega(0), vertical(7.0, 0.01 * omega(0)), Rgb(0, 0, 255));
    if_min(omega(1), vertical(8.0, 0.01 * omega(1)), Rgb(0, 0, 255));
    if_min(omega(2), vertical(9.0, 0.01 * omega(2)), Rgb(51, 0, 255));
    if_min(omega(3), vertical(10.0, 0.01 * omega(3)), Rgb(51, 0, 255));
    let joint = f64::from(s.car.joint_angle(world, 0));
    if_min(joint, horizontal(20.0, -10.0 * joint), Rgb(0, 255, 0));
    let spin = f64::from(hull.angular_velocity);
    if_min(spin, horizontal(30.0, -0.8 * spin), Rgb(255, 0, 0));
}

// ---------------------------------------------------------------------------------------
// The reward's text.

const GLYPHS: &[u8] = include_bytes!("car_racing_glyphs.bin");

/// The glyph table read from [`GLYPHS`].
struct Font {
    chars: Vec<u8>,
    height: usize,
    widths: Vec<usize>,
    advances: Vec<i64>,
    kerning: Vec<i64>,
    bitmaps: Vec<Vec<u8>>,
}

fn font() -> &'static Font {
    static FONT: std::sync::OnceLock<Font> = std::sync::OnceLock::new();
    FONT.get_or_init(|| {
        let b = GLYPHS;
        let (n, height) = (usize::from(b[0]), usize::from(b[1]));
        let chars = b[2..2 + n].to_vec();
        let mut at = 2 + n;
        let (mut widths, mut advances) = (Vec::new(), Vec::new());
        for _ in 0..n {
            widths.push(usize::from(b[at]));
            advances.push(i64::from(u16::from_le_bytes([b[at + 1], b[at + 2]])));
            at += 3;
        }
        let mut kerning = Vec::new();
        for _ in 0..n * n {
            kerning.push(i64::from(i16::from_le_bytes([b[at], b[at + 1]])));
            at += 2;
        }
        let mut bitmaps = Vec::new();
        for &w in &widths {
            bitmaps.push(b[at..at + w * height].to_vec());
            at += w * height;
        }
        Font { chars, height, widths, advances, kerning, bitmaps }
    })
}

/// `f"{reward:04.0f}"`: rounded half to even, the sign (also of a negative value that
/// rounds to zero), zeros up to four characters.
pub fn reward_text(reward: f64) -> String {
    let digits = format!("{:.0}", reward.abs());
    let sign = if reward.is_sign_negative() && !reward.is_nan() { "-" } else { "" };
    let width = 4 - sign.len();
    format!("{sign}{digits:0>width$}")
}

/// SDL_ttf's shaded rendering of `text` (its characters among `-0123456789`): the grey
/// levels, `height` rows of `width`. `None` for a character the table does not hold.
pub fn text_coverage(text: &str) -> Option<(usize, usize, Vec<u8>)> {
    let f = font();
    let idx: Vec<usize> = text.bytes().map(|c| f.chars.iter().position(|&k| k == c)).collect::<Option<_>>()?;
    let last = *idx.last()?;
    let mut xs = Vec::with_capacity(idx.len());
    let mut pen = 0i64;
    for (i, &g) in idx.iter().enumerate() {
        xs.push((pen >> 6) as usize);
        pen += f.advances[g] + idx.get(i + 1).map_or(0, |&n| f.kerning[g * f.chars.len() + n]);
    }
    let width = xs[idx.len() - 1] + f.widths[last];
    let mut out = vec![0u8; width * f.height];
    for (&x, &g) in xs.iter().zip(&idx) {
        let w = f.widths[g];
        for row in 0..f.height {
            for col in 0..w {
                let o = &mut out[row * width + x + col];
                *o = o.saturating_add(f.bitmaps[g][row * w + col]);
            }
        }
    }
    Some((width, f.height, out))
}

/// The text blitted with its rectangle's centre at `(60, 750)` of the flipped surface,
/// drawn the other way up onto the upside-down one (see [`draw_upside_down`]).
fn draw_reward(c: &mut Canvas, reward: f64) {
    let Some((w, h, grey)) = text_coverage(&reward_text(reward)) else { return };
    let x0 = 60 - (w / 2) as i64;
    let y0 = 750 - (h / 2) as i64;
    for row in 0..h {
        for col in 0..w {
            let v = grey[row * w + col];
            c.set_pixel(x0 + col as i64, WINDOW_H as i64 - 1 - (y0 + row as i64), Rgb(v, v, v));
        }
    }
}

// ---------------------------------------------------------------------------------------

/// The 1000x800 surface before scaling, showing `reward` in its text, and the skid marks
/// with `particles` (every mode but `state_pixels`).
pub fn surface(s: &State, reward: f64, particles: bool) -> Canvas {
    let mut c = Canvas::new(WINDOW_W, WINDOW_H);
    draw_upside_down(&mut c, s, reward, particles);
    c.flip_vertical();
    c
}

/// [`surface`] upside down on `c` (a 1000x800 canvas, whatever it held): the road, the skid
/// marks (with `particles`) and the car as `_render` draws them before its flip, then what
/// it draws after the flip (the indicators and the text) drawn the other way up, so that no
/// flip is needed before the picture is read bottom row first.
fn draw_upside_down(c: &mut Canvas, s: &State, reward: f64, particles: bool) {
    let view = View::of(s);
    draw_road(c, s, &view);
    if particles {
        draw_particles(c, s, &view);
    }
    draw_car(c, s, &view);
    draw_indicators(c, s);
    draw_reward(c, reward);
}

/// `_create_image_array(surface, (width, height))`: `smoothscale`, rows of RGB.
pub fn scaled(c: &Canvas, width: usize, height: usize) -> Canvas {
    let mut out = Canvas::new(width, height);
    smoothscale_rgb(c, false, width, height, &mut out.pixels);
    out
}

/// The surface `reward` shows (with the skid marks if `particles`), scaled to `width` x
/// `height` into `out`, drawn on this thread's own 1000x800 canvas (kept from frame to
/// frame rather than allocated anew).
fn scaled_into(s: &State, reward: f64, particles: bool, width: usize, height: usize, out: &mut [u8]) {
    thread_local! {
        static SURFACE: std::cell::RefCell<Canvas> = std::cell::RefCell::new(Canvas::new(WINDOW_W, WINDOW_H));
    }
    SURFACE.with(|c| {
        let c = &mut *c.borrow_mut();
        draw_upside_down(c, s, reward, particles);
        smoothscale_rgb(c, true, width, height, out);
    });
}

fn scaled_frame(s: &State, reward: f64, particles: bool, width: usize, height: usize) -> Canvas {
    let mut out = Canvas::new(width, height);
    scaled_into(s, reward, particles, width, height, &mut out.pixels);
    out
}

/// The observation (`state_pixels`): the reward shown is the one the step's render saw.
pub fn state_pixels(s: &State) -> Canvas {
    scaled_frame(s, s.shown_reward, false, STATE_W, STATE_H)
}

/// [`state_pixels`] written into `out` (96 rows of 96 RGB pixels).
pub fn write_state_pixels(s: &State, out: &mut [u8]) {
    scaled_into(s, s.shown_reward, false, STATE_W, STATE_H, out);
}

/// A `state_pixels` frame drawn by `render()` after the step (its reward).
pub fn state_pixels_now(s: &State) -> Canvas {
    scaled_frame(s, s.reward, false, STATE_W, STATE_H)
}

/// An `rgb_array` frame (600x400), drawn after the step (its reward), skid marks included.
pub fn rgb_array(s: &State) -> Canvas {
    scaled_frame(s, s.reward, true, VIDEO_W, VIDEO_H)
}

/// The `human` window's picture: the 1000x800 surface itself (Gymnasium blits it unscaled).
pub fn human(s: &State) -> Canvas {
    surface(s, s.reward, true)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reward_text_is_pythons_04_0f() {
        let cases = [
            (0.0, "0000"),
            (-0.0, "-000"),
            (-0.04, "-000"),
            (0.5, "0000"),
            (1.5, "0002"),
            (2.5, "0002"),
            (-12.6, "-013"),
            (999.5, "1000"),
            (12345.4, "12345"),
            (-1234.0, "-1234"),
        ];
        for (x, want) in cases {
            assert_eq!(reward_text(x), want, "{x}");
        }
    }

    #[test]
    fn text_is_as_wide_as_its_glyphs_and_kerning_make_it() {
        // Widths pygame 2.6.1 gives (font.size): "0000" 99, "-000" 87, "1111" 81.
        for (t, w) in [("0000", 99), ("-000", 87), ("1111", 81), ("12345", 121)] {
            assert_eq!(text_coverage(t).map(|c| c.0), Some(w), "{t}");
        }
        assert_eq!(text_coverage("1.5"), None);
    }
}
