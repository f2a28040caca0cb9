//! fastgym's core: NumPy-compatible randomness, Gymnasium's environments as pure steps,
//! the tabular algorithms that run on them, and the pictures they draw. No Python here.

pub mod envs;
pub mod render;
pub mod rng;
pub mod tabular;
pub mod vector;
