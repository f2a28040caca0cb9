//! The pictures the environments draw, pixel for pixel as Gymnasium 1.4 draws them: the
//! primitives pygame's `gfxdraw` and `draw` compute ([`gfx`]), Gymnasium's own sprite
//! pictures and pygame's scaling and blending of them ([`sprite`]), an RGB [`Canvas`]
//! (with general-purpose shapes and a bitmap [`font`] of fastgym's own), and the scenes
//! themselves, one module per environment.

// The shared modules, declared here; build.rs declares every other file of this directory,
// one env's scene each.
pub mod canvas;
pub mod font;
pub mod gfx;
pub mod sprite;
include!(concat!(env!("OUT_DIR"), "/render_mods.rs"));

pub use canvas::{Canvas, Edges, FillRule, Point, Rgb};
pub use sprite::{asset_root, set_asset_root, Sprite, SpriteError};
