//! The pictures the environments draw, with no dependencies: an RGB [`Canvas`] with
//! filled shapes and thick lines (hard or anti-aliased edges), a bitmap [`font`], and the
//! scenes themselves ([`blackjack`]).

pub mod acrobot;
pub mod blackjack;
pub mod canvas;
pub mod cartpole;
pub mod cliff_walking;
pub mod font;
pub mod frozen_lake;
pub mod mountain_car;
pub mod pendulum;
pub mod taxi;

pub use blackjack::{blackjack_frame, blackjack_frame_for_card, Card, CardNameError, Rank, Suit};
pub use canvas::{Canvas, Edges, FillRule, Point, Rgb};
