//! Tabular algorithms that run whole experiments in Rust on any [`DiscreteEnv`].

pub mod blackjack_dp;
pub mod dp;
pub mod mc;
pub mod td;

/// `np.argmax(values)`: the first index of the largest value.
#[inline(always)]
pub fn argmax(values: &[f64]) -> usize {
    let mut best = 0;
    for (i, &v) in values.iter().enumerate().skip(1) {
        if v > values[best] {
            best = i;
        }
    }
    best
}
