//! Taxi-v4's pictures: Gymnasium's text map with its colour codes ([`taxi_ansi`]), and a
//! pixel-art frame of the grid, the pads, the destination, the passenger and the taxi
//! ([`taxi_frame`]).
//!
//! The frame's layout follows Gymnasium 1.4's (screen size, canvas colour, where the grid,
//! the house, the passenger and each orientation of the taxi sit, the pad and wall
//! colours); the pixel art itself is fastgym's own, drawn here in blocks of
//! [`PIXEL`] x [`PIXEL`] screen pixels, as Gymnasium's art is authored at 4x.

use super::canvas::{Canvas, Rgb};
use super::font::{draw_text, text_height, text_width};
use crate::envs::taxi::{decode, ACTION_NAMES, IN_TAXI, LOCS, LOC_LETTERS, MAP, N_COLS, N_ROWS};

/// The picture's size, Gymnasium's `WINDOW_SIZE`.
pub const SCREEN_WIDTH: usize = 536;
pub const SCREEN_HEIGHT: usize = 456;
pub const CANVAS_COLOR: Rgb = Rgb(250, 250, 246);
/// Top-left corner of the top-left square, and a square's size.
pub const GRID_ORIGIN: (i64, i64) = (48, 128);
pub const CELL_SIZE: (i64, i64) = (88, 56);
/// Top-left corner of the house above the Green pad.
pub const HOUSE_POS: (i64, i64) = (403, 36);
/// Where the passenger stands in a square.
pub const PASSENGER_OFFSET: (i64, i64) = (35, 19);
/// Where the taxi sits in a square, facing east or west, and facing north or south.
pub const TAXI_H_OFFSET: (i64, i64) = (15, 9);
pub const TAXI_V_OFFSET: (i64, i64) = (25, 0);
/// One pixel of the art, in screen pixels.
pub const PIXEL: i64 = 4;

/// Outlines, walls and the frame.
pub const INK: Rgb = Rgb(56, 58, 70);
pub const FLOOR: Rgb = Rgb(233, 231, 225);
pub const GRID_LINE: Rgb = Rgb(212, 210, 202);
/// The pads' colours in the order of [`LOCS`]: Red, Green, Yellow, Blue.
pub const PAD_COLORS: [Rgb; 4] = [Rgb(202, 102, 92), Rgb(152, 184, 110), Rgb(232, 196, 88), Rgb(116, 150, 198)];
/// The taxi's paint, empty and with the passenger aboard.
pub const TAXI_COLOR: Rgb = Rgb(232, 196, 88);
pub const TAXI_FULL_COLOR: Rgb = Rgb(152, 184, 110);
const GLASS: Rgb = Rgb(198, 224, 242);
const LAMP: Rgb = Rgb(202, 102, 92);
const HEADLIGHT: Rgb = Rgb(250, 240, 200);
const HOUSE_WALL: Rgb = Rgb(205, 166, 94);
const HOUSE_SHADE: Rgb = Rgb(176, 138, 74);
const ROOF: Rgb = Rgb(202, 102, 92);
const ROOF_EDGE: Rgb = Rgb(168, 84, 74);
const DOOR: Rgb = Rgb(122, 86, 58);

/// The frame around the grid: its outer edge and thickness.
const FRAME_OUTER: (i64, i64, i64, i64) = (36, 116, 460, 300);
const FRAME_WIDTH: i64 = 8;
/// A grid line's thickness (drawn along each square's top and left side).
const GRID_LINE_WIDTH: i64 = 4;
/// A wall's thickness, centred on the line between two squares.
const WALL_WIDTH: i64 = 8;
/// Gap between a square's edge and its pad.
const PAD_INSET: i64 = 4;
/// Font scale of the pads' letters, and the destination frame's thickness.
const LETTER_SCALE: usize = 3;
const MARKER_WIDTH: i64 = 8;

// The sprites, one character per art pixel: `.` is see-through, `K` ink, `P` paint, `W`
// glass, `L` the roof lamp, `H` a headlight; the house adds `R` roof, `E` roof edge, `B`
// wall, `S` shaded wall, `D` door.

/// The taxi seen from above, driving north (up), its narrow bonnet first: 9 x 14 art
/// pixels (36 x 56), the last row empty (so the taxi turned south sits one art pixel
/// lower, as Gymnasium's does).
const TAXI_NORTH: [&str; 14] = [
    "...KKK...",
    "..KHPHK..",
    "..KPPPK..",
    ".KWWWWWK.",
    ".KWWWWWK.",
    ".KPPLPPK.",
    ".KPPPPPK.",
    "KKPPPPPKK",
    "KPPPPPPPK",
    "KPWWWWWPK",
    "KPPPPPPPK",
    "KKPPPPPKK",
    ".KKKKKKK.",
    ".........",
];

/// The taxi seen from the side, driving east (right): 14 x 9 art pixels (56 x 36), the
/// last row empty.
const TAXI_EAST: [&str; 9] = [
    ".....LL.......",
    "...KKKKKK.....",
    "..KWWKWWWK....",
    ".KPPPPPPPPKKK.",
    "KPPPPPPPPPPPPK",
    "KPPPPPPPPPPPPH",
    "KKKKKPPPPKKKKK",
    "..KK......KK..",
    "..............",
];

/// The passenger: 4 x 6 art pixels (16 x 24).
const PASSENGER: [&str; 6] = [".KK.", ".KK.", "KKKK", "KKKK", ".KK.", "K..K"];

/// The house by the Green pad: 20 x 24 art pixels (80 x 96).
const HOUSE: [&str; 24] = [
    "......KKKKKKKK......",
    ".....KRRRRRRRRK.....",
    "....KRRRRRRRRRRK....",
    "...KRRRRRRRRRRRRK...",
    "..KRRRRRRRRRRRRRRK..",
    ".KRRRRRRRRRRRRRRRRK.",
    "KEEEEEEEEEEEEEEEEEEK",
    "KKKKKKKKKKKKKKKKKKKK",
    "KSBBBBBBBBBBBBBBBBBK",
    "KSBBKKKKBBBBKKKKBBBK",
    "KSBBKWWKBBBBKWWKBBBK",
    "KSBBKWWKBBBBKWWKBBBK",
    "KSBBKKKKBBBBKKKKBBBK",
    "KSBBBBBBBBBBBBBBBBBK",
    "KSBBKKKKBBBBKKKKBBBK",
    "KSBBKWWKBBBBKWWKBBBK",
    "KSBBKWWKBBBBKWWKBBBK",
    "KSBBKKKKBBBBKKKKBBBK",
    "KSBBBBBBBKKKBBBBBBBK",
    "KSBBBBBBKDDDKBBBBBBK",
    "KSBBBBBBKDDDKBBBBBBK",
    "KSBBBBBBKDDDKBBBBBBK",
    "KSBBBBBBKDDDKBBBBBBK",
    "KKKKKKKKKKKKKKKKKKKK",
];

/// Which way the taxi faces: Gymnasium's `taxi_orientation`, the last move rendered.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Heading {
    #[default]
    South,
    North,
    East,
    West,
}

impl Heading {
    /// The heading for a move action (0 south, 1 north, 2 east, 3 west).
    pub fn from_action(action: usize) -> Option<Heading> {
        [Heading::South, Heading::North, Heading::East, Heading::West].get(action).copied()
    }

    pub fn index(self) -> usize {
        self as usize
    }
}

/// The top-left corner of square `(row, col)` on the screen (Gymnasium's `get_surf_loc`).
pub fn square_origin(row: usize, col: usize) -> (i64, i64) {
    (GRID_ORIGIN.0 + col as i64 * CELL_SIZE.0, GRID_ORIGIN.1 + row as i64 * CELL_SIZE.1)
}

/// Draws `sprite` with its top-left corner at `(x, y)`, mirrored as asked, `paint` for `P`.
fn draw_sprite(canvas: &mut Canvas, x: i64, y: i64, sprite: &[&str], paint: Rgb, mirror_x: bool, mirror_y: bool) {
    let h = sprite.len();
    for (j, line) in sprite.iter().enumerate() {
        let w = line.len();
        for (i, c) in line.bytes().enumerate() {
            let color = match c {
                b'K' => INK,
                b'P' => paint,
                b'W' => GLASS,
                b'L' => LAMP,
                b'H' => HEADLIGHT,
                b'R' => ROOF,
                b'E' => ROOF_EDGE,
                b'B' => HOUSE_WALL,
                b'S' => HOUSE_SHADE,
                b'D' => DOOR,
                _ => continue,
            };
            let i = if mirror_x { w - 1 - i } else { i };
            let j = if mirror_y { h - 1 - j } else { j };
            canvas.fill_rect(x + i as i64 * PIXEL, y + j as i64 * PIXEL, PIXEL, PIXEL, color);
        }
    }
}

/// The grid with its frame, walls, pads and their letters, and the house.
fn draw_background(canvas: &mut Canvas) {
    let (fx, fy, fw, fh) = FRAME_OUTER;
    canvas.fill_rect(fx, fy, fw, fh, INK);
    canvas.fill_rect(fx + FRAME_WIDTH, fy + FRAME_WIDTH, fw - 2 * FRAME_WIDTH, fh - 2 * FRAME_WIDTH, CANVAS_COLOR);
    let (gw, gh) = (CELL_SIZE.0 * N_COLS as i64, CELL_SIZE.1 * N_ROWS as i64);
    canvas.fill_rect(GRID_ORIGIN.0, GRID_ORIGIN.1, gw, gh, GRID_LINE);
    for row in 0..N_ROWS {
        for col in 0..N_COLS {
            let (x, y) = square_origin(row, col);
            let (w, h) = (CELL_SIZE.0 - GRID_LINE_WIDTH, CELL_SIZE.1 - GRID_LINE_WIDTH);
            canvas.fill_rect(x + GRID_LINE_WIDTH, y + GRID_LINE_WIDTH, w, h, FLOOR);
        }
    }
    for (k, &(row, col)) in LOCS.iter().enumerate() {
        let (x, y) = square_origin(row, col);
        let (w, h) = (CELL_SIZE.0 - 2 * PAD_INSET, CELL_SIZE.1 - 2 * PAD_INSET);
        canvas.fill_rect(x + PAD_INSET, y + PAD_INSET, w, h, PAD_COLORS[k]);
        let letter = LOC_LETTERS[k].to_string();
        let tx = x + (CELL_SIZE.0 - text_width(&letter, LETTER_SCALE) as i64) / 2;
        let ty = y + (CELL_SIZE.1 - text_height(LETTER_SCALE) as i64) / 2;
        draw_text(canvas, tx, ty, &letter, LETTER_SCALE, CANVAS_COLOR);
    }
    // A wall is a `|` between two squares on the map: line 1 + row, column 2 * col.
    for row in 0..N_ROWS {
        for col in 1..N_COLS {
            if MAP[1 + row].as_bytes()[2 * col] == b'|' {
                let (x, y) = square_origin(row, col);
                canvas.fill_rect(x - WALL_WIDTH / 2, y, WALL_WIDTH, CELL_SIZE.1, INK);
            }
        }
    }
    draw_sprite(canvas, HOUSE_POS.0, HOUSE_POS.1, &HOUSE, HOUSE_WALL, false, false);
}

/// Taxi's `rgb_array` frame of `state` with the taxi facing `heading`: a picture
/// [`SCREEN_WIDTH`] x [`SCREEN_HEIGHT`]. `state` is taken modulo 500.
pub fn taxi_frame(state: usize, heading: Heading) -> Canvas {
    let (row, col, passenger, destination) = decode(state % crate::envs::taxi::N_STATES);
    let mut canvas = Canvas::filled(SCREEN_WIDTH, SCREEN_HEIGHT, CANVAS_COLOR);
    draw_background(&mut canvas);
    // The destination: a frame along the inside of its pad.
    let (dr, dc) = LOCS[destination];
    let (x, y) = square_origin(dr, dc);
    let (x, y) = (x + PAD_INSET, y + PAD_INSET);
    let (w, h) = (CELL_SIZE.0 - 2 * PAD_INSET, CELL_SIZE.1 - 2 * PAD_INSET);
    for (rx, ry, rw, rh) in [
        (0, 0, w, MARKER_WIDTH),
        (0, h - MARKER_WIDTH, w, MARKER_WIDTH),
        (0, 0, MARKER_WIDTH, h),
        (w - MARKER_WIDTH, 0, MARKER_WIDTH, h),
    ] {
        canvas.fill_rect(x + rx, y + ry, rw, rh, INK);
    }
    if passenger < IN_TAXI {
        let (pr, pc) = LOCS[passenger];
        let (x, y) = square_origin(pr, pc);
        draw_sprite(&mut canvas, x + PASSENGER_OFFSET.0, y + PASSENGER_OFFSET.1, &PASSENGER, INK, false, false);
    }
    let paint = if passenger == IN_TAXI { TAXI_FULL_COLOR } else { TAXI_COLOR };
    let (x, y) = square_origin(row, col);
    match heading {
        Heading::North | Heading::South => {
            let (dx, dy) = TAXI_V_OFFSET;
            draw_sprite(&mut canvas, x + dx, y + dy, &TAXI_NORTH, paint, false, heading == Heading::South);
        }
        Heading::East | Heading::West => {
            let (dx, dy) = TAXI_H_OFFSET;
            draw_sprite(&mut canvas, x + dx, y + dy, &TAXI_EAST, paint, heading == Heading::West, false);
        }
    }
    canvas
}

/// `gymnasium.utils.colorize`: `string` wrapped in the terminal codes of a colour (30 + its
/// number, 40 + it highlighted) and, when bold, `1`.
fn colorize(string: &str, color: u8, bold: bool, highlight: bool) -> String {
    let num = color + if highlight { 10 } else { 0 };
    let attrs = if bold { format!("{num};1") } else { num.to_string() };
    format!("\x1b[{attrs}m{string}\x1b[0m")
}

const YELLOW: u8 = 33;
const BLUE: u8 = 34;
const GREEN: u8 = 32;
const MAGENTA: u8 = 35;

/// Taxi's `ansi` render, exactly as Gymnasium's `_render_text` writes it: the map with the
/// taxi highlighted (yellow when empty, green with the passenger aboard), the passenger's
/// pad in bold blue, the destination in magenta, then the last action's name in brackets
/// (or an empty line after a reset). `state` is taken modulo 500.
pub fn taxi_ansi(state: usize, lastaction: Option<usize>) -> String {
    let mut out: Vec<Vec<String>> = MAP.iter().map(|line| line.chars().map(String::from).collect()).collect();
    let (row, col, passenger, destination) = decode(state % crate::envs::taxi::N_STATES);
    let taxi = &mut out[1 + row][2 * col + 1];
    if passenger < IN_TAXI {
        *taxi = colorize(taxi, YELLOW, false, true);
        let (pi, pj) = LOCS[passenger];
        let cell = &mut out[1 + pi][2 * pj + 1];
        *cell = colorize(cell, BLUE, true, false);
    } else {
        let shown = if taxi == " " { "_".to_string() } else { taxi.clone() };
        *taxi = colorize(&shown, GREEN, false, true);
    }
    let (di, dj) = LOCS[destination];
    let cell = &mut out[1 + di][2 * dj + 1];
    *cell = colorize(cell, MAGENTA, false, false);
    let mut text: String = out.iter().map(|line| line.concat()).collect::<Vec<_>>().join("\n");
    text.push('\n');
    match lastaction.and_then(|a| ACTION_NAMES.get(a)) {
        Some(name) => text.push_str(&format!("  ({name})\n")),
        None => text.push('\n'),
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::envs::taxi::encode;

    #[test]
    fn frame_has_gymnasiums_size_and_the_taxi_in_its_square() {
        let empty = taxi_frame(encode(2, 2, 0, 1), Heading::South);
        assert_eq!((empty.width, empty.height), (SCREEN_WIDTH, SCREEN_HEIGHT));
        let (x, y) = square_origin(2, 2);
        let paint = |c: &Canvas, color: Rgb| {
            (0..CELL_SIZE.1)
                .flat_map(|j| (0..CELL_SIZE.0).map(move |i| (i, j)))
                .filter(|&(i, j)| c.pixel((x + i) as usize, (y + j) as usize) == Some(color))
                .count()
        };
        assert!(paint(&empty, TAXI_COLOR) > 200);
        let full = taxi_frame(encode(2, 2, IN_TAXI, 1), Heading::East);
        assert!(paint(&full, TAXI_FULL_COLOR) > 200 && paint(&full, TAXI_COLOR) == 0);
    }

    #[test]
    fn ansi_marks_taxi_passenger_and_destination() {
        let text = taxi_ansi(encode(0, 1, 0, 1), None);
        assert!(text.starts_with("+---------+\n|\x1b[34;1mR\x1b[0m:\x1b[43m \x1b[0m|"));
        assert!(text.ends_with("+---------+\n\n"));
        let aboard = taxi_ansi(encode(2, 2, IN_TAXI, 3), Some(4));
        assert!(aboard.contains("\x1b[42m_\x1b[0m") && aboard.ends_with("  (Pickup)\n"));
    }
}
