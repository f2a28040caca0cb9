//! CliffWalking's picture: a 4 x 12 field of grass, the cliff along the bottom row between
//! the start (`S`) and the goal (`G`, with its flag), and the agent.
//!
//! The layout is Gymnasium 1.4's: 64-pixel tiles, 768 x 256 pixels, the letters, flag and
//! agent at Gymnasium's offsets within their tiles, the cliff's two end tiles drawn as its
//! edges. The drawings are fastgym's own, in code (the agent, flag and letters are
//! FrozenLake's).

use super::canvas::{Canvas, Rgb};
use super::frozen_lake::{draw_agent, draw_flag, draw_letter, Pen};
use crate::envs::cliff_walking::{is_cliff, CLIFF_COLS, GOAL, N_COLS, N_ROWS, N_STATES, START};

/// The side of a tile, in pixels.
pub const CELL: usize = 64;
/// Size of the picture, in pixels.
pub const SCREEN_WIDTH: usize = N_COLS * CELL;
pub const SCREEN_HEIGHT: usize = N_ROWS * CELL;

/// Grass, and the darker line along the top and left of each tile of it.
pub const GRASS: Rgb = Rgb(196, 216, 158);
pub const GRASS_EDGE: Rgb = Rgb(172, 194, 130);
/// The cliff: its dark lip, the rock face, sunlit end faces, the shadowed foot and the drop.
pub const LIP: Rgb = Rgb(56, 58, 70);
pub const ROCK: Rgb = Rgb(168, 124, 82);
pub const ROCK_LIT: Rgb = Rgb(198, 156, 110);
pub const ROCK_SHADE: Rgb = Rgb(126, 90, 58);
pub const DROP: Rgb = Rgb(74, 70, 78);

/// Width of the grass's edge line.
const GRASS_EDGE_WIDTH: f64 = 4.0;
/// Where, in a cliff tile, the lip ends, the shadowed foot begins and the drop begins.
const LIP_DEPTH: f64 = 4.0;
const FOOT_TOP: f64 = 44.0;
const DROP_TOP: f64 = 56.0;
/// Widths of the dark edge and of the sunlit face at each end of the cliff.
const END_EDGE: f64 = 4.0;
const END_FACE: f64 = 8.0;
/// Offsets within a tile (Gymnasium's): the letters, the flag, the agent's box.
const LETTER_OFFSET: (f64, f64) = (8.0, 8.0);
const FLAG_OFFSET: (f64, f64) = (28.0, 16.0);
const AGENT_OFFSET: (f64, f64) = (20.0, 20.0);

fn grass(c: &mut Canvas, pen: &Pen) {
    pen.rect(c, 0.0, 0.0, 64.0, 64.0, GRASS);
    pen.rect(c, 0.0, 0.0, 64.0, GRASS_EDGE_WIDTH, GRASS_EDGE);
    pen.rect(c, 0.0, 0.0, GRASS_EDGE_WIDTH, 64.0, GRASS_EDGE);
}

/// Which end of the cliff a tile is, if either.
#[derive(Clone, Copy, PartialEq, Eq)]
enum End {
    Left,
    Middle,
    Right,
}

/// A tile of cliff: the lip, the rock face with a few stones and a seam, the shadowed
/// foot, the drop; an end tile turns its sunlit side face towards the grass.
fn cliff(c: &mut Canvas, pen: &Pen, col: usize, end: End) {
    pen.rect(c, 0.0, 0.0, 64.0, 64.0, ROCK);
    pen.rect(c, 0.0, 0.0, 64.0, LIP_DEPTH, LIP);
    pen.rect(c, 0.0, FOOT_TOP, 64.0, DROP_TOP - FOOT_TOP, ROCK_SHADE);
    pen.rect(c, 0.0, DROP_TOP, 64.0, 64.0 - DROP_TOP, DROP);
    // Stones and a seam, laid out differently on odd and even columns.
    let shift = if col.is_multiple_of(2) { 0.0 } else { 22.0 };
    let stones =
        [(6.0 + shift, 12.0, 12.0, 7.0), (30.0 - shift / 2.0, 26.0, 14.0, 8.0), (48.0 - shift, 14.0, 9.0, 6.0)];
    for (u, v, w, h) in stones {
        pen.rounded(c, u, v, w, h, 3.0, ROCK_SHADE);
    }
    pen.polyline(c, &[(0.0, 38.0), (20.0, 36.0), (42.0, 39.0), (64.0, 37.0)], 2.0, ROCK_SHADE);
    match end {
        End::Left => {
            pen.rect(c, 0.0, 0.0, END_EDGE, 64.0, LIP);
            pen.rect(c, END_EDGE, LIP_DEPTH, END_FACE, 64.0 - LIP_DEPTH, ROCK_LIT);
        }
        End::Right => {
            pen.rect(c, 64.0 - END_EDGE, 0.0, END_EDGE, 64.0, LIP);
            pen.rect(c, 64.0 - END_EDGE - END_FACE, LIP_DEPTH, END_FACE, 64.0 - LIP_DEPTH, ROCK_LIT);
        }
        End::Middle => {}
    }
}

/// The grid with the agent on state `agent` (not drawn when off the grid).
pub fn cliff_walking_frame(agent: usize) -> Canvas {
    let mut canvas = Canvas::new(SCREEN_WIDTH, SCREEN_HEIGHT);
    let unit = |x: f64, y: f64| Pen { x, y, sx: 1.0, sy: 1.0 };
    for s in 0..N_STATES {
        let (row, col) = (s / N_COLS, s % N_COLS);
        let (x, y) = ((col * CELL) as f64, (row * CELL) as f64);
        let pen = unit(x, y);
        grass(&mut canvas, &pen);
        if is_cliff(row, col) {
            let end = if col == *CLIFF_COLS.start() {
                End::Left
            } else if col == *CLIFF_COLS.end() {
                End::Right
            } else {
                End::Middle
            };
            cliff(&mut canvas, &pen, col, end);
        }
        let letter_pen = unit(x + LETTER_OFFSET.0, y + LETTER_OFFSET.1);
        if s == START {
            draw_letter(&mut canvas, &letter_pen, 'S');
        }
        if s == GOAL {
            draw_letter(&mut canvas, &letter_pen, 'G');
            draw_flag(&mut canvas, &unit(x + FLAG_OFFSET.0, y + FLAG_OFFSET.1));
        }
        if s == agent {
            // The figure stands 8 pixels into its box, as in Gymnasium's agent picture.
            draw_agent(&mut canvas, &unit(x + AGENT_OFFSET.0, y + AGENT_OFFSET.1));
        }
    }
    canvas
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn size_is_gymnasiums_and_the_agent_moves() {
        let a = cliff_walking_frame(START);
        assert_eq!((a.width, a.height), (768, 256));
        let b = cliff_walking_frame(0);
        assert_ne!(a, b);
        assert_eq!(cliff_walking_frame(usize::MAX), cliff_walking_frame(N_STATES));
        // The cliff is drawn along the bottom row, the grass above.
        assert_eq!(a.pixel(300, 200), Some(ROCK));
        assert_eq!(a.pixel(300, 100), Some(GRASS));
    }
}
