//! CliffWalking's picture, pixel for pixel as Gymnasium 1.4's `_render_gui` draws it with
//! Gymnasium's own pictures (`gymnasium/envs/toy_text/img/cliff_walking/`): a 4 x 12 field
//! of ground tiles, the cliff along the bottom row between the start (`S`) and the goal
//! (`G`, with its flag), its two end tiles drawn as its edges and the tiles between
//! alternating by column, and the agent.
//!
//! The layout is Gymnasium's: 64-pixel tiles (so every picture keeps its size), 768 x 256
//! pixels, the letters, flag and agent at Gymnasium's offsets within their tiles.

use super::canvas::Canvas;
use super::sprite::{asset, blit, missing_picture_frame, SpriteError};
use crate::envs::cliff_walking::{is_cliff, CLIFF_COLS, GOAL, N_COLS, N_ROWS, N_STATES, START};

/// The side of a tile, in pixels.
pub const CELL: usize = 64;
/// Size of the picture, in pixels.
pub const SCREEN_WIDTH: usize = N_COLS * CELL;
pub const SCREEN_HEIGHT: usize = N_ROWS * CELL;
/// Where Gymnasium puts the letters, the flag and the agent within their tiles.
pub const LETTER_OFFSET: (i64, i64) = (8, 8);
pub const FLAG_OFFSET: (i64, i64) = (28, 16);
pub const AGENT_OFFSET: (i64, i64) = (20, 20);
const IMG: &str = "envs/toy_text/img/cliff_walking/";

/// The grid with the agent on state `agent` (not drawn when off the grid). If
/// Gymnasium's pictures cannot be read the frame is plain magenta; see
/// [`try_cliff_walking_frame`] for the error.
pub fn cliff_walking_frame(agent: usize) -> Canvas {
    try_cliff_walking_frame(agent).unwrap_or_else(|_| missing_picture_frame(SCREEN_WIDTH, SCREEN_HEIGHT))
}

/// [`cliff_walking_frame`], or why Gymnasium's pictures could not be had.
pub fn try_cliff_walking_frame(agent: usize) -> Result<Canvas, SpriteError> {
    let load = |name: &str| asset(&format!("{IMG}{name}"));
    let ground = load("tile_ground.png")?;
    let (left, right) = (load("tile_cliff_left.png")?, load("tile_cliff_right.png")?);
    let (mid_a, mid_b) = (load("tile_cliff_mid_a.png")?, load("tile_cliff_mid_b.png")?);
    let (start, goal) = (load("letter_s.png")?, load("letter_g.png")?);
    let (flag, agent_img) = (load("goal_flag.png")?, load("agent.png")?);
    let mut canvas = Canvas::new(SCREEN_WIDTH, SCREEN_HEIGHT);
    for s in 0..N_STATES {
        let (row, col) = (s / N_COLS, s % N_COLS);
        let (x, y) = ((col * CELL) as i64, (row * CELL) as i64);
        blit(&mut canvas, &ground, x, y);
        if is_cliff(row, col) {
            let tile = if col == *CLIFF_COLS.start() {
                &left
            } else if col == *CLIFF_COLS.end() {
                &right
            } else if col % 2 == 0 {
                &mid_a
            } else {
                &mid_b
            };
            blit(&mut canvas, tile, x, y);
        }
        let (lx, ly) = (x + LETTER_OFFSET.0, y + LETTER_OFFSET.1);
        if s == START {
            blit(&mut canvas, &start, lx, ly);
        }
        if s == GOAL {
            blit(&mut canvas, &goal, lx, ly);
            blit(&mut canvas, &flag, x + FLAG_OFFSET.0, y + FLAG_OFFSET.1);
        }
        if s == agent {
            blit(&mut canvas, &agent_img, x + AGENT_OFFSET.0, y + AGENT_OFFSET.1);
        }
    }
    Ok(canvas)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::sprite::use_installed_gymnasium;

    #[test]
    fn size_is_gymnasiums_and_the_agent_moves() {
        if !use_installed_gymnasium() {
            return;
        }
        let a = cliff_walking_frame(START);
        assert_eq!((a.width, a.height), (768, 256));
        let b = cliff_walking_frame(0);
        assert_ne!(a, b);
        assert_eq!(cliff_walking_frame(usize::MAX), cliff_walking_frame(N_STATES));
        assert_ne!(cliff_walking_frame(usize::MAX), a);
    }
}
