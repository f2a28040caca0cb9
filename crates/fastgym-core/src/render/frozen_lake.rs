//! FrozenLake's picture: the lake's tiles (ice, some of it cracked, holes of open water,
//! the start marked `S`, the goal `G` with a flag), a grid line round each tile, and the
//! agent, unless it has fallen into a hole.
//!
//! The layout is Gymnasium 1.4's: a picture `min(64 * ncol, 512)` by `min(64 * nrow, 512)`
//! pixels, tiles `width / ncol` by `height / nrow` (what is left over stays black), tile
//! pictures stretched to the tile, the agent, flag and letters scaled by `min(tile) / 64`
//! and placed where Gymnasium places its sprites, the same tiles cracked. The drawings are
//! fastgym's own, in code; the agent, flag and letters are shared with CliffWalking.

use super::canvas::{Canvas, Edges, FillRule, Point, Rgb};
use super::font::{bold_text_width, draw_text_bold};
use crate::envs::frozen_lake::{Map, Tile};

/// The side of a tile in the art, and of a tile on screen when the map is small enough.
pub const ART_CELL: usize = 64;
/// The largest picture side: larger maps get smaller tiles.
pub const MAX_SIDE: usize = 512;

/// Ice, its shaded top and left edges, and the cracks on some of it.
pub const ICE: Rgb = Rgb(198, 224, 242);
pub const ICE_SHADE: Rgb = Rgb(174, 205, 230);
pub const ICE_CRACK: Rgb = Rgb(184, 212, 236);
/// The grid line round each tile (Gymnasium's colour).
pub const GRID_LINE: Rgb = Rgb(180, 200, 230);
/// A hole: open water, its shadowed far rim and ripples.
pub const WATER: Rgb = Rgb(92, 138, 190);
pub const WATER_RIM: Rgb = Rgb(70, 112, 164);
pub const RIPPLE: Rgb = Rgb(130, 170, 214);
/// The sprites' ink, the agent's face and the flag.
pub const INK: Rgb = Rgb(56, 58, 70);
pub const FACE: Rgb = Rgb(208, 210, 216);
pub const FLAG_RED: Rgb = Rgb(202, 102, 92);

/// Width of the ice's shaded edges, in art pixels.
const ICE_SHADE_WIDTH: f64 = 4.0;
/// A hole's water, in art pixels of its tile: inset, corner radius, rim depth.
const HOLE_INSET: f64 = 8.0;
const HOLE_RADIUS: f64 = 10.0;
const HOLE_RIM: f64 = 4.0;
/// Which frozen tiles are cracked, and how: Gymnasium cracks tile `(x, y)` with its
/// first or second crack picture when `(3x + 5y) % 7` is 0 or 1.
const CRACK_X: usize = 3;
const CRACK_Y: usize = 5;
const CRACK_PERIOD: usize = 7;
/// Sprite sizes in art pixels (Gymnasium's sprite boxes): agent, flag, letter.
pub const AGENT_SIZE: (f64, f64) = (40.0, 36.0);
pub const FLAG_SIZE: (f64, f64) = (24.0, 32.0);
pub const LETTER_SIZE: (f64, f64) = (12.0, 20.0);
/// The letters' inset from the tile's corner, and the flag's lift above its bottom, as
/// fractions of the tile.
const LETTER_MARGIN: f64 = 0.06;
const FLAG_LIFT: f64 = 0.12;

/// Draws in art pixels: `(u, v)` in the art is `(x + u * sx, y + v * sy)` on the canvas.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Pen {
    pub x: f64,
    pub y: f64,
    pub sx: f64,
    pub sy: f64,
}

impl Pen {
    pub fn at(&self, (u, v): Point) -> Point {
        (self.x + u * self.sx, self.y + v * self.sy)
    }

    /// A rectangle with its edges rounded to whole pixels, so pixel art stays crisp.
    pub fn rect(&self, c: &mut Canvas, u: f64, v: f64, w: f64, h: f64, color: Rgb) {
        let (x0, y0) = self.at((u, v));
        let (x1, y1) = self.at((u + w, v + h));
        let (x0, y0, x1, y1) = (x0.round(), y0.round(), x1.round(), y1.round());
        c.fill_rect(x0 as i64, y0 as i64, (x1 - x0) as i64, (y1 - y0) as i64, color);
    }

    #[allow(clippy::too_many_arguments)]
    pub fn rounded(&self, c: &mut Canvas, u: f64, v: f64, w: f64, h: f64, r: f64, color: Rgb) {
        let (x, y) = self.at((u, v));
        c.fill_rounded_rect(x, y, w * self.sx, h * self.sy, r * self.sx.min(self.sy), color, Edges::Smooth);
    }

    pub fn polygon(&self, c: &mut Canvas, points: &[Point], color: Rgb) {
        let pts: Vec<Point> = points.iter().map(|&p| self.at(p)).collect();
        c.fill_polygon(&pts, color, FillRule::NonZero, Edges::Smooth);
    }

    pub fn polyline(&self, c: &mut Canvas, points: &[Point], width: f64, color: Rgb) {
        let pts: Vec<Point> = points.iter().map(|&p| self.at(p)).collect();
        c.polyline(&pts, width * self.sx.min(self.sy), color, Edges::Smooth);
    }
}

/// The walker, in a box of [`AGENT_SIZE`] art pixels from the pen's origin: a hooded round
/// head with two eyes, and two legs.
pub(crate) fn draw_agent(c: &mut Canvas, pen: &Pen) {
    // The figure is 24 art pixels wide, centred in the box.
    let x = (AGENT_SIZE.0 - 24.0) / 2.0;
    pen.rounded(c, x, 0.0, 24.0, 25.0, 8.0, INK);
    pen.rounded(c, x + 3.0, 4.0, 18.0, 17.0, 6.0, FACE);
    pen.rect(c, x + 7.0, 9.0, 3.0, 5.0, INK);
    pen.rect(c, x + 14.0, 9.0, 3.0, 5.0, INK);
    pen.rect(c, x + 4.0, 25.0, 4.0, 11.0, INK);
    pen.rect(c, x + 16.0, 25.0, 4.0, 11.0, INK);
    pen.rect(c, x, 32.0, 4.0, 4.0, INK);
    pen.rect(c, x + 20.0, 32.0, 4.0, 4.0, INK);
}

/// The goal's flag, in a box of [`FLAG_SIZE`]: a pole and a pennant flying right.
pub(crate) fn draw_flag(c: &mut Canvas, pen: &Pen) {
    pen.rect(c, 0.0, 0.0, 4.0, FLAG_SIZE.1, INK);
    pen.polygon(c, &[(4.0, 0.0), (24.0, 3.0), (19.0, 6.5), (24.0, 10.0), (4.0, 13.0)], FLAG_RED);
}

/// `S` or `G` in a box of [`LETTER_SIZE`], in the font at the pen's scale.
pub(crate) fn draw_letter(c: &mut Canvas, pen: &Pen, letter: char) {
    let scale = ((3.0 * pen.sx.min(pen.sy)).round() as usize).max(1);
    let weight = usize::from(scale > 1);
    let text = letter.to_string();
    let w = bold_text_width(&text, scale, weight) as f64;
    let (x, y) = pen.at((LETTER_SIZE.0 / 2.0, 0.0));
    draw_text_bold(c, (x - w / 2.0).round() as i64, y.round() as i64, &text, scale, weight, INK);
}

/// Ice with shaded top and left edges.
fn draw_ice(c: &mut Canvas, pen: &Pen) {
    pen.rect(c, 0.0, 0.0, 64.0, 64.0, ICE);
    pen.rect(c, 0.0, 0.0, 64.0, ICE_SHADE_WIDTH, ICE_SHADE);
    pen.rect(c, 0.0, 0.0, ICE_SHADE_WIDTH, 64.0, ICE_SHADE);
}

/// A hole: water under a shadowed far rim, with two ripples.
fn draw_hole(c: &mut Canvas, pen: &Pen) {
    draw_ice(c, pen);
    let side = 64.0 - 2.0 * HOLE_INSET;
    pen.rounded(c, HOLE_INSET, HOLE_INSET, side, side, HOLE_RADIUS, WATER_RIM);
    pen.rounded(c, HOLE_INSET, HOLE_INSET + HOLE_RIM, side, side - HOLE_RIM, HOLE_RADIUS, WATER);
    pen.polyline(c, &[(17.0, 28.0), (22.0, 26.5), (27.0, 28.0)], 3.0, RIPPLE);
    pen.polyline(c, &[(34.0, 41.0), (39.0, 39.5), (45.0, 41.0)], 3.0, RIPPLE);
}

/// The two crack patterns scratched on frozen tiles.
fn draw_crack(c: &mut Canvas, pen: &Pen, which: usize) {
    let paths: &[&[Point]] = if which == 0 {
        &[&[(14.0, 50.0), (21.0, 45.0), (25.0, 46.0), (32.0, 40.0)], &[(36.0, 52.0), (44.0, 50.0)]]
    } else {
        &[&[(40.0, 16.0), (46.0, 21.0), (45.0, 25.0), (52.0, 30.0)], &[(16.0, 36.0), (22.0, 35.0)]]
    };
    for path in paths {
        pen.polyline(c, path, 3.0, ICE_CRACK);
    }
}

/// The picture's size for a map of `nrow` x `ncol` tiles: `(width, height)`.
pub fn frame_size(nrow: usize, ncol: usize) -> (usize, usize) {
    (ncol.saturating_mul(ART_CELL).min(MAX_SIDE), nrow.saturating_mul(ART_CELL).min(MAX_SIDE))
}

/// The lake with the agent on state `agent` (not drawn when it is in a hole or off the map).
pub fn frozen_lake_frame(map: &Map, agent: usize) -> Canvas {
    let (nrow, ncol) = (map.nrow(), map.ncol());
    let (width, height) = frame_size(nrow, ncol);
    let mut canvas = Canvas::new(width, height);
    let (cw, ch) = (width / ncol, height / nrow);
    if cw == 0 || ch == 0 {
        return canvas;
    }
    let tile_pen = |row: usize, col: usize| Pen {
        x: (col * cw) as f64,
        y: (row * ch) as f64,
        sx: cw as f64 / ART_CELL as f64,
        sy: ch as f64 / ART_CELL as f64,
    };
    // Sprites keep their proportions: scaled by the shorter side of a tile.
    let s = cw.min(ch) as f64 / ART_CELL as f64;
    let sprite_size = |(w, h): (f64, f64)| (((w * s).round()).max(1.0), ((h * s).round()).max(1.0));
    let sprite_pen = |x: f64, y: f64, size: (f64, f64), art: (f64, f64)| Pen {
        x: x.floor(),
        y: y.floor(),
        sx: size.0 / art.0,
        sy: size.1 / art.1,
    };
    let margin = (cw as f64 * LETTER_MARGIN).round();
    let letter = |c: &mut Canvas, row: usize, col: usize, ch_: char| {
        let size = sprite_size(LETTER_SIZE);
        let pen = sprite_pen((col * cw) as f64 + margin, (row * ch) as f64 + margin, size, LETTER_SIZE);
        draw_letter(c, &pen, ch_);
    };
    for row in 0..nrow {
        for col in 0..ncol {
            let pen = tile_pen(row, col);
            match map.tile(row, col) {
                Tile::Hole => draw_hole(&mut canvas, &pen),
                tile => {
                    draw_ice(&mut canvas, &pen);
                    match tile {
                        Tile::Frozen => {
                            let crack = (col * CRACK_X + row * CRACK_Y) % CRACK_PERIOD;
                            if crack < 2 {
                                draw_crack(&mut canvas, &pen, crack);
                            }
                        }
                        Tile::Start => letter(&mut canvas, row, col, 'S'),
                        _ => {
                            let size = sprite_size(FLAG_SIZE);
                            let x = (col * cw) as f64 + (cw as f64 - size.0) / 2.0;
                            let y = (row * ch) as f64 + ch as f64 - size.1 - (ch as f64 * FLAG_LIFT).round();
                            draw_flag(&mut canvas, &sprite_pen(x, y, size, FLAG_SIZE));
                            letter(&mut canvas, row, col, 'G');
                        }
                    }
                }
            }
            outline(&mut canvas, (col * cw) as i64, (row * ch) as i64, cw as i64, ch as i64, GRID_LINE);
        }
    }
    if agent < map.n_states() {
        let (row, col) = (agent / ncol, agent % ncol);
        if map.tile(row, col) != Tile::Hole {
            let size = sprite_size(AGENT_SIZE);
            let x = (col * cw) as f64 + (cw as f64 - size.0) / 2.0;
            let y = (row * ch) as f64 + (ch as f64 - size.1) / 2.0;
            draw_agent(&mut canvas, &sprite_pen(x, y, size, AGENT_SIZE));
        }
    }
    canvas
}

/// A one-pixel outline just inside the rectangle, as `pygame.draw.rect(..., width=1)`.
fn outline(c: &mut Canvas, x: i64, y: i64, w: i64, h: i64, color: Rgb) {
    c.fill_rect(x, y, w, 1, color);
    c.fill_rect(x, y + h - 1, w, 1, color);
    c.fill_rect(x, y, 1, h, color);
    c.fill_rect(x + w - 1, y, 1, h, color);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::envs::frozen_lake::{MAP_4X4, MAP_8X8};

    #[test]
    fn sizes_are_gymnasiums() {
        assert_eq!(frame_size(4, 4), (256, 256));
        assert_eq!(frame_size(8, 8), (512, 512));
        assert_eq!(frame_size(10, 3), (192, 512));
        let c = frozen_lake_frame(&Map::parse(&MAP_8X8).unwrap(), 0);
        assert_eq!((c.width, c.height, c.pixels.len()), (512, 512, 512 * 512 * 3));
    }

    #[test]
    fn the_agent_shows_on_ice_but_not_in_a_hole() {
        let map = Map::parse(&MAP_4X4).unwrap();
        let empty = frozen_lake_frame(&map, usize::MAX);
        let on_ice = frozen_lake_frame(&map, 1);
        assert_ne!(empty, on_ice);
        assert_eq!(frozen_lake_frame(&map, 5), empty);
        // The agent is drawn in its own tile only.
        for y in 0..256 {
            for x in 0..256 {
                if !(64..128).contains(&x) || y >= 64 {
                    assert_eq!(empty.pixel(x, y), on_ice.pixel(x, y));
                }
            }
        }
    }

    #[test]
    fn odd_sizes_leave_black_and_huge_maps_do_not_panic() {
        let rows: Vec<String> =
            (0..10).map(|r| if r == 0 { "SFFFFFFFFF".into() } else { "FFFFFFFFFG".into() }).collect();
        let c = frozen_lake_frame(&Map::parse(&rows).unwrap(), 0);
        assert_eq!(c.pixel(511, 511), Some(Rgb::BLACK));
        assert_eq!(c.pixel(509, 509), Some(GRID_LINE));
        let wide = vec![format!("S{}G", "F".repeat(600))];
        let c = frozen_lake_frame(&Map::parse(&wide).unwrap(), 3);
        assert_eq!((c.width, c.height), (512, 64));
    }
}
