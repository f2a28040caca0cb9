//! Randomness that gives exactly what NumPy gives.
//!
//! [`SeedSequence`] and [`Pcg64`] reproduce `numpy.random.SeedSequence` and
//! `numpy.random.PCG64`; [`Generator`] reproduces the `numpy.random.Generator` draws that
//! Gymnasium's environments make, consuming the bit stream in the same order, so a seeded
//! fastgym env and a seeded Gymnasium env see the same numbers.

mod generator;
mod pcg64;
mod seed_sequence;

pub use generator::{ChoiceError, Generator};
pub use pcg64::Pcg64;
pub use seed_sequence::{words_from_le_bytes, words_from_u128, SeedSequence, ENTROPY_BITS, POOL_SIZE};
