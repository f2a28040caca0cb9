//! FrozenLake's picture, pixel for pixel as Gymnasium 1.4's `_render_gui` draws it with
//! Gymnasium's own pictures (`gymnasium/envs/toy_text/img/`): ice, cracked ice and hole
//! tiles stretched to the tile, the start's `S`, the goal's flag and `G`, a grid line
//! round each tile, and the agent, unless it has fallen into a hole.
//!
//! The layout is Gymnasium's: a picture `min(64 * ncol, 512)` by `min(64 * nrow, 512)`
//! pixels, tiles `width / ncol` by `height / nrow` (what is left over stays black), the
//! tile pictures passed through `pygame.transform.scale` to the tile, the agent, flag and
//! letters to `max(1, round(size * min(tile) / 64))` (Python's rounding), placed where
//! Gymnasium blits them (its float positions truncated, as pygame truncates them), the
//! grid line `pygame.draw.rect(..., 1)`. See [`super::sprite`] for the pictures.

use super::canvas::{Canvas, Rgb};
use super::gfx::draw_rect_outline;
use super::sprite::{blit, missing_picture_frame, scaled_asset, SpriteError};
use crate::envs::frozen_lake::{Map, Tile};

/// The side of a tile in the art, and of a tile on screen when the map is small enough.
pub const ART_CELL: usize = 64;
/// The largest picture side: larger maps get smaller tiles.
pub const MAX_SIDE: usize = 512;
/// The grid line round each tile (Gymnasium's colour).
pub const GRID_LINE: Rgb = Rgb(180, 200, 230);
/// Which frozen tiles are cracked, and how: Gymnasium cracks tile `(x, y)` with its
/// first or second crack picture when `(3x + 5y) % 7` is 0 or 1.
const CRACK_X: usize = 3;
const CRACK_Y: usize = 5;
const CRACK_PERIOD: usize = 7;
/// Gymnasium's pictures (inside the gymnasium package) and the sizes it scales the
/// overlays from (their art sizes).
const IMG: &str = "envs/toy_text/img/";
const ICE: &str = "tile_ice.png";
const HOLE: &str = "tile_hole.png";
const CRACKS: [&str; 2] = ["tile_ice_crack_a.png", "tile_ice_crack_b.png"];
pub const AGENT_SIZE: (usize, usize) = (40, 36);
pub const FLAG_SIZE: (usize, usize) = (24, 32);
pub const LETTER_SIZE: (usize, usize) = (12, 20);
/// The letters' inset from the tile's corner, and the flag's lift above its bottom, as
/// fractions of the tile.
const LETTER_MARGIN: f64 = 0.06;
const FLAG_LIFT: f64 = 0.12;

/// The picture's size for a map of `nrow` x `ncol` tiles: `(width, height)`.
pub fn frame_size(nrow: usize, ncol: usize) -> (usize, usize) {
    (ncol.saturating_mul(ART_CELL).min(MAX_SIDE), nrow.saturating_mul(ART_CELL).min(MAX_SIDE))
}

/// Python's `round(x)` for a float: to the nearest integer, halves to even.
fn py_round(x: f64) -> f64 {
    x.round_ties_even()
}

/// The lake with the agent on state `agent` (not drawn when it is in a hole or off the
/// map). If Gymnasium's pictures cannot be read the frame is plain magenta; see
/// [`try_frozen_lake_frame`] for the error.
pub fn frozen_lake_frame(map: &Map, agent: usize) -> Canvas {
    try_frozen_lake_frame(map, agent).unwrap_or_else(|_| {
        let (w, h) = frame_size(map.nrow(), map.ncol());
        missing_picture_frame(w, h)
    })
}

/// [`frozen_lake_frame`], or why Gymnasium's pictures could not be had.
pub fn try_frozen_lake_frame(map: &Map, agent: usize) -> Result<Canvas, SpriteError> {
    let (nrow, ncol) = (map.nrow(), map.ncol());
    let (width, height) = frame_size(nrow, ncol);
    let mut canvas = Canvas::new(width, height);
    let (cw, ch) = (width / ncol.max(1), height / nrow.max(1));
    if cw == 0 || ch == 0 {
        return Ok(canvas);
    }
    let tile = |name: &str| scaled_asset(&format!("{IMG}{name}"), cw, ch);
    let scale = cw.min(ch) as f64 / ART_CELL as f64;
    let overlay = |name: &str, (w, h): (usize, usize)| {
        let size = |n: usize| py_round(n as f64 * scale).max(1.0) as usize;
        scaled_asset(&format!("{IMG}{name}"), size(w), size(h))
    };
    let (ice, hole) = (tile(ICE)?, tile(HOLE)?);
    let cracks = [tile(CRACKS[0])?, tile(CRACKS[1])?];
    let agent_img = overlay("agent.png", AGENT_SIZE)?;
    let flag = overlay("goal_flag.png", FLAG_SIZE)?;
    let letter_s = overlay("letter_s.png", LETTER_SIZE)?;
    let letter_g = overlay("letter_g.png", LETTER_SIZE)?;
    let (cwf, chf) = (cw as f64, ch as f64);
    let margin = py_round(cwf * LETTER_MARGIN) as i64;
    let lift = py_round(chf * FLAG_LIFT);
    for row in 0..nrow {
        for col in 0..ncol {
            let (x, y) = ((col * cw) as i64, (row * ch) as i64);
            match map.tile(row, col) {
                Tile::Hole => blit(&mut canvas, &hole, x, y),
                t => {
                    blit(&mut canvas, &ice, x, y);
                    match t {
                        Tile::Frozen => {
                            let crack = (col * CRACK_X + row * CRACK_Y) % CRACK_PERIOD;
                            if crack < cracks.len() {
                                blit(&mut canvas, &cracks[crack], x, y);
                            }
                        }
                        Tile::Start => blit(&mut canvas, &letter_s, x + margin, y + margin),
                        _ => {
                            let fx = x as f64 + (cwf - flag.width as f64) / 2.0;
                            let fy = y as f64 + chf - flag.height as f64 - lift;
                            blit(&mut canvas, &flag, fx as i64, fy as i64);
                            blit(&mut canvas, &letter_g, x + margin, y + margin);
                        }
                    }
                }
            }
            draw_rect_outline(&mut canvas, x as i32, y as i32, cw as i32, ch as i32, GRID_LINE);
        }
    }
    if agent < map.n_states() {
        let (row, col) = (agent / ncol, agent % ncol);
        if map.tile(row, col) != Tile::Hole {
            let ax = (col * cw) as f64 + (cwf - agent_img.width as f64) / 2.0;
            let ay = (row * ch) as f64 + (chf - agent_img.height as f64) / 2.0;
            blit(&mut canvas, &agent_img, ax as i64, ay as i64);
        }
    }
    Ok(canvas)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::envs::frozen_lake::{MAP_4X4, MAP_8X8};
    use crate::render::sprite::use_installed_gymnasium;

    #[test]
    fn sizes_are_gymnasiums() {
        if !use_installed_gymnasium() {
            return;
        }
        assert_eq!(frame_size(4, 4), (256, 256));
        assert_eq!(frame_size(8, 8), (512, 512));
        assert_eq!(frame_size(10, 3), (192, 512));
        let c = frozen_lake_frame(&Map::parse(&MAP_8X8).unwrap(), 0);
        assert_eq!((c.width, c.height, c.pixels.len()), (512, 512, 512 * 512 * 3));
    }

    #[test]
    fn the_agent_shows_on_ice_but_not_in_a_hole() {
        if !use_installed_gymnasium() {
            return;
        }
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
        if !use_installed_gymnasium() {
            return;
        }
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
