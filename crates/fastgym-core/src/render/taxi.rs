//! Taxi-v4's pictures: Gymnasium's text map with its colour codes ([`taxi_ansi`]), and the
//! `rgb_array` frame ([`taxi_frame`]), pixel for pixel as Gymnasium 1.4's `_render_gui`
//! draws it with Gymnasium's own pictures (`gymnasium/envs/toy_text/img/taxi/`): the
//! canvas colour, the background (grid, walls, pads), the house, the destination marker,
//! the passenger while waiting, and the taxi (empty or full) turned to its heading by
//! `pygame.transform.flip`, each blitted where Gymnasium blits it.

use super::canvas::{Canvas, Rgb};
use super::sprite::{asset, blit, missing_picture_frame, SpriteError};
use crate::envs::taxi::{decode, ACTION_NAMES, IN_TAXI, LOCS, MAP};

/// The picture's size, Gymnasium's `WINDOW_SIZE`.
pub const SCREEN_WIDTH: usize = 536;
pub const SCREEN_HEIGHT: usize = 456;
pub const CANVAS_COLOR: Rgb = Rgb(250, 250, 246);
/// Top-left corner of the background picture.
pub const BACKGROUND_POS: (i64, i64) = (0, 80);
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
const IMG: &str = "envs/toy_text/img/taxi/";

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

/// Taxi's `rgb_array` frame of `state` with the taxi facing `heading`: a picture
/// [`SCREEN_WIDTH`] x [`SCREEN_HEIGHT`]. `state` is taken modulo 500. If Gymnasium's
/// pictures cannot be read the frame is plain magenta; see [`try_taxi_frame`].
pub fn taxi_frame(state: usize, heading: Heading) -> Canvas {
    try_taxi_frame(state, heading).unwrap_or_else(|_| missing_picture_frame(SCREEN_WIDTH, SCREEN_HEIGHT))
}

/// [`taxi_frame`], or why Gymnasium's pictures could not be had.
pub fn try_taxi_frame(state: usize, heading: Heading) -> Result<Canvas, SpriteError> {
    let load = |name: &str| asset(&format!("{IMG}{name}.png"));
    let (row, col, passenger, destination) = decode(state % crate::envs::taxi::N_STATES);
    let mut canvas = Canvas::filled(SCREEN_WIDTH, SCREEN_HEIGHT, CANVAS_COLOR);
    blit(&mut canvas, &*load("background")?, BACKGROUND_POS.0, BACKGROUND_POS.1);
    blit(&mut canvas, &*load("house")?, HOUSE_POS.0, HOUSE_POS.1);
    let (dr, dc) = LOCS[destination];
    let (x, y) = square_origin(dr, dc);
    blit(&mut canvas, &*load("marker_destination")?, x, y);
    if passenger < IN_TAXI {
        let (pr, pc) = LOCS[passenger];
        let (x, y) = square_origin(pr, pc);
        blit(&mut canvas, &*load("passenger")?, x + PASSENGER_OFFSET.0, y + PASSENGER_OFFSET.1);
    }
    let full = if passenger == IN_TAXI { "_full" } else { "" };
    let (x, y) = square_origin(row, col);
    let vertical = matches!(heading, Heading::North | Heading::South);
    let (dx, dy) = if vertical { TAXI_V_OFFSET } else { TAXI_H_OFFSET };
    let taxi = load(&format!("{}{full}", if vertical { "taxi_v" } else { "taxi_h" }))?;
    match heading {
        Heading::South => blit(&mut canvas, &taxi.flipped(false, true), x + dx, y + dy),
        Heading::West => blit(&mut canvas, &taxi.flipped(true, false), x + dx, y + dy),
        _ => blit(&mut canvas, &taxi, x + dx, y + dy),
    }
    Ok(canvas)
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
    use crate::render::sprite::use_installed_gymnasium;

    #[test]
    fn frame_has_gymnasiums_size_and_the_taxi_turns_in_its_square() {
        if !use_installed_gymnasium() {
            return;
        }
        let south = taxi_frame(encode(2, 2, 0, 1), Heading::South);
        assert_eq!((south.width, south.height), (SCREEN_WIDTH, SCREEN_HEIGHT));
        assert_eq!(south.pixel(0, 0), Some(CANVAS_COLOR));
        let (x, y) = square_origin(2, 2);
        let inside = |a: &Canvas, b: &Canvas| {
            for yy in 0..SCREEN_HEIGHT as i64 {
                for xx in 0..SCREEN_WIDTH as i64 {
                    if a.pixel(xx as usize, yy as usize) != b.pixel(xx as usize, yy as usize) {
                        assert!((x..x + CELL_SIZE.0).contains(&xx) && (y..y + CELL_SIZE.1).contains(&yy));
                    }
                }
            }
        };
        for heading in [Heading::North, Heading::East, Heading::West] {
            let other = taxi_frame(encode(2, 2, 0, 1), heading);
            assert_ne!(other, south, "{heading:?}");
            inside(&south, &other);
        }
        let full = taxi_frame(encode(2, 2, IN_TAXI, 1), Heading::South);
        assert_ne!(full, south);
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
