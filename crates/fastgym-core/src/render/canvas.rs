//! An RGB frame buffer and the shapes the environments draw on it.
//!
//! Coordinates are in pixels with the origin at the top-left corner and y pointing down;
//! pixel `(i, j)` is the unit square `[i, i + 1) x [j, j + 1)`, so its centre is at
//! `(i + 0.5, j + 0.5)`. Gymnasium's classic-control scenes are drawn with y pointing up
//! and flipped at the end: draw them the same way and call [`Canvas::flip_vertical`].
//!
//! Every shape is clipped to the canvas. Coordinates far outside it are fine, and a shape
//! with a NaN or infinite coordinate draws nothing; nothing here panics on its inputs.
//!
//! Shapes are drawn with hard edges or, with [`Edges::Smooth`], with anti-aliased ones: each
//! edge pixel is blended with the colour in proportion to the part of it the shape covers.
//! A hard-edged shape fills exactly the pixels whose centres lie inside it.

/// An RGB colour.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub struct Rgb(pub u8, pub u8, pub u8);

impl Rgb {
    pub const BLACK: Rgb = Rgb(0, 0, 0);
    pub const WHITE: Rgb = Rgb(255, 255, 255);

    /// This colour mixed with `other`: `t = 0` gives `self`, `t = 1` gives `other`.
    pub fn mix(self, other: Rgb, t: f64) -> Rgb {
        let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
        let m = |a: u8, b: u8| (a as f64 + (b as f64 - a as f64) * t).round() as u8;
        Rgb(m(self.0, other.0), m(self.1, other.1), m(self.2, other.2))
    }
}

/// A point `(x, y)` in pixels.
pub type Point = (f64, f64);

/// Which points a self-overlapping polygon (or a set of contours) covers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum FillRule {
    /// Points around which the outline winds a nonzero number of times: overlaps are filled.
    #[default]
    NonZero,
    /// Points that a ray to infinity crosses the outline an odd number of times: overlaps
    /// cancel out, so an inner contour cuts a hole whichever way it runs.
    EvenOdd,
}

/// Whether a shape's edges are hard or anti-aliased.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Edges {
    /// Fill the pixels whose centres are inside the shape, leave the rest.
    Hard,
    /// Blend each pixel in proportion to how much of it the shape covers.
    #[default]
    Smooth,
}

/// Coordinates are clamped to this many pixels from the origin before any arithmetic, so
/// that huge (but finite) values cannot overflow into infinities. Nothing visible changes
/// for any canvas smaller than about a million pixels a side.
const COORD_LIMIT: f64 = 1.0e9;
/// Sub-scanlines per pixel row for anti-aliased polygons (a power of two, so that a fully
/// covered pixel sums to exactly one). Horizontal coverage is computed exactly.
const AA_SUBSCANLINES: usize = 8;
/// Sub-samples per axis for the anti-aliased rim of a circle.
const CIRCLE_SUBSAMPLES: usize = 4;
/// The largest distance, in pixels, between a curve and the polygon that stands in for it.
const CURVE_TOLERANCE: f64 = 0.02;

/// An RGB frame buffer: `height` rows of `width` pixels, 3 bytes (R, G, B) each, top row
/// first. `pixels` is exactly what a NumPy array of shape `(height, width, 3)` holds.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Canvas {
    pub width: usize,
    pub height: usize,
    pub pixels: Vec<u8>,
}

impl Canvas {
    /// A black canvas.
    pub fn new(width: usize, height: usize) -> Canvas {
        Canvas { width, height, pixels: vec![0; width * height * 3] }
    }

    /// A canvas filled with `color`.
    pub fn filled(width: usize, height: usize, color: Rgb) -> Canvas {
        let mut canvas = Canvas::new(width, height);
        canvas.fill(color);
        canvas
    }

    /// The colour of pixel `(x, y)`, or `None` outside the canvas.
    pub fn pixel(&self, x: usize, y: usize) -> Option<Rgb> {
        if x >= self.width || y >= self.height {
            return None;
        }
        let i = (y * self.width + x) * 3;
        Some(Rgb(self.pixels[i], self.pixels[i + 1], self.pixels[i + 2]))
    }

    /// Sets pixel `(x, y)`; does nothing outside the canvas.
    pub fn set_pixel(&mut self, x: i64, y: i64, color: Rgb) {
        if x < 0 || y < 0 || x as u64 >= self.width as u64 || y as u64 >= self.height as u64 {
            return;
        }
        let i = (y as usize * self.width + x as usize) * 3;
        self.pixels[i..i + 3].copy_from_slice(&[color.0, color.1, color.2]);
    }

    /// Blends `color` into pixel `(x, y)` with opacity `alpha` (clamped to `0..=1`).
    pub fn blend_pixel(&mut self, x: i64, y: i64, color: Rgb, alpha: f64) {
        if x < 0 || y < 0 || x as u64 >= self.width as u64 || y as u64 >= self.height as u64 {
            return;
        }
        let i = (y as usize * self.width + x as usize) * 3;
        blend_at(&mut self.pixels[i..i + 3], color, alpha);
    }

    /// Every pixel's colour, top row first.
    pub fn iter_pixels(&self) -> impl Iterator<Item = Rgb> + '_ {
        self.pixels.chunks_exact(3).map(|p| Rgb(p[0], p[1], p[2]))
    }

    /// Fills the whole canvas with `color`.
    pub fn fill(&mut self, color: Rgb) {
        self.fill_below(0, color);
    }

    /// Fills the rows from `top` down with `color`.
    pub fn fill_below(&mut self, top: usize, color: Rgb) {
        let row = self.width * 3;
        if row == 0 || top >= self.height {
            return;
        }
        // One row pixel by pixel, then the others copied from it.
        let pixels = &mut self.pixels[top * row..];
        for p in pixels[..row].chunks_exact_mut(3) {
            p.copy_from_slice(&[color.0, color.1, color.2]);
        }
        let (first, rest) = pixels.split_at_mut(row);
        for r in rest.chunks_exact_mut(row) {
            r.copy_from_slice(first);
        }
    }

    /// Fills the `w` x `h` pixels whose top-left pixel is `(x, y)`. Negative sizes draw nothing.
    pub fn fill_rect(&mut self, x: i64, y: i64, w: i64, h: i64, color: Rgb) {
        let x0 = x.clamp(0, self.width as i64) as usize;
        let y0 = y.clamp(0, self.height as i64) as usize;
        let x1 = x.saturating_add(w.max(0)).clamp(0, self.width as i64) as usize;
        let y1 = y.saturating_add(h.max(0)).clamp(0, self.height as i64) as usize;
        for row in y0..y1 {
            self.fill_span(row, x0, x1, color);
        }
    }

    /// Sets the pixels `x0..x1` of row `y` (all on the canvas: panics otherwise).
    pub fn fill_span(&mut self, y: usize, x0: usize, x1: usize, color: Rgb) {
        if x1 <= x0 {
            return;
        }
        assert!(y < self.height && x1 <= self.width, "fill_span: off the canvas");
        let start = (y * self.width + x0) * 3;
        let span = &mut self.pixels[start..start + (x1 - x0) * 3];
        // Eight pixels at a time (24 bytes, a whole number of words), then the rest.
        let mut block = [0u8; 24];
        for p in block.chunks_exact_mut(3) {
            p.copy_from_slice(&[color.0, color.1, color.2]);
        }
        let mut blocks = span.chunks_exact_mut(24);
        for b in &mut blocks {
            b.copy_from_slice(&block);
        }
        let rest = blocks.into_remainder();
        let n = rest.len();
        rest.copy_from_slice(&block[..n]);
    }

    /// Fills the rectangle `[x, x + w) x [y, y + h)` with its corners rounded to `radius`
    /// (at most half the shorter side). With integer coordinates the straight sides cover
    /// whole pixels, so only the corners are blended.
    #[allow(clippy::too_many_arguments)]
    pub fn fill_rounded_rect(&mut self, x: f64, y: f64, w: f64, h: f64, radius: f64, color: Rgb, edges: Edges) {
        if !(w > 0.0 && h > 0.0) {
            return;
        }
        let outline = rounded_rect_outline(x, y, w, h, radius);
        self.fill_polygon(&outline, color, FillRule::NonZero, edges);
    }

    /// Fills the disc of radius `r` centred at `(cx, cy)`.
    pub fn fill_circle(&mut self, cx: f64, cy: f64, r: f64, color: Rgb, edges: Edges) {
        if !(cx.is_finite() && cy.is_finite() && r.is_finite() && r > 0.0) {
            return;
        }
        let (w, h) = (self.width as f64, self.height as f64);
        let y0 = (cy - r - 1.0).floor().clamp(0.0, h) as usize;
        let y1 = (cy + r + 1.0).ceil().clamp(0.0, h) as usize;
        let x0 = (cx - r - 1.0).floor().clamp(0.0, w) as usize;
        let x1 = (cx + r + 1.0).ceil().clamp(0.0, w) as usize;
        let r2 = r * r;
        // Pixels whose centres are this far inside (outside) the rim are wholly in (out).
        let inner = (r - std::f64::consts::FRAC_1_SQRT_2).max(0.0);
        let outer = r + std::f64::consts::FRAC_1_SQRT_2;
        for j in y0..y1 {
            let py = j as f64 + 0.5 - cy;
            for i in x0..x1 {
                let px = i as f64 + 0.5 - cx;
                let d2 = px * px + py * py;
                let alpha = match edges {
                    Edges::Hard => (d2 <= r2) as u8 as f64,
                    Edges::Smooth if d2 <= inner * inner => 1.0,
                    Edges::Smooth if d2 >= outer * outer => 0.0,
                    Edges::Smooth => {
                        let n = CIRCLE_SUBSAMPLES;
                        let mut hits = 0;
                        for sy in 0..n {
                            let qy = j as f64 + (sy as f64 + 0.5) / n as f64 - cy;
                            for sx in 0..n {
                                let qx = i as f64 + (sx as f64 + 0.5) / n as f64 - cx;
                                hits += (qx * qx + qy * qy <= r2) as usize;
                            }
                        }
                        hits as f64 / (n * n) as f64
                    }
                };
                if alpha > 0.0 {
                    let k = (j * self.width + i) * 3;
                    blend_at(&mut self.pixels[k..k + 3], color, alpha);
                }
            }
        }
    }

    /// Fills a polygon (convex or not, self-intersecting or not) given by its vertices; the
    /// last vertex joins the first.
    pub fn fill_polygon(&mut self, points: &[Point], color: Rgb, rule: FillRule, edges: Edges) {
        self.fill_contours(&[points], color, rule, edges);
    }

    /// Fills several closed contours as one shape, so that overlaps are blended once and
    /// an inner contour can cut a hole (with [`FillRule::EvenOdd`], or with
    /// [`FillRule::NonZero`] when it runs the other way round).
    pub fn fill_contours(&mut self, contours: &[&[Point]], color: Rgb, rule: FillRule, edges: Edges) {
        if contours.iter().any(|c| c.iter().any(|&(x, y)| !(x.is_finite() && y.is_finite()))) {
            return;
        }
        let mut edge_list = Vec::new();
        for contour in contours {
            let n = contour.len();
            if n < 3 {
                continue;
            }
            for k in 0..n {
                let a = clamp_point(contour[k]);
                let b = clamp_point(contour[(k + 1) % n]);
                if a.1 != b.1 {
                    edge_list.push(Edge::new(a, b));
                }
            }
        }
        rasterize(self, &mut edge_list, color, rule, edges);
    }

    /// Fills the union of several closed contours, whichever way each runs round: they are
    /// turned to run the same way and filled with [`FillRule::NonZero`], so the union is
    /// blended once (no darker seams where parts overlap).
    pub fn fill_union(&mut self, parts: &[&[Point]], color: Rgb, edges: Edges) {
        let turned: Vec<Vec<Point>> = parts
            .iter()
            .map(|p| {
                let mut p = p.to_vec();
                if signed_area(&p) < 0.0 {
                    p.reverse();
                }
                p
            })
            .collect();
        let refs: Vec<&[Point]> = turned.iter().map(|p| p.as_slice()).collect();
        self.fill_contours(&refs, color, FillRule::NonZero, edges);
    }

    /// Draws the segment from `a` to `b`, `width` pixels thick, with flat ends.
    pub fn line(&mut self, a: Point, b: Point, width: f64, color: Rgb, edges: Edges) {
        self.polyline(&[a, b], width, color, edges);
    }

    /// Draws connected segments through `points`, `width` pixels thick, with round joins
    /// and flat ends. The whole line is filled as one shape, so overlapping segments are
    /// not blended twice.
    pub fn polyline(&mut self, points: &[Point], width: f64, color: Rgb, edges: Edges) {
        if !(width.is_finite() && width > 0.0) {
            return;
        }
        let half = width / 2.0;
        let mut parts: Vec<Vec<Point>> = Vec::new();
        for pair in points.windows(2) {
            // Clamped to half the limit, so that the quad's corners are not clamped again.
            let (a, b) = (clamp_point_to(pair[0], COORD_LIMIT / 2.0), clamp_point_to(pair[1], COORD_LIMIT / 2.0));
            let (dx, dy) = (b.0 - a.0, b.1 - a.1);
            let len = (dx * dx + dy * dy).sqrt();
            if !(len > 0.0 && len.is_finite()) {
                continue;
            }
            let (nx, ny) = (-dy / len * half, dx / len * half);
            parts.push(vec![(a.0 + nx, a.1 + ny), (b.0 + nx, b.1 + ny), (b.0 - nx, b.1 - ny), (a.0 - nx, a.1 - ny)]);
        }
        if parts.is_empty() {
            return;
        }
        for joint in points.iter().skip(1).take(points.len().saturating_sub(2)) {
            let (x, y) = clamp_point_to(*joint, COORD_LIMIT / 2.0);
            parts.push(circle_outline(x, y, half));
        }
        let refs: Vec<&[Point]> = parts.iter().map(|p| p.as_slice()).collect();
        self.fill_union(&refs, color, edges);
    }

    /// Turns the picture upside down (row 0 becomes the last row), as Gymnasium does after
    /// drawing with y pointing up.
    pub fn flip_vertical(&mut self) {
        let row = self.width * 3;
        for j in 0..self.height / 2 {
            let (top, bottom) = self.pixels.split_at_mut((self.height - 1 - j) * row);
            top[j * row..(j + 1) * row].swap_with_slice(&mut bottom[..row]);
        }
    }
}

/// The outline of a rectangle with rounded corners, clockwise on screen.
pub fn rounded_rect_outline(x: f64, y: f64, w: f64, h: f64, radius: f64) -> Vec<Point> {
    let r = if radius.is_nan() { 0.0 } else { radius.clamp(0.0, w.min(h) / 2.0) };
    if r == 0.0 {
        return vec![(x, y), (x + w, y), (x + w, y + h), (x, y + h)];
    }
    let steps = arc_segments(r).div_ceil(4).max(2);
    let corners =
        [(x + w - r, y + r, -90.0f64), (x + w - r, y + h - r, 0.0), (x + r, y + h - r, 90.0), (x + r, y + r, 180.0)];
    let mut out = Vec::with_capacity(4 * (steps + 1));
    for (cx, cy, start) in corners {
        for k in 0..=steps {
            let a = (start + 90.0 * k as f64 / steps as f64).to_radians();
            out.push((cx + r * a.cos(), cy + r * a.sin()));
        }
    }
    out
}

/// A polygon standing in for the circle of radius `r` about `(cx, cy)`, clockwise on screen.
pub fn circle_outline(cx: f64, cy: f64, r: f64) -> Vec<Point> {
    let n = arc_segments(r);
    (0..n)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / n as f64;
            (cx + r * a.cos(), cy + r * a.sin())
        })
        .collect()
}

/// How many segments a full circle of radius `r` needs to stay within [`CURVE_TOLERANCE`].
fn arc_segments(r: f64) -> usize {
    if r.is_nan() || r <= CURVE_TOLERANCE {
        return 8;
    }
    let step = 2.0 * (1.0 - CURVE_TOLERANCE / r).acos();
    ((std::f64::consts::TAU / step).ceil() as usize).clamp(8, 512)
}

/// Twice the signed area of a polygon (positive when clockwise on screen, y down).
fn signed_area(points: &[Point]) -> f64 {
    let n = points.len();
    (0..n)
        .map(|k| {
            let (a, b) = (points[k], points[(k + 1) % n]);
            a.0 * b.1 - b.0 * a.1
        })
        .sum()
}

fn clamp_point(p: Point) -> Point {
    clamp_point_to(p, COORD_LIMIT)
}

fn clamp_point_to((x, y): Point, limit: f64) -> Point {
    let c = |v: f64| if v.is_nan() { v } else { v.clamp(-limit, limit) };
    (c(x), c(y))
}

fn blend_at(px: &mut [u8], color: Rgb, alpha: f64) {
    if alpha.is_nan() || alpha <= 0.0 {
        return;
    }
    if alpha >= 1.0 {
        px.copy_from_slice(&[color.0, color.1, color.2]);
        return;
    }
    for (dst, src) in px.iter_mut().zip([color.0, color.1, color.2]) {
        *dst = (*dst as f64 + (src as f64 - *dst as f64) * alpha).round() as u8;
    }
}

/// A non-horizontal polygon edge, stored top to bottom with the way it originally ran.
#[derive(Clone, Copy, Debug)]
struct Edge {
    x0: f64,
    y0: f64,
    y1: f64,
    /// dx / dy.
    slope: f64,
    /// +1 if the edge runs downwards, -1 if upwards.
    winding: i32,
}

impl Edge {
    fn new(a: Point, b: Point) -> Edge {
        let (top, bottom, winding) = if a.1 < b.1 { (a, b, 1) } else { (b, a, -1) };
        Edge { x0: top.0, y0: top.1, y1: bottom.1, slope: (bottom.0 - top.0) / (bottom.1 - top.1), winding }
    }

    /// Where the edge crosses the horizontal line at `y` (which must be in `[y0, y1)`).
    fn x_at(&self, y: f64) -> f64 {
        self.x0 + (y - self.y0) * self.slope
    }
}

/// Scanline fill of `edges`. For each pixel row, crossings of each (sub-)scanline with the
/// edges are sorted and walked to find the covered spans. Hard edges sample one scanline at
/// the pixel centres; smooth edges sample [`AA_SUBSCANLINES`] of them and give each span
/// its exact horizontal coverage, accumulated per pixel and blended once.
fn rasterize(canvas: &mut Canvas, edges: &mut [Edge], color: Rgb, rule: FillRule, mode: Edges) {
    if edges.is_empty() || canvas.width == 0 || canvas.height == 0 {
        return;
    }
    let top = edges.iter().map(|e| e.y0).fold(f64::INFINITY, f64::min);
    let bottom = edges.iter().map(|e| e.y1).fold(f64::NEG_INFINITY, f64::max);
    let h = canvas.height as f64;
    let w = canvas.width;
    let row0 = top.floor().clamp(0.0, h) as usize;
    let row1 = bottom.ceil().clamp(0.0, h) as usize;
    // Coverage of each pixel of the row: `cover` holds partial (end-of-span) amounts and
    // `run` a difference array of whole-pixel runs, summed when the row is blended.
    let mut cover = vec![0.0f32; w + 1];
    let mut run = vec![0.0f32; w + 1];
    let mut crossings: Vec<(f64, i32)> = Vec::new();
    // The edges that reach into the current row, taken from the edges sorted by their tops.
    edges.sort_unstable_by(|a, b| a.y0.total_cmp(&b.y0));
    let mut next = 0;
    let mut active: Vec<Edge> = Vec::new();
    for row in row0..row1 {
        let (row_top, row_bottom) = (row as f64, row as f64 + 1.0);
        while next < edges.len() && edges[next].y0 < row_bottom {
            active.push(edges[next]);
            next += 1;
        }
        active.retain(|e| e.y1 > row_top);
        if active.is_empty() {
            continue;
        }
        // Where every edge crossing the row is vertical and runs through all of it, every
        // sub-scanline would see the same spans: one at the row's middle is exact.
        let uniform = active.iter().all(|e| e.slope == 0.0 && e.y0 <= row_top && e.y1 >= row_bottom);
        let subs = if mode == Edges::Hard || uniform { 1 } else { AA_SUBSCANLINES };
        let weight = 1.0 / subs as f32;
        let (mut lo, mut hi) = (w, 0usize);
        for sub in 0..subs {
            let y = row_top + (sub as f64 + 0.5) / subs as f64;
            crossings.clear();
            for e in &active {
                if e.y0 <= y && y < e.y1 {
                    let x = e.x_at(y);
                    if x.is_finite() {
                        crossings.push((x.clamp(-1.0, w as f64 + 1.0), e.winding));
                    }
                }
            }
            crossings.sort_by(|a, b| a.0.total_cmp(&b.0));
            let mut winding = 0;
            let mut span_start = 0.0;
            for &(x, dir) in &crossings {
                let was_inside = inside(winding, rule);
                winding += dir;
                let is_inside = inside(winding, rule);
                if !was_inside && is_inside {
                    span_start = x;
                } else if was_inside && !is_inside {
                    let (a, b) = (span_start.max(0.0), x.min(w as f64));
                    if b <= a {
                        continue;
                    }
                    match mode {
                        Edges::Hard => {
                            // Pixels whose centres lie in [a, b).
                            let i0 = (a - 0.5).ceil().max(0.0) as usize;
                            let i1 = ((b - 0.5).ceil().max(0.0) as usize).min(w);
                            if i0 < i1 {
                                run[i0] += 1.0;
                                run[i1] -= 1.0;
                                lo = lo.min(i0);
                                hi = hi.max(i1);
                            }
                        }
                        Edges::Smooth => {
                            let (ia, ib) = (a.floor() as usize, (b.floor() as usize).min(w));
                            if ia == ib {
                                cover[ia] += (b - a) as f32 * weight;
                            } else {
                                cover[ia] += (ia as f64 + 1.0 - a) as f32 * weight;
                                run[ia + 1] += weight;
                                run[ib] -= weight;
                                cover[ib] += (b - ib as f64) as f32 * weight;
                            }
                            lo = lo.min(ia);
                            hi = hi.max((ib + 1).min(w));
                        }
                    }
                }
            }
        }
        let mut acc = 0.0f32;
        let base = row * w * 3;
        for i in lo..hi.max(lo) {
            acc += run[i];
            let alpha = (acc + cover[i]).min(1.0);
            // Sub-pixel slivers below half a 256th cannot change a byte: skip them.
            if alpha > 1.0 / 512.0 {
                let alpha = if alpha > 1.0 - 1.0 / 512.0 { 1.0 } else { alpha as f64 };
                blend_at(&mut canvas.pixels[base + i * 3..base + i * 3 + 3], color, alpha);
            }
            run[i] = 0.0;
            cover[i] = 0.0;
        }
        if hi <= w {
            run[hi] = 0.0;
            cover[hi] = 0.0;
        }
    }
}

fn inside(winding: i32, rule: FillRule) -> bool {
    match rule {
        FillRule::NonZero => winding != 0,
        FillRule::EvenOdd => winding % 2 != 0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const RED: Rgb = Rgb(255, 0, 0);

    fn count(c: &Canvas, color: Rgb) -> usize {
        c.iter_pixels().filter(|&p| p == color).count()
    }

    /// The summed opacity of a colour drawn over black, in pixels.
    fn coverage(c: &Canvas) -> f64 {
        c.iter_pixels().map(|p| p.0 as f64 / 255.0).sum()
    }

    fn painted(c: &Canvas) -> Vec<(usize, usize)> {
        let mut out = Vec::new();
        for y in 0..c.height {
            for x in 0..c.width {
                if c.pixel(x, y) != Some(Rgb::BLACK) {
                    out.push((x, y));
                }
            }
        }
        out
    }

    #[test]
    fn fill_rect_covers_exactly_its_pixels() {
        let mut c = Canvas::new(8, 6);
        c.fill_rect(2, 1, 3, 2, RED);
        let expected: Vec<_> = (1..3).flat_map(|y| (2..5).map(move |x| (x, y))).collect();
        assert_eq!(painted(&c), expected);
    }

    #[test]
    fn fill_rect_clips_and_ignores_bad_sizes() {
        let mut c = Canvas::new(4, 4);
        c.fill_rect(-10, -10, 12, 11, RED);
        assert_eq!(painted(&c), vec![(0, 0), (1, 0)]);
        c.fill_rect(i64::MAX, i64::MIN, i64::MAX, i64::MAX, RED);
        c.fill_rect(1, 1, -5, 3, RED);
        assert_eq!(count(&c, RED), 2);
        c.fill_rect(i64::MIN, i64::MIN, i64::MAX, i64::MAX, RED);
        assert_eq!(count(&c, RED), 2);
        c.fill_rect(-5, -5, i64::MAX, i64::MAX, RED);
        assert_eq!(count(&c, RED), 16);
    }

    #[test]
    fn integer_polygon_matches_rect_with_either_edges() {
        for edges in [Edges::Hard, Edges::Smooth] {
            let mut c = Canvas::new(8, 6);
            c.fill_polygon(&[(2.0, 1.0), (5.0, 1.0), (5.0, 3.0), (2.0, 3.0)], RED, FillRule::NonZero, edges);
            let mut r = Canvas::new(8, 6);
            r.fill_rect(2, 1, 3, 2, RED);
            assert_eq!(c, r, "{edges:?}");
        }
    }

    #[test]
    fn hard_polygon_fills_pixels_by_centre() {
        // A right triangle with legs of 4 holds the centres (x + .5, y + .5) with x + y + 1 < 4.
        let mut c = Canvas::new(5, 5);
        c.fill_polygon(&[(0.0, 0.0), (4.0, 0.0), (0.0, 4.0)], RED, FillRule::NonZero, Edges::Hard);
        let expected: Vec<_> =
            (0..5).flat_map(|y| (0..5).map(move |x| (x, y))).filter(|&(x, y)| (x + y) as f64 + 1.0 < 4.0).collect();
        assert_eq!(painted(&c), expected);
    }

    #[test]
    fn smooth_triangle_coverage_is_its_area() {
        let mut c = Canvas::new(20, 20);
        c.fill_polygon(&[(1.3, 2.1), (17.7, 4.9), (6.2, 18.4)], RED, FillRule::NonZero, Edges::Smooth);
        let area = 0.5 * ((17.7f64 - 1.3) * (18.4 - 2.1) - (6.2 - 1.3) * (4.9 - 2.1)).abs();
        assert!((coverage(&c) - area).abs() < 0.01 * area, "{} vs {area}", coverage(&c));
        // Edge pixels are blends, not just on or off.
        assert!(c.iter_pixels().any(|p| p.0 > 0 && p.0 < 255));
    }

    #[test]
    fn circle_area_is_pi_r_squared() {
        for (r, edges) in [(10.0, Edges::Hard), (10.0, Edges::Smooth), (23.4, Edges::Hard), (7.5, Edges::Smooth)] {
            let mut c = Canvas::new(64, 64);
            c.fill_circle(31.3, 30.8, r, RED, edges);
            let area = std::f64::consts::PI * r * r;
            let got = coverage(&c);
            assert!((got - area).abs() < 0.02 * area, "r={r} {edges:?}: {got} vs {area}");
        }
    }

    #[test]
    fn hard_circle_is_symmetric_and_centred() {
        let mut c = Canvas::new(21, 21);
        c.fill_circle(10.5, 10.5, 6.0, RED, Edges::Hard);
        for (x, y) in painted(&c) {
            assert_eq!(c.pixel(20 - x, y), Some(RED));
            assert_eq!(c.pixel(y, x), Some(RED));
        }
        assert_eq!(c.pixel(10, 4), Some(RED));
        assert_eq!(c.pixel(10, 3), Some(Rgb::BLACK));
    }

    #[test]
    fn concave_polygon_leaves_its_notch() {
        // A "U": the notch in the middle stays empty.
        let u = [(0.0, 0.0), (2.0, 0.0), (2.0, 4.0), (4.0, 4.0), (4.0, 0.0), (6.0, 0.0), (6.0, 6.0), (0.0, 6.0)];
        let mut c = Canvas::new(6, 6);
        c.fill_polygon(&u, RED, FillRule::EvenOdd, Edges::Hard);
        assert_eq!(count(&c, RED), 36 - 8);
        assert_eq!(c.pixel(2, 0), Some(Rgb::BLACK));
        assert_eq!(c.pixel(3, 3), Some(Rgb::BLACK));
        assert_eq!(c.pixel(3, 4), Some(RED));
    }

    #[test]
    fn winding_rules_differ_on_overlaps() {
        // A pentagram: its centre is wound twice.
        let star: Vec<Point> = (0..5)
            .map(|k| {
                let a = (k as f64 * 144.0 - 90.0).to_radians();
                (16.0 + 14.0 * a.cos(), 16.0 + 14.0 * a.sin())
            })
            .collect();
        let mut nonzero = Canvas::new(32, 32);
        nonzero.fill_polygon(&star, RED, FillRule::NonZero, Edges::Hard);
        let mut evenodd = Canvas::new(32, 32);
        evenodd.fill_polygon(&star, RED, FillRule::EvenOdd, Edges::Hard);
        assert_eq!(nonzero.pixel(16, 16), Some(RED));
        assert_eq!(evenodd.pixel(16, 16), Some(Rgb::BLACK));
        // The points are filled by both.
        assert_eq!(nonzero.pixel(16, 4), Some(RED));
        assert_eq!(evenodd.pixel(16, 4), Some(RED));
        // Reversing the vertices changes neither.
        let mut reversed_star = star.clone();
        reversed_star.reverse();
        let mut reversed = Canvas::new(32, 32);
        reversed.fill_polygon(&reversed_star, RED, FillRule::NonZero, Edges::Hard);
        assert_eq!(reversed, nonzero);
    }

    #[test]
    fn contours_cut_holes() {
        let outer = [(0.0, 0.0), (8.0, 0.0), (8.0, 8.0), (0.0, 8.0)];
        let inner_same = [(2.0, 2.0), (6.0, 2.0), (6.0, 6.0), (2.0, 6.0)];
        let inner_reversed = [(2.0, 2.0), (2.0, 6.0), (6.0, 6.0), (6.0, 2.0)];
        for (inner, rule, hole) in [
            (&inner_same, FillRule::EvenOdd, true),
            (&inner_same, FillRule::NonZero, false),
            (&inner_reversed, FillRule::NonZero, true),
        ] {
            let mut c = Canvas::new(8, 8);
            c.fill_contours(&[&outer, inner], RED, rule, Edges::Smooth);
            assert_eq!(count(&c, RED), if hole { 48 } else { 64 }, "{rule:?}");
        }
    }

    #[test]
    fn union_ignores_which_way_parts_run() {
        let a = [(0.0, 0.0), (6.0, 0.0), (6.0, 6.0), (0.0, 6.0)];
        let b = [(3.0, 3.0), (3.0, 9.0), (9.0, 9.0), (9.0, 3.0)];
        let mut c = Canvas::new(10, 10);
        c.fill_union(&[&a, &b], RED, Edges::Smooth);
        assert_eq!(count(&c, RED), 36 + 36 - 9);
    }

    #[test]
    fn far_outside_and_nan_coordinates_do_not_panic() {
        let mut c = Canvas::new(16, 16);
        let huge = [(-1e300, -1e300), (1e300, -1e300), (1e300, 1e300), (-1e300, 1e300)];
        for edges in [Edges::Hard, Edges::Smooth] {
            c.fill(Rgb::BLACK);
            c.fill_polygon(&huge, RED, FillRule::NonZero, edges);
            assert_eq!(count(&c, RED), 256, "{edges:?}");
            c.fill(Rgb::BLACK);
            c.fill_polygon(&[(-50.0, -50.0), (-40.0, -50.0), (-45.0, -40.0)], RED, FillRule::NonZero, edges);
            c.fill_polygon(&[(1e9, 5.0), (2e9, 5.0), (2e9, 8.0)], RED, FillRule::NonZero, edges);
            c.fill_polygon(&[(0.0, 0.0), (f64::NAN, 5.0), (5.0, 5.0)], RED, FillRule::NonZero, edges);
            c.fill_polygon(&[(0.0, 0.0), (f64::INFINITY, 5.0), (5.0, 5.0)], RED, FillRule::EvenOdd, edges);
            c.fill_polygon(&[(1.0, 1.0), (3.0, 3.0)], RED, FillRule::NonZero, edges);
            c.fill_circle(f64::NAN, 3.0, 2.0, RED, edges);
            c.fill_circle(3.0, 3.0, f64::INFINITY, RED, edges);
            c.fill_circle(3.0, 3.0, -2.0, RED, edges);
            c.fill_circle(-1e300, 1e300, 1e10, RED, edges);
            c.line((f64::NAN, 0.0), (4.0, 4.0), 2.0, RED, edges);
            c.line((0.0, 0.0), (4.0, 4.0), f64::NAN, RED, edges);
            c.line((3.0, 3.0), (3.0, 3.0), 2.0, RED, edges);
            c.fill_rounded_rect(f64::NAN, 0.0, 4.0, 4.0, 1.0, RED, edges);
            c.fill_rounded_rect(0.0, 0.0, 4.0, 4.0, f64::NAN, Rgb(1, 1, 1), edges);
            assert_eq!(count(&c, RED), 0, "{edges:?}");
            // Drawn as the same diagonal as a line between nearby points.
            c.fill(Rgb::BLACK);
            c.line((-1e300, -1e300), (1e300, 1e300), 3.0, RED, edges);
            let mut near = Canvas::new(16, 16);
            near.line((-100.0, -100.0), (100.0, 100.0), 3.0, RED, edges);
            assert_eq!(c, near, "{edges:?}");
        }
        let mut empty = Canvas::new(0, 0);
        empty.fill_polygon(&huge, RED, FillRule::NonZero, Edges::Smooth);
        empty.fill_circle(0.0, 0.0, 5.0, RED, Edges::Smooth);
        empty.line((0.0, 0.0), (4.0, 4.0), 2.0, RED, Edges::Smooth);
        empty.flip_vertical();
    }

    #[test]
    fn shapes_clip_at_the_borders() {
        let mut c = Canvas::new(10, 10);
        c.fill_circle(0.0, 0.0, 4.0, RED, Edges::Hard);
        let quarter = coverage(&c);
        assert!((quarter - std::f64::consts::PI * 4.0).abs() < 2.0, "{quarter}");
        let mut c = Canvas::new(10, 10);
        c.fill_polygon(&[(-5.0, 8.0), (15.0, 8.0), (15.0, 20.0), (-5.0, 20.0)], RED, FillRule::NonZero, Edges::Smooth);
        assert_eq!(count(&c, RED), 20);
    }

    #[test]
    fn horizontal_line_is_a_rectangle() {
        let mut c = Canvas::new(10, 6);
        c.line((1.0, 3.0), (8.0, 3.0), 2.0, RED, Edges::Smooth);
        let mut r = Canvas::new(10, 6);
        r.fill_rect(1, 2, 7, 2, RED);
        assert_eq!(c, r);
    }

    #[test]
    fn thick_diagonal_line_has_its_area() {
        let mut c = Canvas::new(40, 40);
        c.line((5.0, 5.0), (35.0, 25.0), 3.0, RED, Edges::Smooth);
        let area = 3.0 * (30.0f64.powi(2) + 20.0f64.powi(2)).sqrt();
        assert!((coverage(&c) - area).abs() < 0.01 * area);
    }

    #[test]
    fn polyline_joins_are_blended_once() {
        // A sharp zigzag overlaps itself at every joint: one fill, so no pixel is darker
        // than full coverage would make it, and the joints are round and solid.
        let mut c = Canvas::new(40, 20);
        c.fill(Rgb::WHITE);
        let gray = Rgb(100, 100, 100);
        c.polyline(&[(2.0, 2.0), (12.0, 18.0), (22.0, 2.0), (32.0, 18.0)], 4.0, gray, Edges::Smooth);
        assert!(c.iter_pixels().all(|p| p.0 >= 100));
        assert_eq!(c.pixel(22, 3), Some(gray));
        assert_eq!(c.pixel(12, 17), Some(gray));
    }

    #[test]
    fn rounded_rect_rounds_only_corners() {
        let mut c = Canvas::new(20, 20);
        c.fill_rounded_rect(2.0, 2.0, 16.0, 12.0, 4.0, RED, Edges::Smooth);
        assert_eq!(c.pixel(2, 2), Some(Rgb::BLACK));
        assert_eq!(c.pixel(10, 2), Some(RED));
        assert_eq!(c.pixel(2, 8), Some(RED));
        assert_eq!(c.pixel(17, 13), Some(Rgb::BLACK));
        let area = 16.0 * 12.0 - (4.0 - std::f64::consts::PI) * 16.0;
        assert!((coverage(&c) - area).abs() < 0.6, "{} vs {area}", coverage(&c));
    }

    #[test]
    fn flip_vertical_reverses_rows() {
        for h in [1, 4, 5] {
            let mut c = Canvas::new(3, h);
            c.fill_rect(0, 0, 3, 1, RED);
            c.set_pixel(1, h as i64 - 1, Rgb(0, 9, 0));
            let before = c.clone();
            c.flip_vertical();
            for y in 0..h {
                for x in 0..3 {
                    assert_eq!(c.pixel(x, y), before.pixel(x, h - 1 - y));
                }
            }
            c.flip_vertical();
            assert_eq!(c, before);
        }
    }

    #[test]
    fn smooth_edges_blend_with_the_background() {
        let mut c = Canvas::filled(4, 1, Rgb(0, 0, 200));
        c.fill_polygon(
            &[(0.0, 0.0), (2.5, 0.0), (2.5, 1.0), (0.0, 1.0)],
            Rgb(200, 0, 0),
            FillRule::NonZero,
            Edges::Smooth,
        );
        assert_eq!(c.pixel(1, 0), Some(Rgb(200, 0, 0)));
        assert_eq!(c.pixel(2, 0), Some(Rgb(100, 0, 100)));
        assert_eq!(c.pixel(3, 0), Some(Rgb(0, 0, 200)));
    }
}
