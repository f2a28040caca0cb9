//! The `numpy.random.Generator` methods Gymnasium's environments call, over [`Pcg64`].

use super::{Pcg64, SeedSequence};

/// `numpy.random.Generator(PCG64(...))`: the draws, in NumPy's order and arithmetic.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Generator {
    pub bit_generator: Pcg64,
}

/// Why a weighted `choice` was refused (NumPy raises `ValueError` for each).
#[derive(Clone, Debug, PartialEq)]
pub enum ChoiceError {
    Empty,
    LengthMismatch { population: usize, weights: usize },
    Negative(f64),
    NotFinite(f64),
    SumNotOne(f64),
}

impl std::fmt::Display for ChoiceError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ChoiceError::Empty => write!(f, "cannot choose from an empty population"),
            ChoiceError::LengthMismatch { population, weights } => {
                write!(f, "probabilities have {weights} entries but the population has {population}")
            }
            ChoiceError::Negative(p) => write!(f, "probabilities must be non-negative, got {p}"),
            ChoiceError::NotFinite(p) => write!(f, "probabilities must be finite, got {p}"),
            ChoiceError::SumNotOne(s) => write!(f, "probabilities must sum to 1, they sum to {s}"),
        }
    }
}

impl std::error::Error for ChoiceError {}

impl Generator {
    pub fn new(bit_generator: Pcg64) -> Self {
        Generator { bit_generator }
    }

    /// `np.random.default_rng(seed)` for an integer seed.
    pub fn from_seed(seed: u128) -> Self {
        Self::from_seed_sequence(&SeedSequence::from_u128(seed))
    }

    pub fn from_seed_sequence(seq: &SeedSequence) -> Self {
        Generator::new(Pcg64::from_seed_sequence(seq))
    }

    /// `random()`: a double in [0, 1).
    #[inline(always)]
    pub fn random(&mut self) -> f64 {
        self.bit_generator.next_f64()
    }

    /// `uniform(low, high)`: `low + (high - low) * random()`.
    #[inline(always)]
    pub fn uniform(&mut self, low: f64, high: f64) -> f64 {
        low + (high - low) * self.random()
    }

    /// `uniform(low, high, size=n)` into `out`, element by element.
    pub fn uniform_fill(&mut self, low: f64, high: f64, out: &mut [f64]) {
        let range = high - low;
        for x in out.iter_mut() {
            *x = low + range * self.random();
        }
    }

    /// Lemire's bounded draw on 32-bit words: a value in `0..=rng` for `rng < u32::MAX`.
    #[inline(always)]
    fn bounded_lemire_u32(&mut self, rng: u32) -> u32 {
        let rng_excl = rng.wrapping_add(1);
        let mut m = u64::from(self.bit_generator.next_u32()) * u64::from(rng_excl);
        let mut leftover = m as u32;
        if leftover < rng_excl {
            let threshold = (u32::MAX - rng) % rng_excl;
            while leftover < threshold {
                m = u64::from(self.bit_generator.next_u32()) * u64::from(rng_excl);
                leftover = m as u32;
            }
        }
        (m >> 32) as u32
    }

    /// Lemire's bounded draw on 64-bit words: a value in `0..=rng` for `rng < u64::MAX`.
    fn bounded_lemire_u64(&mut self, rng: u64) -> u64 {
        let rng_excl = rng.wrapping_add(1);
        let mut m = u128::from(self.bit_generator.next_u64()) * u128::from(rng_excl);
        let mut leftover = m as u64;
        if leftover < rng_excl {
            let threshold = (u64::MAX - rng) % rng_excl;
            while leftover < threshold {
                m = u128::from(self.bit_generator.next_u64()) * u128::from(rng_excl);
                leftover = m as u64;
            }
        }
        (m >> 64) as u64
    }

    /// A value in `0..=rng`, drawn as NumPy's `random_bounded_uint64_fill` draws one
    /// (32-bit words while the range fits in them, 64-bit words beyond).
    #[inline(always)]
    pub fn bounded_u64(&mut self, rng: u64) -> u64 {
        if rng == 0 {
            0
        } else if rng < u64::from(u32::MAX) {
            u64::from(self.bounded_lemire_u32(rng as u32))
        } else if rng == u64::from(u32::MAX) {
            u64::from(self.bit_generator.next_u32())
        } else if rng == u64::MAX {
            self.bit_generator.next_u64()
        } else {
            self.bounded_lemire_u64(rng)
        }
    }

    /// `integers(low, high)` with NumPy's default int64 dtype: a value in `low..high`.
    /// The caller guarantees `low < high`.
    #[inline(always)]
    pub fn integers(&mut self, low: i64, high: i64) -> i64 {
        debug_assert!(low < high);
        let rng = (high as i128 - low as i128 - 1) as u64;
        low.wrapping_add(self.bounded_u64(rng) as i64)
    }

    /// `choice(n)`: a uniformly chosen index in `0..n` (NumPy draws `integers(0, n)`).
    #[inline(always)]
    pub fn choice_index(&mut self, n: usize) -> usize {
        self.bounded_u64(n as u64 - 1) as usize
    }

    /// `choice(population)`: a uniformly chosen element.
    #[inline(always)]
    pub fn choice<T: Copy>(&mut self, population: &[T]) -> T {
        population[self.choice_index(population.len())]
    }

    /// `choice(n, p=p)` without NumPy's checks, for weights the caller built itself:
    /// NumPy takes the cumulative sums, divides them by the last one and searches them
    /// (side right) for one `random()` draw. The same partial sums, in the same order, are
    /// formed here on the fly, so the result is NumPy's without building the arrays.
    #[inline(always)]
    pub fn choice_index_weighted_unchecked(&mut self, p: &[f64]) -> usize {
        self.choice_index_weighted_by(p.len(), |i| p[i])
    }

    /// As [`Generator::choice_index_weighted_unchecked`], with weight `i` given by `weight(i)`.
    #[inline(always)]
    pub fn choice_index_weighted_by(&mut self, n: usize, weight: impl Fn(usize) -> f64) -> usize {
        let mut total = 0.0;
        for i in 0..n {
            total += weight(i);
        }
        let u = self.random();
        let mut acc = 0.0;
        for i in 0..n.saturating_sub(1) {
            acc += weight(i);
            if acc / total > u {
                return i;
            }
        }
        // The last normalised sum is total / total, exactly 1.0 for any positive finite
        // total, which every draw in [0, 1) is below; NaN or zero totals land here as in
        // NumPy's search, which also returns the last index or past it.
        if total > 0.0 && total.is_finite() {
            n - 1
        } else {
            acc += weight(n - 1);
            if acc / total > u {
                n - 1
            } else {
                n
            }
        }
    }

    /// `choice(n, p=p)` with NumPy's checks on the weights: non-empty, finite, non-negative,
    /// summing to one within `sqrt(eps)` (a Kahan sum, as NumPy adds them).
    pub fn choice_index_weighted(&mut self, p: &[f64]) -> Result<usize, ChoiceError> {
        if p.is_empty() {
            return Err(ChoiceError::Empty);
        }
        for &w in p {
            if !w.is_finite() {
                return Err(ChoiceError::NotFinite(w));
            }
            if w < 0.0 {
                return Err(ChoiceError::Negative(w));
            }
        }
        let total = kahan_sum(p);
        if (total - 1.0).abs() > f64::EPSILON.sqrt() {
            return Err(ChoiceError::SumNotOne(total));
        }
        Ok(self.choice_index_weighted_unchecked(p))
    }

    /// `np.argmax(np.cumsum(p) > random())`: Gymnasium's `categorical_sample`.
    pub fn categorical_sample(&mut self, p: &[f64]) -> usize {
        let u = self.random();
        let mut acc = 0.0;
        for (i, &w) in p.iter().enumerate() {
            acc += w;
            if acc > u {
                return i;
            }
        }
        0
    }
}

/// NumPy's `kahan_sum` as used to check `choice` weights.
fn kahan_sum(values: &[f64]) -> f64 {
    let mut sum = 0.0f64;
    let mut c = 0.0f64;
    for &v in values {
        let y = v - c;
        let t = sum + y;
        c = (t - sum) - y;
        sum = t;
    }
    sum
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integers_stay_in_bounds_and_hit_every_value() {
        let mut g = Generator::from_seed(11);
        let mut seen = [false; 13];
        for _ in 0..10_000 {
            let v = g.integers(0, 13);
            assert!((0..13).contains(&v));
            seen[v as usize] = true;
        }
        assert!(seen.iter().all(|&s| s));
    }

    #[test]
    fn weighted_choice_never_picks_zero_weight() {
        let mut g = Generator::from_seed(5);
        for _ in 0..10_000 {
            assert_ne!(g.choice_index_weighted(&[0.5, 0.0, 0.5]).unwrap(), 1);
        }
    }

    #[test]
    fn weighted_choice_rejects_bad_weights() {
        let mut g = Generator::from_seed(5);
        assert!(matches!(g.choice_index_weighted(&[0.5, 0.6]), Err(ChoiceError::SumNotOne(_))));
        assert_eq!(g.choice_index_weighted(&[1.5, -0.5]), Err(ChoiceError::Negative(-0.5)));
        assert!(matches!(g.choice_index_weighted(&[f64::NAN, 1.0]), Err(ChoiceError::NotFinite(_))));
    }
}
