//! The drawing primitives Gymnasium 1.4 draws its classic-control frames with, computing
//! exactly what pygame 2.6 computes: `pygame.gfxdraw`'s (SDL_gfx 2.0's `aapolygon`,
//! `filled_polygon`, `aacircle`, `filled_circle`, `hline` and `vline`) and `pygame.draw`'s
//! `line` (one pixel wide), `aalines` and `rect` (an outline one pixel wide).
//!
//! A [`Canvas`] stands for the 32-bit `XRGB8888` surface `pygame.Surface((w, h))` makes,
//! with its clip rectangle the whole surface. Every primitive takes the integer (or, for
//! `aalines`, `f32`) coordinates pygame hands the C code, and reproduces its integer and
//! single-precision arithmetic step by step, including SDL_gfx's blending of a weighted
//! pixel (`d + ((c - d) * a >> 8)` on the packed pixel) and its quirks (a weight of 255
//! blends with alpha 254; a polygon's outline skips each edge's last pixel). Every colour
//! Gymnasium draws with is opaque, and so is every colour here.
//!
//! Nothing here panics: coordinates are clipped as SDL_gfx and pygame clip them.

use super::canvas::{Canvas, Rgb};

/// `int(v)` in Python followed by C's `(Sint16)` cast, as `pygame.gfxdraw` turns a
/// coordinate into the `Sint16` SDL_gfx takes: truncation toward zero, then the low 16
/// bits. `None` for NaN, infinities and values beyond `i64` (where Python's `int` or
/// pygame's `PyLong_AsLong` raises, so Gymnasium draws nothing either).
pub fn sint16(v: f64) -> Option<i16> {
    if !v.is_finite() || v.abs() >= 9.223_372_036_854_775e18 {
        return None;
    }
    Some(v.trunc() as i64 as i16)
}

/// `(int)v` in C for a Python float pygame reads as a C `int` (`pg_IntFromObj`):
/// truncation toward zero. `None` where C's conversion would be undefined.
pub fn c_int(v: f64) -> Option<i32> {
    if !(v.is_finite() && v > -2_147_483_649.0 && v < 2_147_483_648.0) {
        return None;
    }
    Some(v.trunc() as i32)
}

#[cfg(test)]
fn pack(c: Rgb) -> u32 {
    (c.0 as u32) << 16 | (c.1 as u32) << 8 | c.2 as u32
}

fn in_bounds(c: &Canvas, x: i32, y: i32) -> bool {
    x >= 0 && y >= 0 && (x as usize) < c.width && (y as usize) < c.height
}

/// Sets pixel `(x, y)` if it is on the canvas.
pub fn set_pixel(c: &mut Canvas, x: i32, y: i32, color: Rgb) {
    if in_bounds(c, x, y) {
        let i = (y as usize * c.width + x as usize) * 3;
        c.pixels[i..i + 3].copy_from_slice(&[color.0, color.1, color.2]);
    }
}

fn get_pixel(c: &Canvas, x: i32, y: i32) -> Rgb {
    let i = (y as usize * c.width + x as usize) * 3;
    Rgb(c.pixels[i], c.pixels[i + 1], c.pixels[i + 2])
}

/// SDL_gfx's `_putPixelAlpha` on a 32-bit surface: alpha 255 stores the colour, anything
/// less blends each channel of the packed pixel in unsigned 32-bit arithmetic,
/// `d + ((c - d) * a >> 8)` under its masks, which (the wrapped high bits masked off)
/// is each channel's `d + floor((c - d) * a / 256)`, computed so here.
fn put_pixel_alpha(c: &mut Canvas, x: i32, y: i32, color: Rgb, alpha: u8) {
    if !in_bounds(c, x, y) {
        return;
    }
    let i = (y as usize * c.width + x as usize) * 3;
    let Some(p) = c.pixels.get_mut(i..i + 3) else { return };
    if alpha == 255 {
        p.copy_from_slice(&[color.0, color.1, color.2]);
        return;
    }
    let a = i32::from(alpha);
    for (d, s) in p.iter_mut().zip([color.0, color.1, color.2]) {
        *d = (i32::from(*d) + (((i32::from(s) - i32::from(*d)) * a) >> 8)) as u8;
    }
}

/// SDL_gfx's `pixelColorWeightNolock` for an opaque colour: alpha `(255 * weight) >> 8`.
fn pixel_weight(c: &mut Canvas, x: i32, y: i32, color: Rgb, weight: u32) {
    put_pixel_alpha(c, x, y, color, ((255 * weight) >> 8) as u8);
}

/// `gfxdraw.hline`: the pixels from `x1` to `x2` (either order, both included) on row `y`.
pub fn hline(c: &mut Canvas, x1: i16, x2: i16, y: i16, color: Rgb) {
    let xs = span(x1, x2, c.width, y, c.height);
    if !xs.is_empty() {
        c.fill_span(y as usize, xs.start as usize, xs.end as usize, color);
    }
}

/// `gfxdraw.vline`: the pixels from `y1` to `y2` (either order, both included) in column `x`.
pub fn vline(c: &mut Canvas, x: i16, y1: i16, y2: i16, color: Rgb) {
    for y in span(y1, y2, c.height, x, c.width) {
        set_pixel(c, x as i32, y, color);
    }
}

/// The part of the line from `a` to `b` (either order) on a canvas `len` long, when the
/// line's other coordinate `at` is on the canvas (`across` wide); empty otherwise.
fn span(a: i16, b: i16, len: usize, at: i16, across: usize) -> std::ops::Range<i32> {
    let (lo, hi) = if a > b { (b as i32, a as i32) } else { (a as i32, b as i32) };
    if at < 0 || at as i32 >= across as i32 {
        return 0..0;
    }
    lo.max(0)..(hi + 1).min(len as i32)
}

const CLIP_LEFT: u8 = 1;
const CLIP_RIGHT: u8 = 2;
const CLIP_BOTTOM: u8 = 4;
const CLIP_TOP: u8 = 8;

fn clip_code(x: i16, y: i16, right: i16, bottom: i16) -> u8 {
    let mut code = 0;
    if x < 0 {
        code |= CLIP_LEFT;
    } else if x > right {
        code |= CLIP_RIGHT;
    }
    if y < 0 {
        code |= CLIP_TOP;
    } else if y > bottom {
        code |= CLIP_BOTTOM;
    }
    code
}

/// C's conversion of a float to `Sint16` as x86-64 does it (through a 32-bit integer).
fn f32_to_i16(v: f32) -> i16 {
    (if v.is_finite() && v.abs() < 2_147_483_648.0 { v as i32 } else { i32::MIN }) as i16
}

/// SDL_gfx's `_clipLine`: Cohen-Sutherland clipping in `Sint16` with a `float` slope.
fn gfx_clip_line(c: &Canvas, p: &mut [i16; 4]) -> bool {
    let (right, bottom) = (c.width as i32 - 1, c.height as i32 - 1);
    let (right, bottom) = (right as i16, bottom as i16);
    // A canvas far bigger than Sint16 cannot be clipped this way; nothing here is.
    for _ in 0..64 {
        let [mut x1, mut y1, mut x2, mut y2] = *p;
        let mut code1 = clip_code(x1, y1, right, bottom);
        let mut code2 = clip_code(x2, y2, right, bottom);
        if code1 | code2 == 0 {
            return true;
        }
        if code1 & code2 != 0 {
            return false;
        }
        if code1 == 0 {
            std::mem::swap(&mut x1, &mut x2);
            std::mem::swap(&mut y1, &mut y2);
            std::mem::swap(&mut code1, &mut code2);
        }
        let m = if x2 != x1 { (y2 as i32 - y1 as i32) as f32 / (x2 as i32 - x1 as i32) as f32 } else { 1.0f32 };
        if code1 & CLIP_LEFT != 0 {
            y1 = y1.wrapping_add(f32_to_i16((0 - x1 as i32) as f32 * m));
            x1 = 0;
        } else if code1 & CLIP_RIGHT != 0 {
            y1 = y1.wrapping_add(f32_to_i16((right as i32 - x1 as i32) as f32 * m));
            x1 = right;
        } else if code1 & CLIP_BOTTOM != 0 {
            if x2 != x1 {
                x1 = x1.wrapping_add(f32_to_i16((bottom as i32 - y1 as i32) as f32 / m));
            }
            y1 = bottom;
        } else if code1 & CLIP_TOP != 0 {
            if x2 != x1 {
                x1 = x1.wrapping_add(f32_to_i16((0 - y1 as i32) as f32 / m));
            }
            y1 = 0;
        }
        *p = [x1, y1, x2, y2];
    }
    false
}

/// SDL_gfx's `_aalineColor` without its end point (as `aapolygon` draws each edge): Wu's
/// line with an 8-bit error accumulator, after clipping; only its pixels on the rows from
/// `top` down are drawn (see [`aapolygon_below`]).
fn aaline_open(c: &mut Canvas, x1: i16, y1: i16, x2: i16, y2: i16, color: Rgb, top: usize) {
    if c.width == 0 || c.height == 0 {
        return;
    }
    let mut p = [x1, y1, x2, y2];
    if !gfx_clip_line(c, &mut p) {
        return;
    }
    let [x1, y1, x2, y2] = p;
    let (mut xx0, mut yy0, mut xx1, mut yy1) = (x1 as i32, y1 as i32, x2 as i32, y2 as i32);
    if yy0 > yy1 {
        std::mem::swap(&mut yy0, &mut yy1);
        std::mem::swap(&mut xx0, &mut xx1);
    }
    // Clipped, the line's rows are `yy0..=yy1` (and the row below, for the pixels paired
    // beyond a shallow line's): all above `top`, nothing shows.
    let top = top.min(c.height) as i32;
    if yy1 + 1 < top {
        return;
    }
    let mut dx = xx1 - xx0;
    let dy = yy1 - yy0;
    if dx == 0 {
        if dy > 0 {
            if yy1 >= top {
                vline(c, x1, yy0.max(top) as i16, yy1 as i16, color);
            }
        } else if y1 as i32 >= top {
            set_pixel(c, x1 as i32, y1 as i32, color);
        }
        return;
    }
    if dy == 0 {
        if y1 as i32 >= top {
            hline(c, xx0 as i16, (xx0 + dx) as i16, y1, color);
        }
        return;
    }
    let xdir = if dx >= 0 { 1 } else { -1 };
    dx = dx.abs();
    if y1 as i32 >= top {
        set_pixel(c, x1 as i32, y1 as i32, color);
    }
    // Along the major axis one pixel a step; along the minor one, a pixel each time the
    // 32-bit error accumulator rolls over, the paired pixel beyond taking the remainder.
    let y_major = dy > dx;
    let (mut steps, minor_delta) = if y_major { (dy, dx) } else { (dx, dy) };
    let erradj = (((minor_delta << 16) / steps) as u32) << 16;
    let (major_dir, minor_dir) = if y_major { (1, xdir) } else { (xdir, 1) };
    let (mut major, mut minor) = if y_major { (yy0, xx0) } else { (xx0, yy0) };
    let mut erracc: u32 = 0;
    // A steep line's steps on the rows above `top` skipped at once: after `i` steps the
    // accumulator holds `i * erradj` mod 2^32, having rolled over `i * erradj >> 32` times
    // (`erradj` is not 0: the minor delta is at least 1 and less than the steps).
    if y_major && major + 1 < top {
        let skip = (top - 1 - major).min(steps - 1);
        let total = skip as u64 * u64::from(erradj);
        erracc = total as u32;
        minor += (total >> 32) as i32 * minor_dir;
        major += skip;
        steps -= skip;
    }
    let mut minor_next = minor + minor_dir;
    let at = |major: i32, minor: i32| {
        let (x, y) = if y_major { (minor, major) } else { (major, minor) };
        (x as i16 as i32, y as i16 as i32)
    };
    loop {
        steps -= 1;
        if steps == 0 {
            break;
        }
        let before = erracc;
        erracc = erracc.wrapping_add(erradj);
        if erracc <= before {
            minor = minor_next;
            minor_next += minor_dir;
        }
        major += major_dir;
        let wgt = (erracc >> 24) & 255;
        let (x, y) = at(major, minor);
        if y >= top {
            pixel_weight(c, x, y, color, 255 - wgt);
        }
        let (x, y) = at(major, minor_next);
        if y >= top {
            pixel_weight(c, x, y, color, wgt);
        }
    }
}

/// `gfxdraw.aapolygon`: each edge as an anti-aliased line without its last pixel, the
/// closing edge last. Fewer than three points draw nothing, as in SDL_gfx.
pub fn aapolygon(c: &mut Canvas, points: &[(i16, i16)], color: Rgb) {
    aapolygon_below(c, points, color, 0);
}

/// [`aapolygon`] on the rows from `top` down only (what it draws above them is left
/// undrawn: for pictures that cover those rows later).
pub fn aapolygon_below(c: &mut Canvas, points: &[(i16, i16)], color: Rgb, top: usize) {
    let n = points.len();
    if n < 3 || c.width == 0 || c.height == 0 {
        return;
    }
    for k in 1..n {
        let (a, b) = (points[k - 1], points[k]);
        aaline_open(c, a.0, a.1, b.0, b.1, color, top);
    }
    let (a, b) = (points[n - 1], points[0]);
    aaline_open(c, a.0, a.1, b.0, b.1, color, top);
}

/// `gfxdraw.filled_polygon`: SDL_gfx's scanline fill, each crossing in 16.16 fixed point
/// and each span rounded inwards.
pub fn filled_polygon(c: &mut Canvas, points: &[(i16, i16)], color: Rgb) {
    filled_polygon_below(c, points, color, 0);
}

/// [`filled_polygon`] on the rows from `top` down only (what it draws above them is left
/// undrawn: for pictures that cover those rows later).
pub fn filled_polygon_below(c: &mut Canvas, points: &[(i16, i16)], color: Rgb, top: usize) {
    if c.width == 0 || c.height == 0 {
        return;
    }
    filled_polygon_spans(points, top, c.height, |y, xa, xb| hline(c, xa, xb, y, color));
}

/// Whether [`filled_polygon`] of `points` sets every pixel of `c` (so that what was
/// drawn before it cannot show).
pub fn filled_polygon_covers(c: &Canvas, points: &[(i16, i16)]) -> bool {
    if c.width == 0 || c.height == 0 {
        return true;
    }
    // Rows left with no span, and spans short of a whole row: none may be.
    let mut rows = 0usize;
    let mut short = false;
    let mut last_row = -1;
    filled_polygon_spans(points, 0, c.height, |y, xa, xb| {
        let xs = span(xa, xb, c.width, y, c.height);
        if xs.start <= 0 && xs.end >= c.width as i32 {
            if y as i32 != last_row {
                rows += 1;
                last_row = y as i32;
            }
        } else if !xs.is_empty() {
            short = true;
        }
    });
    !short && rows == c.height
}

/// The spans `(y, x1, x2)` of SDL_gfx's scanline fill on the rows `top..height`, in the
/// order it draws them (`hline`'s arguments).
///
/// SDL_gfx scans each row's edges, dividing for each edge that spans the row; here each
/// edge steps down its rows instead, its quotient `65536 (y - y1) / (y2 - y1)` carried
/// with its remainder from row to row, which is the same integer while `65536 (y - y1)`
/// does not overflow (edges less than 32768 rows high; taller ones divide on each row,
/// wrapping as C's arithmetic does on x86-64). The crossings of each row are then sorted
/// and paired as SDL_gfx pairs them.
fn filled_polygon_spans(points: &[(i16, i16)], top: usize, height: usize, mut span: impl FnMut(i16, i16, i16)) {
    let n = points.len();
    if n < 3 {
        return;
    }
    let mut miny = points[0].1 as i32;
    let mut maxy = miny;
    for p in &points[1..] {
        let y = p.1 as i32;
        if y < miny {
            miny = y;
        } else if y > maxy {
            maxy = y;
        }
    }
    // Rows off the canvas draw nothing: skip them (the crossings of a row do not depend
    // on the rows before it).
    let first = miny.max(top.min(height) as i32);
    let last = maxy.min(height as i32 - 1);
    if first > last {
        return;
    }
    let rows = (last - first + 1) as usize;
    // Each row's crossings, at most `n`, and how many: in this thread's buffers, kept from
    // call to call (taken out while in use, so that a call within `span` finds new ones).
    // A crossing is read only once written (`count`), so `ints` is not cleared.
    thread_local! {
        static CROSSINGS: std::cell::Cell<(Vec<i32>, Vec<usize>)> = const { std::cell::Cell::new((Vec::new(), Vec::new())) };
    }
    let (mut ints_buf, mut count_buf) = CROSSINGS.take();
    if ints_buf.len() < rows * n {
        ints_buf.resize(rows * n, 0);
    }
    if count_buf.len() < rows {
        count_buf.resize(rows, 0);
    }
    let ints = &mut ints_buf[..rows * n];
    let count = &mut count_buf[..rows];
    count.fill(0);
    for i in 0..n {
        let (ind1, ind2) = if i == 0 { (n - 1, 0) } else { (i - 1, i) };
        let (a, b) = (points[ind1], points[ind2]);
        let ((x1, y1), (x2, y2)) = match a.1.cmp(&b.1) {
            std::cmp::Ordering::Less => (a, b),
            std::cmp::Ordering::Greater => (b, a),
            std::cmp::Ordering::Equal => continue,
        };
        let (x1, y1, x2, y2) = (x1 as i32, y1 as i32, x2 as i32, y2 as i32);
        // The rows `y1 .. y2`, and `y2` itself when it is the last row of the polygon.
        let end = if y2 == maxy { y2 } else { y2 - 1 };
        let (lo, hi) = (y1.max(first), end.min(last));
        if lo > hi {
            continue;
        }
        let (d, dx, base) = (y2 - y1, x2 - x1, 65536i32.wrapping_mul(x1));
        let mut push = |y: i32, q: i32| {
            let r = (y - first) as usize;
            ints[r * n + count[r]] = q.wrapping_mul(dx).wrapping_add(base);
            count[r] += 1;
        };
        if d < 32768 {
            let (step_q, step_r) = (65536 / d, 65536 % d);
            let t = 65536 * (lo - y1);
            let (mut q, mut rem) = (t / d, t % d);
            for y in lo..=hi {
                push(y, q);
                q += step_q;
                rem += step_r;
                if rem >= d {
                    q += 1;
                    rem -= d;
                }
            }
        } else {
            for y in lo..=hi {
                push(y, 65536i32.wrapping_mul(y - y1) / d);
            }
        }
    }
    for (r, (xs, &k)) in ints.chunks_exact_mut(n).zip(&*count).enumerate() {
        let xs = &mut xs[..k];
        if k == 2 {
            if xs[0] > xs[1] {
                xs.swap(0, 1);
            }
        } else {
            xs.sort_unstable();
        }
        let y = first + r as i32;
        for pair in xs.chunks_exact(2) {
            let xa = pair[0].wrapping_add(1);
            let xa = (xa >> 16) + ((xa & 32768) >> 15);
            let xb = pair[1].wrapping_sub(1);
            let xb = (xb >> 16) + ((xb & 32768) >> 15);
            span(y as i16, xa as i16, xb as i16);
        }
    }
    CROSSINGS.set((ints_buf, count_buf));
}

/// Whether the box `x - rx ..= x + rx` by `y - ry ..= y + ry` (in `Sint16`, as SDL_gfx
/// computes it) touches the canvas.
fn box_visible(c: &Canvas, x: i16, y: i16, rx: i16, ry: i16) -> bool {
    let (right, bottom) = (c.width as i32 - 1, c.height as i32 - 1);
    x.wrapping_add(rx) as i32 >= 0
        && x.wrapping_sub(rx) as i32 <= right
        && y.wrapping_add(ry) as i32 >= 0
        && y.wrapping_sub(ry) as i32 <= bottom
}

/// `gfxdraw.aacircle`: SDL_gfx's anti-aliased ellipse with both radii `r`.
pub fn aacircle(c: &mut Canvas, x: i16, y: i16, r: i16, color: Rgb) {
    aaellipse(c, x, y, r, r, color);
}

/// SDL_gfx's `aaellipseColor`, pixel for pixel and in its order (pixels are blended, and
/// some are visited more than once).
fn aaellipse(c: &mut Canvas, x: i16, y: i16, rx: i16, ry: i16, color: Rgb) {
    if c.width == 0 || c.height == 0 || rx < 0 || ry < 0 {
        return;
    }
    if rx == 0 {
        vline(c, x, y.wrapping_sub(ry), y.wrapping_add(ry), color);
        return;
    }
    if ry == 0 {
        hline(c, x.wrapping_sub(rx), x.wrapping_add(rx), y, color);
        return;
    }
    if !box_visible(c, x, y, rx, ry) {
        return;
    }
    let (rx, ry) = (rx as i32, ry as i32);
    let a2 = rx * rx;
    let b2 = ry * ry;
    let ds = 2 * a2;
    let dt = 2 * b2;
    let xc2 = (2 * x as i32) as i16;
    let yc2 = (2 * y as i32) as i16;
    let sab = ((a2 + b2) as f64).sqrt();
    let dxt = lrint(a2 as f64 / sab) as i16;
    let mut t: i32 = 0;
    let mut s: i32 = -2 * a2 * ry;
    let mut d: i32 = 0;
    let mut xp: i16 = x;
    let mut yp: i16 = y.wrapping_sub(ry as i16);
    let px = |v: i16| v as i32;
    set_pixel(c, px(xp), px(yp), color);
    set_pixel(c, px(xc2.wrapping_sub(xp)), px(yp), color);
    set_pixel(c, px(xp), px(yc2.wrapping_sub(yp)), color);
    set_pixel(c, px(xc2.wrapping_sub(xp)), px(yc2.wrapping_sub(yp)), color);
    let weights = |num: i32, den: i32| -> (u32, u32) {
        let cp = if den != 0 { (num.unsigned_abs() as f32 / den.unsigned_abs() as f32).min(1.0) } else { 1.0 };
        let weight = (cp * 255.0) as u8 as u32;
        (weight, 255 - weight)
    };
    // A weighted pixel and its mirror image across the centre column, in that order.
    let pair = |c: &mut Canvas, x: i16, y: i16, w: u32| {
        pixel_weight(c, px(x), px(y), color, w);
        pixel_weight(c, px(xc2.wrapping_sub(x)), px(y), color, w);
    };
    for _ in 1..=dxt as i32 {
        xp = xp.wrapping_sub(1);
        d += t - b2;
        let ys: i16;
        if d >= 0 {
            ys = yp.wrapping_sub(1);
        } else if (d - s - a2) > 0 {
            if (2 * d - s - a2) >= 0 {
                ys = yp.wrapping_add(1);
            } else {
                ys = yp;
                yp = yp.wrapping_add(1);
                d -= s + a2;
                s += ds;
            }
        } else {
            yp = yp.wrapping_add(1);
            ys = yp.wrapping_add(1);
            d -= s + a2;
            s += ds;
        }
        t -= dt;
        let (weight, iweight) = weights(d, s);
        pair(c, xp, yp, iweight);
        pair(c, xp, ys, weight);
        pair(c, xp, yc2.wrapping_sub(yp), iweight);
        pair(c, xp, yc2.wrapping_sub(ys), weight);
    }
    let dyt = lrint(b2 as f64 / sab) as i16;
    for _ in 1..=dyt as i32 {
        yp = yp.wrapping_add(1);
        d -= s + a2;
        let xs: i16;
        if d <= 0 {
            xs = xp.wrapping_add(1);
        } else if (d + t - b2) < 0 {
            if (2 * d + t - b2) <= 0 {
                xs = xp.wrapping_sub(1);
            } else {
                xs = xp;
                xp = xp.wrapping_sub(1);
                d += t - b2;
                t -= dt;
            }
        } else {
            xp = xp.wrapping_sub(1);
            xs = xp.wrapping_sub(1);
            d += t - b2;
            t -= dt;
        }
        s += ds;
        let (weight, iweight) = weights(d, t);
        let yy = yc2.wrapping_sub(yp);
        pair(c, xp, yp, iweight);
        pair(c, xp, yy, iweight);
        pair(c, xs, yp, weight);
        pair(c, xs, yy, weight);
    }
}

/// C's `lrint` in the default rounding mode: to the nearest integer, ties to even.
fn lrint(v: f64) -> i64 {
    v.round_ties_even() as i64
}

/// `gfxdraw.filled_circle`: SDL_gfx's midpoint circle, filled with horizontal lines.
pub fn filled_circle(c: &mut Canvas, x: i16, y: i16, rad: i16, color: Rgb) {
    if c.width == 0 || c.height == 0 || rad < 0 {
        return;
    }
    if rad == 0 {
        set_pixel(c, x as i32, y as i32, color);
        return;
    }
    if !box_visible(c, x, y, rad, rad) {
        return;
    }
    let mut cx: i16 = 0;
    let mut cy: i16 = rad;
    let mut ocx: i16 = -1;
    let mut ocy: i16 = -1;
    let mut df: i16 = 1i16.wrapping_sub(rad);
    let mut d_e: i16 = 3;
    let mut d_se: i16 = (-2i16).wrapping_mul(rad).wrapping_add(5);
    // The row `dy` above and below the centre (once at `dy = 0`), `half` to each side; the
    // colour is opaque, so the order of the lines does not matter.
    let rows = |c: &mut Canvas, half: i16, dy: i16| {
        let (left, right) = (x.wrapping_sub(half), x.wrapping_add(half));
        if dy > 0 {
            hline(c, left, right, y.wrapping_add(dy), color);
            hline(c, left, right, y.wrapping_sub(dy), color);
        } else {
            hline(c, left, right, y, color);
        }
    };
    loop {
        if ocy != cy {
            rows(c, cx, cy);
            ocy = cy;
        }
        if ocx != cx {
            if cx != cy {
                rows(c, cy, cx);
            }
            ocx = cx;
        }
        if df < 0 {
            df = df.wrapping_add(d_e);
            d_e = d_e.wrapping_add(2);
            d_se = d_se.wrapping_add(2);
        } else {
            df = df.wrapping_add(d_se);
            d_e = d_e.wrapping_add(2);
            d_se = d_se.wrapping_add(4);
            cy = cy.wrapping_sub(1);
        }
        cx = cx.wrapping_add(1);
        if cx > cy {
            break;
        }
    }
}

/// pygame's `clip_line` (Liang-Barsky in doubles) for `pygame.draw.line`.
fn draw_clip_line(c: &Canvas, p: &mut [i32; 4]) -> bool {
    let [x1, y1, x2, y2] = *p;
    let p1 = x1.wrapping_sub(x2);
    let p2 = p1.wrapping_neg();
    let p3 = y1.wrapping_sub(y2);
    let p4 = p3.wrapping_neg();
    let q1 = x1;
    let q2 = (c.width as i32).wrapping_sub(x1);
    let q3 = y1;
    let q4 = (c.height as i32).wrapping_sub(y1);
    if (p1 == 0 && q1 < 0) || (p2 == 0 && q2 < 0) || (p3 == 0 && q3 < 0) || (p4 == 0 && q4 < 0) {
        return false;
    }
    let mut nmax = 0.0f64;
    let mut pmin = 1.0f64;
    for (pa, pb, qa, qb) in [(p1, p2, q1, q2), (p3, p4, q3, q4)] {
        if pa != 0 {
            let r1 = qa as f64 / pa as f64;
            let r2 = qb as f64 / pb as f64;
            if pa < 0 {
                if r1 > nmax {
                    nmax = r1;
                }
                if r2 < pmin {
                    pmin = r2;
                }
            } else {
                if r2 > nmax {
                    nmax = r2;
                }
                if r1 < pmin {
                    pmin = r1;
                }
            }
        }
    }
    if nmax > pmin {
        return false;
    }
    let round = |v: f64| -> i32 { (if v < 0.0 { v - 0.5 } else { v + 0.5 }) as i32 };
    *p = [
        x1.wrapping_add(round(p2 as f64 * nmax)),
        y1.wrapping_add(round(p4 as f64 * nmax)),
        x1.wrapping_add(round(p2 as f64 * pmin)),
        y1.wrapping_add(round(p4 as f64 * pmin)),
    ];
    true
}

/// `pygame.draw.line(surface, color, start, end)` (width 1): Bresenham's line between the
/// clipped end points, both included.
pub fn draw_line(c: &mut Canvas, start: (i32, i32), end: (i32, i32), color: Rgb) {
    let mut p = [start.0, start.1, end.0, end.1];
    if !draw_clip_line(c, &mut p) {
        return;
    }
    let [mut x1, mut y1, x2, y2] = p;
    if x1 == x2 && y1 == y2 {
        set_pixel(c, x1, y1, color);
        return;
    }
    if y1 == y2 {
        let dx = if x1 < x2 { 1 } else { -1 };
        for s in 0..=(x1 - x2).abs() {
            set_pixel(c, x1 + dx * s, y1, color);
        }
        return;
    }
    if x1 == x2 {
        let dy = if y1 < y2 { 1 } else { -1 };
        for s in 0..=(y1 - y2).abs() {
            set_pixel(c, x1, y1 + dy * s, color);
        }
        return;
    }
    let (dx, sx) = ((x2 - x1).abs(), if x1 < x2 { 1 } else { -1 });
    let (dy, sy) = ((y2 - y1).abs(), if y1 < y2 { 1 } else { -1 });
    let mut err = (if dx > dy { dx } else { -dy }) / 2;
    while x1 != x2 || y1 != y2 {
        set_pixel(c, x1, y1, color);
        let e2 = err;
        if e2 > -dx {
            err -= dy;
            x1 += sx;
        }
        if e2 < dy {
            err += dx;
            y1 += sy;
        }
    }
    set_pixel(c, x2, y2, color);
}

/// `pygame.draw.lines(surface, color, False, points, width)` of points already read as C
/// ints: each segment by pygame 2.6's `draw_line_width`.
pub fn draw_lines_width(c: &mut Canvas, points: &[(i32, i32)], width: i32, color: Rgb) {
    for pair in points.windows(2) {
        draw_line_width(c, pair[0], pair[1], width, color);
    }
}

/// pygame 2.6's `draw_line_width`: Bresenham's steps from the clipped start (the error
/// term and steps set from the unclipped ends), each drawing a run of `width` pixels
/// across the line's major direction (`(width - 1) / 2` before the centre, `width / 2`
/// after); past the clipped end the runs go on towards the unclipped end while either
/// end of a run is on the surface, and the last run is drawn where that stops.
pub fn draw_line_width(c: &mut Canvas, start: (i32, i32), end: (i32, i32), width: i32, color: Rgb) {
    if width < 1 {
        return;
    }
    if width == 1 {
        draw_line(c, start, end, color);
        return;
    }
    let (end_x, end_y) = end;
    let xinc = (start.0.wrapping_sub(end_x)).wrapping_abs() <= (start.1.wrapping_sub(end_y)).wrapping_abs();
    let (dx, sx) = ((i64::from(end_x) - i64::from(start.0)).abs(), if start.0 < end_x { 1 } else { -1 });
    let (dy, sy) = ((i64::from(end_y) - i64::from(start.1)).abs(), if start.1 < end_y { 1 } else { -1 });
    let mut err = (if dx > dy { dx } else { -dy }) / 2;
    let mut p = [start.0, start.1, end_x, end_y];
    if !draw_clip_line(c, &mut p) {
        return;
    }
    let [mut x1, mut y1, x2, y2] = p;
    let (w, h) = (c.width as i32, c.height as i32);
    let inside = |x: i32, y: i32| x >= 0 && x < w && y >= 0 && y < h;
    // `drawhorzlineclipbounding`, and the vertical run of the other direction.
    let run = |c: &mut Canvas, x: i32, y: i32, lt: i32, rb: i32| {
        if xinc {
            if y < 0 || y >= h {
                return;
            }
            let (a, b) = (lt.min(rb).max(0), lt.max(rb).min(w - 1));
            for x in a..=b {
                set_pixel(c, x, y, color);
            }
        } else {
            for y in lt..=rb {
                set_pixel(c, x, y, color);
            }
        }
    };
    let centre = if xinc { x1 } else { y1 };
    let (mut lt, mut rb) = (centre - (width - 1) / 2, centre + width / 2);
    let sign = |v: i32, s: i32| {
        if v > 0 {
            1
        } else if v < 0 {
            -1
        } else {
            s
        }
    };
    let mut advance = |x1: &mut i32, y1: &mut i32, lt: &mut i32, rb: &mut i32| {
        let e2 = err;
        if e2 > -dx {
            err -= dy;
            *x1 += sx;
            if xinc {
                *lt += sx;
                *rb += sx;
            }
        }
        if e2 < dy {
            err += dx;
            *y1 += sy;
            if !xinc {
                *lt += sy;
                *rb += sy;
            }
        }
    };
    while sign(x1 - x2, sx) != sx || sign(y1 - y2, sy) != sy {
        run(c, x1, y1, lt, rb);
        advance(&mut x1, &mut y1, &mut lt, &mut rb);
    }
    if xinc {
        while y1 != end_y && (inside(lt, y1) || inside(rb, y1)) {
            run(c, x1, y1, lt, rb);
            advance(&mut x1, &mut y1, &mut lt, &mut rb);
        }
    } else {
        while x1 != end_x && (inside(x1, lt) || inside(x1, rb)) {
            run(c, x1, y1, lt, rb);
            advance(&mut x1, &mut y1, &mut lt, &mut rb);
        }
    }
    run(c, x1, y1, lt, rb);
}

/// pygame's `get_antialiased_color` with blending: `brightness` of the colour over what
/// the pixel holds, each channel truncated.
fn aa_set(c: &mut Canvas, x: i32, y: i32, color: Rgb, brightness: f32) {
    if !in_bounds(c, x, y) {
        return;
    }
    let bg = get_pixel(c, x, y);
    let mix = |s: u8, d: u8| -> u8 { (brightness * s as f32 + (1.0 - brightness) * d as f32) as u8 };
    set_pixel(c, x, y, Rgb(mix(color.0, bg.0), mix(color.1, bg.1), mix(color.2, bg.2)));
}

/// `pygame.draw.aalines(surface, color, False, points)`: each segment drawn by pygame's
/// `draw_aaline` in single precision, the points already `f32` as pygame reads them.
pub fn draw_aalines(c: &mut Canvas, points: &[(f32, f32)], color: Rgb) {
    for pair in points.windows(2) {
        draw_aaline(c, pair[0], pair[1], color);
    }
}

fn draw_aaline(c: &mut Canvas, from: (f32, f32), to: (f32, f32), color: Rgb) {
    let (mut from_x, mut from_y, mut to_x, mut to_y) = (from.0, from.1, to.0, to.1);
    let mut dx = to_x - from_x;
    let mut dy = to_y - from_y;
    if (dx.abs() as f64) < 0.0001 && (dy.abs() as f64) < 0.0001 {
        let x = (from_x as f64 + 0.5).floor();
        let y = (from_y as f64 + 0.5).floor();
        if let (Some(x), Some(y)) = (c_int(x), c_int(y)) {
            aa_set(c, x, y, color, 1.0);
        }
        return;
    }
    if !(from_x.is_finite() && from_y.is_finite() && to_x.is_finite() && to_y.is_finite()) {
        return;
    }
    let mut clip_left = -1.0f32;
    let mut clip_right = clip_left + c.width as f32 + 1.0;
    let mut clip_top = -1.0f32;
    let mut clip_bottom = clip_top + c.height as f32 + 1.0;
    let steep = dx.abs() < dy.abs();
    if steep {
        std::mem::swap(&mut from_x, &mut from_y);
        std::mem::swap(&mut to_x, &mut to_y);
        std::mem::swap(&mut dx, &mut dy);
        std::mem::swap(&mut clip_left, &mut clip_top);
        std::mem::swap(&mut clip_right, &mut clip_bottom);
    }
    if dx < 0.0 {
        std::mem::swap(&mut from_x, &mut to_x);
        std::mem::swap(&mut from_y, &mut to_y);
        dx = -dx;
        dy = -dy;
    }
    if to_x <= clip_left || from_x >= clip_right {
        return;
    }
    let gradient = dy / dx;
    if from_x < clip_left {
        from_y += gradient * (clip_left - from_x);
        from_x = clip_left;
    }
    if to_x > clip_right {
        to_y += gradient * (clip_right - to_x);
        to_x = clip_right;
    }
    // The topmost end is `from` for a rising gradient, `to` otherwise.
    let ((top_x, top_y), (bottom_x, bottom_y)) = if gradient > 0.0 {
        ((&mut from_x, &mut from_y), (&mut to_x, &mut to_y))
    } else {
        ((&mut to_x, &mut to_y), (&mut from_x, &mut from_y))
    };
    if *bottom_y <= clip_top || *top_y >= clip_bottom {
        return;
    }
    if *top_y < clip_top {
        *top_x += (clip_top - *top_y) / gradient;
        *top_y = clip_top;
    }
    if *bottom_y > clip_bottom {
        *bottom_x += (clip_bottom - *bottom_y) / gradient;
        *bottom_y = clip_bottom;
    }
    from_y += 1.0;
    to_y += 1.0;
    // Every coordinate is now within a pixel of the canvas, so the conversions to int
    // below are exact truncations, as in C.
    let put = |c: &mut Canvas, a: i32, b: i32, brightness: f32| {
        if steep {
            aa_set(c, b, a, color, brightness);
        } else {
            aa_set(c, a, b, color, brightness);
        }
    };
    let mut x_pixel_start = from_x as i32;
    let y_endpoint = from_y + gradient * (x_pixel_start as f32 - from_x);
    let mut intersect_y = y_endpoint;
    if to_x > clip_left + 1.0 {
        let x_gap = (1 + x_pixel_start) as f32 - from_x;
        let brightness = y_endpoint - (y_endpoint as i32) as f32;
        let (a, b) = (x_pixel_start, y_endpoint as i32);
        if ((y_endpoint as i32) as f32) < y_endpoint {
            put(c, a, b, brightness * x_gap);
        }
        put(c, a, b - 1, (1.0 - brightness) * x_gap);
        intersect_y += gradient;
        x_pixel_start += 1;
    }
    let x_pixel_end = (to_x as f64).ceil() as i32;
    if from_x < clip_right - 1.0 {
        let y_endpoint = to_y + gradient * (x_pixel_end as f32 - to_x);
        let x_gap = (1 - x_pixel_end) as f32 + to_x;
        let brightness = y_endpoint - (y_endpoint as i32) as f32;
        let (a, b) = (x_pixel_end, y_endpoint as i32);
        if ((y_endpoint as i32) as f32) < y_endpoint {
            put(c, a, b, brightness * x_gap);
        }
        put(c, a, b - 1, (1.0 - brightness) * x_gap);
    }
    for x in x_pixel_start..x_pixel_end {
        let y = intersect_y as i32;
        let brightness = 1.0 - intersect_y + y as f32;
        put(c, x, y - 1, brightness);
        if (y as f32) < intersect_y {
            put(c, x, y, 1.0 - brightness);
        }
        intersect_y += gradient;
    }
}

/// `pygame.draw.rect(surface, color, (x, y, w, h), 1)`: the rectangle's outline, one pixel
/// wide (a rectangle too thin for an outline is filled, as pygame fills it).
pub fn draw_rect_outline(c: &mut Canvas, x: i32, y: i32, w: i32, h: i32, color: Rgb) {
    let (x0, y0) = (x.max(0), y.max(0));
    let (x1, y1) = (x.saturating_add(w).min(c.width as i32), y.saturating_add(h).min(c.height as i32));
    if x1 <= x0 || y1 <= y0 {
        return;
    }
    if 2 >= x1 - x0 || 2 >= y1 - y0 {
        c.fill_rect(x0 as i64, y0 as i64, (x1 - x0) as i64, (y1 - y0) as i64, color);
        return;
    }
    let (right, bottom) = (x + w - 1, y + h - 1);
    for yy in [y, bottom] {
        for xx in x..=right {
            set_pixel(c, xx, yy, color);
        }
    }
    for yy in y + 1..bottom {
        set_pixel(c, x, yy, color);
        set_pixel(c, right, yy, color);
    }
}

/// `pygame.math.Vector2(p).rotate_rad(angle)`: anticlockwise with y up, the angle first
/// brought into `[0, 2 pi)`, and turns within 1e-6 of a quarter turn made exactly.
pub fn rotate_rad(p: (f64, f64), angle: f64) -> (f64, f64) {
    Turn::new(angle).apply(p)
}

/// [`rotate_rad`] by one angle, for many points: the angle brought into range, and its
/// quarter turn or its sine and cosine, found once (the same values for every point).
#[derive(Clone, Copy, Debug)]
pub struct Turn {
    /// The whole quarter turns of a turn within 1e-6 of one, else `None`.
    quarters: Option<i32>,
    sin: f64,
    cos: f64,
}

impl Turn {
    pub fn new(angle: f64) -> Turn {
        const EPSILON: f64 = 1e-6;
        let tau = 2.0 * std::f64::consts::PI;
        let quarter = std::f64::consts::FRAC_PI_2;
        let mut angle = angle % tau;
        if angle < 0.0 {
            angle += tau;
        }
        if (angle + EPSILON) % quarter < 2.0 * EPSILON {
            Turn { quarters: Some(((angle + EPSILON) / quarter) as i32), sin: 0.0, cos: 1.0 }
        } else {
            Turn { quarters: None, sin: angle.sin(), cos: angle.cos() }
        }
    }

    /// The point `(x, y)` turned.
    #[inline]
    pub fn apply(&self, (x, y): (f64, f64)) -> (f64, f64) {
        match self.quarters {
            Some(1) => (-y, x),
            Some(2) => (-x, -y),
            Some(3) => (y, -x),
            Some(_) => (x, y),
            None => (self.cos * x - self.sin * y, self.sin * x + self.cos * y),
        }
    }
}

/// The corners `(l, b), (l, t), (r, t), (r, b)` of a rectangle, in the order Gymnasium
/// lists them, each turned by [`rotate_rad`] and then moved by `place`.
pub fn turned_rect(
    (l, r, t, b): (f64, f64, f64, f64),
    angle: f64,
    place: impl Fn((f64, f64)) -> (f64, f64),
) -> [(f64, f64); 4] {
    [(l, b), (l, t), (r, t), (r, b)].map(|p| place(rotate_rad(p, angle)))
}

/// A point as `pygame.gfxdraw` reads it (see [`sint16`]).
fn sint16_point(&(x, y): &(f64, f64)) -> Option<(i16, i16)> {
    Some((sint16(x)?, sint16(y)?))
}

/// Points as `pygame.gfxdraw` reads them (see [`sint16`]); `None` if any cannot be read,
/// where Gymnasium's own call would raise.
pub fn sint16_points(points: &[(f64, f64)]) -> Option<Vec<(i16, i16)>> {
    points.iter().map(sint16_point).collect()
}

/// [`sint16_points`] of a fixed number of points, into an array (nothing allocated).
pub fn sint16_array<const N: usize>(points: &[(f64, f64); N]) -> Option<[(i16, i16); N]> {
    let mut out = [(0, 0); N];
    for (q, p) in out.iter_mut().zip(points) {
        *q = sint16_point(p)?;
    }
    Some(out)
}

/// `gfxdraw.aapolygon` then `gfxdraw.filled_polygon` with the same points and colour, as
/// every Gymnasium scene draws its shapes; nothing if a point cannot be read as `Sint16`
/// (see [`sint16_points`]).
pub fn polygon_pair<const N: usize>(c: &mut Canvas, points: &[(f64, f64); N], color: Rgb) {
    polygon_pair_below(c, points, color, 0);
}

/// [`polygon_pair`] on the rows from `top` down only (see [`filled_polygon_below`]).
pub fn polygon_pair_below<const N: usize>(c: &mut Canvas, points: &[(f64, f64); N], color: Rgb, top: usize) {
    if let Some(p) = sint16_array(points) {
        aapolygon_below(c, &p, color, top);
        filled_polygon_below(c, &p, color, top);
    }
}

/// `gfxdraw.aacircle` then `gfxdraw.filled_circle` about `(x, y)` with radius `r`.
pub fn circle_pair(c: &mut Canvas, x: i16, y: i16, r: i16, color: Rgb) {
    aacircle(c, x, y, r, color);
    filled_circle(c, x, y, r, color);
}

/// `pygame.draw.polygon(surface, color, points)` (filled, pygame 2.6's `draw_fillpoly`) of
/// points already read as pygame reads them (C `int`s, see [`c_int`]): scanning each row
/// from the top vertex to the bottom one, an edge that spans the row (its lower end excluded,
/// but included on the last row) crosses it at `(int)((y - y1) * (x2 - x1) / (y2 - y1) + x1)`
/// in doubles, truncated toward zero (so a crossing between -1 and 0, left of the surface,
/// is at 0 and fills that pixel); the sorted crossings are filled in pairs, ends included,
/// then horizontal edges strictly between the top and bottom rows are drawn again; a polygon
/// one row high is a line. Checked against pygame 2.6.1 on thousands of random polygons.
pub fn draw_polygon(c: &mut Canvas, points: &[(i32, i32)], color: Rgb) {
    fill_poly(c, points, color, false);
}

/// [`draw_polygon`] on the canvas turned upside down and back: what it draws on row `y`
/// goes to row `height - 1 - y` (for a picture kept upside down until it is read).
pub fn draw_polygon_upside_down(c: &mut Canvas, points: &[(i32, i32)], color: Rgb) {
    fill_poly(c, points, color, true);
}

fn fill_poly(c: &mut Canvas, points: &[(i32, i32)], color: Rgb, upside_down: bool) {
    let Some(&(x0, y0)) = points.first() else { return };
    let hspan = |c: &mut Canvas, a: i32, b: i32, y: i32| {
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        if y < 0 || y as usize >= c.height || b < 0 || a as i64 >= c.width as i64 {
            return;
        }
        let row = if upside_down { c.height - 1 - y as usize } else { y as usize };
        c.fill_span(row, a.max(0) as usize, (b as usize + 1).min(c.width), color);
    };
    let (mut miny, mut maxy) = (y0, y0);
    for &(_, y) in points {
        miny = miny.min(y);
        maxy = maxy.max(y);
    }
    if miny == maxy {
        let minx = points.iter().map(|p| p.0).min().unwrap_or(x0);
        let maxx = points.iter().map(|p| p.0).max().unwrap_or(x0);
        hspan(c, minx, maxx, miny);
        return;
    }
    let n = points.len();
    let mut crossings: Vec<i32> = Vec::with_capacity(n);
    // Rows off the surface draw nothing, so only those on it are scanned.
    for y in miny.max(0)..=maxy.min(c.height as i32 - 1) {
        crossings.clear();
        for i in 0..n {
            let prev = if i == 0 { n - 1 } else { i - 1 };
            let ((xa, ya), (xb, yb)) = (points[prev], points[i]);
            let ((x1, y1), (x2, y2)) = match ya.cmp(&yb) {
                std::cmp::Ordering::Less => ((xa, ya), (xb, yb)),
                std::cmp::Ordering::Greater => ((xb, yb), (xa, ya)),
                std::cmp::Ordering::Equal => continue,
            };
            if (y >= y1 && y < y2) || (y == maxy && y2 == maxy) {
                let (y, y1, y2, x1, x2) = (f64::from(y), f64::from(y1), f64::from(y2), f64::from(x1), f64::from(x2));
                crossings.push(((y - y1) * (x2 - x1) / (y2 - y1) + x1) as i32);
            }
        }
        crossings.sort_unstable();
        for pair in crossings.chunks_exact(2) {
            hspan(c, pair[0], pair[1], y);
        }
    }
    for i in 0..n {
        let prev = if i == 0 { n - 1 } else { i - 1 };
        let y = points[i].1;
        if miny < y && points[prev].1 == y && y < maxy {
            hspan(c, points[i].0, points[prev].0, y);
        }
    }
}

/// Points as `pygame.draw` reads them (see [`c_int`]); `None` if any cannot be read.
pub fn c_int_points(points: &[(f64, f64)]) -> Option<Vec<(i32, i32)>> {
    points.iter().map(|&(x, y)| Some((c_int(x)?, c_int(y)?))).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    const RED: Rgb = Rgb(255, 0, 0);

    fn painted(c: &Canvas, background: Rgb) -> Vec<(usize, usize)> {
        let mut out = Vec::new();
        for y in 0..c.height {
            for x in 0..c.width {
                if c.pixel(x, y) != Some(background) {
                    out.push((x, y));
                }
            }
        }
        out
    }

    #[test]
    fn coordinates_convert_as_python_and_c_convert_them() {
        assert_eq!(sint16(3.99), Some(3));
        assert_eq!(sint16(-3.99), Some(-3));
        assert_eq!(sint16(65536.0 + 7.5), Some(7));
        assert_eq!(sint16(32768.0), Some(-32768));
        assert_eq!(sint16(f64::NAN), None);
        assert_eq!(sint16(1e300), None);
        assert_eq!(c_int(-0.5), Some(0));
        assert_eq!(c_int(3e9), None);
    }

    #[test]
    fn weighted_pixels_blend_as_sdl_gfx_does() {
        let mut c = Canvas::filled(3, 1, Rgb(200, 100, 50));
        // Full weight blends with alpha 254: d + ((c - d) * 254 >> 8), floored.
        pixel_weight(&mut c, 0, 0, Rgb(0, 255, 51), 255);
        assert_eq!(c.pixel(0, 0), Some(Rgb(1, 253, 50)));
        pixel_weight(&mut c, 1, 0, Rgb(0, 0, 0), 0);
        assert_eq!(c.pixel(1, 0), Some(Rgb(200, 100, 50)));
        pixel_weight(&mut c, 2, 0, Rgb(255, 255, 255), 128);
        assert_eq!(c.pixel(2, 0), Some(Rgb(227, 176, 151)));
        pixel_weight(&mut c, -1, 0, RED, 255);
        pixel_weight(&mut c, 3, 0, RED, 255);
    }

    #[test]
    fn blending_is_sdl_gfx_packed_pixel_arithmetic() {
        // SDL_gfx's `_putPixelAlpha` on the packed pixel, channel by channel.
        let packed = |d: u32, col: u32, a: u32| {
            let mut out = 0u32;
            for (mask, shift) in [(0xff_0000u32, 16u32), (0xff00, 8), (0xff, 0)] {
                let diff = (col & mask).wrapping_sub(d & mask) >> shift;
                out |= (d & mask).wrapping_add((diff.wrapping_mul(a) >> 8) << shift) & mask;
            }
            out
        };
        for alpha in (0..=254u8).step_by(3).chain([1, 127, 128, 253, 254]) {
            for d in 0..=255u8 {
                let mut c = Canvas::filled(256, 1, Rgb(d, 255 - d, d / 2));
                for x in 0..=255u8 {
                    put_pixel_alpha(&mut c, x as i32, 0, Rgb(x, x / 3, 255 - x), alpha);
                }
                for x in 0..=255u8 {
                    let want = packed(pack(Rgb(d, 255 - d, d / 2)), pack(Rgb(x, x / 3, 255 - x)), alpha as u32);
                    assert_eq!(c.pixel(x as usize, 0).map(pack), Some(want), "{d} {x} {alpha}");
                }
            }
        }
    }

    #[test]
    fn lines_clip_and_include_their_ends() {
        let mut c = Canvas::new(10, 5);
        hline(&mut c, 12, -3, 2, RED);
        assert_eq!(painted(&c, Rgb::BLACK).len(), 10);
        vline(&mut c, 4, -100, 100, RED);
        assert_eq!(painted(&c, Rgb::BLACK).len(), 14);
        hline(&mut c, 0, 9, 5, RED);
        vline(&mut c, 10, 0, 4, RED);
        assert_eq!(painted(&c, Rgb::BLACK).len(), 14);
        let mut c = Canvas::new(10, 5);
        draw_line(&mut c, (-5, 1), (20, 1), RED);
        assert_eq!(painted(&c, Rgb::BLACK), (0..10).map(|x| (x, 1)).collect::<Vec<_>>());
        let mut c = Canvas::new(10, 10);
        draw_line(&mut c, (0, 0), (9, 9), RED);
        assert_eq!(painted(&c, Rgb::BLACK), (0..10).map(|x| (x, x)).collect::<Vec<_>>());
    }

    /// The canvas as rows of `#` (painted) and `.` (black).
    fn rows(c: &Canvas) -> Vec<String> {
        (0..c.height)
            .map(|y| (0..c.width).map(|x| if c.pixel(x, y) == Some(Rgb::BLACK) { '.' } else { '#' }).collect())
            .collect()
    }

    #[test]
    fn wide_lines_are_pygames_clipped_and_joined() {
        // pygame 2.6.1's `pygame.draw.lines(surface, white, False, points, 2)` on a 12x8 surface.
        // The points, and the surface's rows after.
        type Case = (&'static [(i32, i32)], [&'static str; 8]);
        let cases: [Case; 5] = [
            (
                &[(-3, 2), (14, 6)],
                [
                    "............",
                    "............",
                    "............",
                    "###.........",
                    "#######.....",
                    "...########.",
                    ".......#####",
                    "...........#",
                ],
            ),
            (
                &[(3, -2), (5, 11)],
                [
                    "...##.......",
                    "...##.......",
                    "...##.......",
                    "...##.......",
                    "....##......",
                    "....##......",
                    "....##......",
                    "....##......",
                ],
            ),
            (
                &[(1, 1), (1, 1)],
                [
                    "............",
                    ".##.........",
                    "............",
                    "............",
                    "............",
                    "............",
                    "............",
                    "............",
                ],
            ),
            (
                &[(10, 7), (2, 0), (-1, 5)],
                [
                    "..##........",
                    ".###........",
                    ".####.......",
                    "##..##......",
                    "##...###....",
                    "#.....###...",
                    "........##..",
                    ".........##.",
                ],
            ),
            (
                &[(6, 3), (6, 3), (8, 3)],
                [
                    "............",
                    "............",
                    "............",
                    "......###...",
                    "......###...",
                    "............",
                    "............",
                    "............",
                ],
            ),
        ];
        for (points, want) in cases {
            let mut c = Canvas::new(12, 8);
            draw_lines_width(&mut c, points, 2, RED);
            assert_eq!(rows(&c), want, "{points:?}");
        }
    }

    #[test]
    fn a_polygon_edge_just_left_of_the_surface_fills_column_0_as_pygame() {
        // pygame 2.6.1: the right edge runs from x = -1 to 0, its crossings between -1 and 0
        // truncated to 0 (rows 1 to 10, not row 0 where it is at -1).
        let mut c = Canvas::new(8, 12);
        draw_polygon(&mut c, &[(-1, 0), (0, 10), (-20, 10), (-20, 0)], RED);
        let column: Vec<bool> = (0..12).map(|y| c.pixel(0, y) == Some(RED)).collect();
        assert_eq!(column, (0..12).map(|y| (1..=10).contains(&y)).collect::<Vec<_>>());
        assert!((0..12).all(|y| c.pixel(1, y) == Some(Rgb::BLACK)));
    }

    #[test]
    fn a_filled_rectangle_covers_its_rows_and_its_outline_skips_each_last_pixel() {
        let rect = [(2, 1), (6, 1), (6, 4), (2, 4)];
        let mut c = Canvas::new(10, 6);
        filled_polygon(&mut c, &rect, RED);
        let filled = painted(&c, Rgb::BLACK);
        assert_eq!(filled.len(), 5 * 4);
        let mut c = Canvas::new(10, 6);
        aapolygon(&mut c, &rect, RED);
        // Horizontal and vertical edges are whole lines, so the outline is closed.
        assert_eq!(painted(&c, Rgb::BLACK).len(), 2 * 5 + 2 * 2);
        // A diagonal edge starts at its first point and stops short of its last.
        let mut c = Canvas::new(10, 10);
        aaline_open(&mut c, 1, 1, 7, 4, RED, 0);
        assert_eq!(c.pixel(1, 1), Some(RED));
        assert_eq!(c.pixel(7, 4), Some(Rgb::BLACK));
    }

    #[test]
    fn outlines_below_a_row_are_the_whole_outlines_there() {
        // Steep, shallow, straight and one-pixel edges, on and off the canvas, drawn over
        // a picture (so that the blends show), against each row limit.
        let mut seed = 12345u64;
        let mut next = |m: i64| {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((seed >> 33) as i64 % m) as i16
        };
        let (w, h) = (23usize, 31usize);
        let mut base = Canvas::new(w, h);
        for (i, p) in base.pixels.iter_mut().enumerate() {
            *p = (i * 37 % 251) as u8;
        }
        for case in 0..400 {
            let n = 3 + case % 3;
            let points: Vec<(i16, i16)> = (0..n)
                .map(|k| match (case / 3 % 4, k) {
                    (0, 1) => (5, 2),
                    (0, _) => (5, next(40) - 4),
                    (1, 1) => (next(30) - 3, 7),
                    _ => (next(34) - 5, next(44) - 6),
                })
                .collect();
            let mut whole = base.clone();
            aapolygon(&mut whole, &points, Rgb(10, 200, 90));
            for top in [0, 1, 5, 12, 30, 31, 40] {
                let mut below = base.clone();
                aapolygon_below(&mut below, &points, Rgb(10, 200, 90), top);
                let cut = top.min(h) * w * 3;
                assert_eq!(below.pixels[..cut], base.pixels[..cut], "{points:?} from row {top}");
                assert_eq!(below.pixels[cut..], whole.pixels[cut..], "{points:?} from row {top}");
            }
        }
    }

    #[test]
    fn a_fill_covers_the_canvas_only_when_every_pixel_is_set() {
        let c = Canvas::new(10, 6);
        let covers = |p: &[(i16, i16)]| filled_polygon_covers(&c, p);
        assert!(covers(&[(-5, -5), (20, -5), (20, 20), (-5, 20)]));
        assert!(covers(&[(-1, -1), (10, -1), (10, 6), (-1, 6)]));
        assert!(covers(&[(0, 0), (9, 0), (9, 5), (0, 5)]));
        assert!(!covers(&[(1, -1), (10, -1), (10, 6), (1, 6)]));
        assert!(!covers(&[(-5, 1), (20, 1), (20, 20), (-5, 20)]));
        // A turned square whose corner cuts the canvas's corner.
        assert!(!covers(&[(5, -3), (13, 5), (5, 13), (-3, 5)]));
        assert!(covers(&[(5, -30), (40, 5), (5, 40), (-30, 5)]));
        let cases = [
            [(-5i16, -5i16), (20, -5), (20, 20), (-5, 20)],
            [(5, -3), (13, 5), (5, 13), (-3, 5)],
            [(5, -10), (20, 5), (5, 20), (-10, 5)],
            [(0, 0), (9, 0), (9, 5), (0, 5)],
            [(0, 0), (8, 0), (9, 5), (0, 5)],
            [(1, -1), (10, -1), (10, 6), (1, 6)],
            [(-9, -3), (14, -1), (12, 8), (-2, 9)],
        ];
        for p in cases {
            let mut f = Canvas::new(10, 6);
            filled_polygon(&mut f, &p, RED);
            assert_eq!(painted(&f, Rgb::BLACK).len() == 60, covers(&p));
        }
    }

    #[test]
    fn polygons_drawn_upside_down_are_the_flipped_ones() {
        let p = [(1, -2), (8, 3), (6, 9), (-3, 5), (2, 4)];
        let mut c = Canvas::new(10, 7);
        draw_polygon(&mut c, &p, RED);
        let mut up = Canvas::new(10, 7);
        draw_polygon_upside_down(&mut up, &p, RED);
        up.flip_vertical();
        assert_eq!(up, c);
        assert!(painted(&c, Rgb::BLACK).len() > 20);
    }

    #[test]
    fn circles_are_symmetric_and_radius_zero_is_a_point() {
        let mut c = Canvas::new(21, 21);
        filled_circle(&mut c, 10, 10, 6, RED);
        aacircle(&mut c, 10, 10, 6, RED);
        for (x, y) in painted(&c, Rgb::BLACK) {
            assert_eq!(c.pixel(20 - x, y), c.pixel(x, y));
            assert_eq!(c.pixel(x, 20 - y), c.pixel(x, y));
        }
        assert_eq!(c.pixel(10, 4), Some(RED));
        assert_eq!(c.pixel(10, 2), Some(Rgb::BLACK));
        let mut c = Canvas::new(5, 5);
        filled_circle(&mut c, 2, 2, 0, RED);
        assert_eq!(painted(&c, Rgb::BLACK), vec![(2, 2)]);
        filled_circle(&mut c, 2, 2, -1, RED);
        filled_circle(&mut c, -100, 2, 3, RED);
        aacircle(&mut c, 200, 2, 3, RED);
        assert_eq!(painted(&c, Rgb::BLACK), vec![(2, 2)]);
    }

    #[test]
    fn aalines_blend_along_a_slope_and_skip_nothing_on_the_canvas() {
        let mut c = Canvas::filled(20, 10, Rgb::WHITE);
        draw_aalines(&mut c, &[(0.5, 1.5), (19.5, 8.25)], Rgb::BLACK);
        // Every column the line crosses gets ink, some of it partial.
        for x in 1..19 {
            assert!((0..10).any(|y| c.pixel(x, y) != Some(Rgb::WHITE)), "column {x}");
        }
        assert!(c.iter_pixels().any(|p| p.0 > 0 && p.0 < 255));
        // Far off the canvas, or NaN, draws nothing.
        let before = c.clone();
        draw_aalines(&mut c, &[(-100.0, -100.0), (-50.0, -80.0)], Rgb::BLACK);
        draw_aalines(&mut c, &[(f32::NAN, 1.0), (5.0, 5.0)], Rgb::BLACK);
        assert_eq!(c, before);
    }

    #[test]
    fn rotation_is_pygames() {
        assert_eq!(rotate_rad((1.0, 2.0), 0.0), (1.0, 2.0));
        assert_eq!(rotate_rad((1.0, 2.0), std::f64::consts::FRAC_PI_2), (-2.0, 1.0));
        assert_eq!(rotate_rad((1.0, 2.0), -std::f64::consts::PI), (-1.0, -2.0));
        let (x, y) = rotate_rad((1.0, 0.0), 0.5);
        assert_eq!((x, y), (0.5f64.cos(), 0.5f64.sin()));
    }

    #[test]
    fn rect_outline_is_one_pixel_inside_and_thin_rects_fill() {
        let mut c = Canvas::new(8, 8);
        draw_rect_outline(&mut c, 1, 1, 5, 4, RED);
        assert_eq!(painted(&c, Rgb::BLACK).len(), 2 * 5 + 2 * 2);
        assert_eq!(c.pixel(3, 2), Some(Rgb::BLACK));
        let mut c = Canvas::new(8, 8);
        draw_rect_outline(&mut c, 1, 1, 2, 4, RED);
        assert_eq!(painted(&c, Rgb::BLACK).len(), 8);
    }
}
