//! A Rust port of the part of Box2D 2.3.0 (as pybox2d 2.3.10 bundles and builds it) that
//! Gymnasium's Box2D environments use, bit for bit: see ARCHITECTURE.md ("Box2D") for the version,
//! the differences from other Box2D releases and the build flags this reproduces.

// The port indexes Box2D's parallel arrays (manifold points, constraints) as Box2D does.
#![allow(clippy::needless_range_loop)]

pub mod collide_polygons;
pub mod collision;
pub mod math;
pub mod ray_cast;
pub mod sensor;
pub mod snapshot;
pub mod tree;
pub mod world;
