//! fastgym's core: NumPy-compatible randomness, Gymnasium's environments as pure steps,
//! the tabular algorithms that run on them, and the pictures they draw. No Python here.

pub mod box2d;
pub mod envs;
pub mod error;
pub mod render;
pub mod rng;
pub mod tabular;
pub mod vector;

pub use error::{Error, Result};

/// Whether this x86-64 CPU has AVX2 and fused multiply-add (std caches the answer).
#[cfg(target_arch = "x86_64")]
#[inline]
pub(crate) fn has_avx2_fma() -> bool {
    std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma")
}
