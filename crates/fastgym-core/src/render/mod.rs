//! The pictures the environments draw, pixel for pixel as Gymnasium 1.4 draws them: the
//! primitives pygame's `gfxdraw` and `draw` compute ([`gfx`]), Gymnasium's own sprite
//! pictures and pygame's scaling and blending of them ([`sprite`]), an RGB [`Canvas`]
//! (with general-purpose shapes and a bitmap [`font`] of fastgym's own), and the scenes
//! themselves, one module per environment.

pub mod acrobot;
pub mod blackjack;
pub mod canvas;
pub mod cartpole;
pub mod cliff_walking;
pub mod font;
pub mod frozen_lake;
pub mod gfx;
pub mod mountain_car;
pub mod pendulum;
pub mod sprite;
pub mod taxi;

pub use blackjack::{blackjack_frame, blackjack_frame_for_card, Card, CardNameError, Rank, Suit};
pub use canvas::{Canvas, Edges, FillRule, Point, Rgb};
pub use sprite::{asset_root, set_asset_root, Sprite, SpriteError};
