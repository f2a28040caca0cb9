//! NumPy's `SeedSequence`: turns a seed of any size into well-mixed state words.
//!
//! This is the hashing scheme of `numpy.random.SeedSequence` (after Melissa O'Neill's
//! `seed_seq` design), reproduced word for word so that `SeedSequence(seed)` here and in
//! NumPy generate the same state for every seed, spawn key and output size.

/// Number of 32-bit words in the entropy pool (NumPy's `DEFAULT_POOL_SIZE`).
pub const POOL_SIZE: usize = 4;
/// Number of bits of OS entropy drawn when no seed is given (NumPy draws `POOL_SIZE * 32`).
pub const ENTROPY_BITS: usize = POOL_SIZE * 32;

const INIT_A: u32 = 0x43b0_d7e5;
const MULT_A: u32 = 0x931e_8875;
const INIT_B: u32 = 0x8b51_f9dd;
const MULT_B: u32 = 0x58f3_8ded;
const MIX_MULT_L: u32 = 0xca01_f9dd;
const MIX_MULT_R: u32 = 0x4973_f715;
/// Half the width of a word: `uint32.itemsize * 8 // 2`.
const XSHIFT: u32 = 16;

/// A seed sequence: the entropy words, the spawn key and the mixed pool they produce.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SeedSequence {
    entropy: Vec<u32>,
    spawn_key: Vec<u32>,
    pool: [u32; POOL_SIZE],
}

fn hashmix(value: u32, hash_const: &mut u32) -> u32 {
    let mut value = value ^ *hash_const;
    *hash_const = hash_const.wrapping_mul(MULT_A);
    value = value.wrapping_mul(*hash_const);
    value ^ (value >> XSHIFT)
}

fn mix(x: u32, y: u32) -> u32 {
    let result = MIX_MULT_L.wrapping_mul(x).wrapping_sub(MIX_MULT_R.wrapping_mul(y));
    result ^ (result >> XSHIFT)
}

/// Splits a non-negative integer, given as little-endian bytes, into NumPy's little-endian
/// 32-bit words (`_int_to_uint32_array`): zero becomes `[0]`, leading zero words are dropped.
pub fn words_from_le_bytes(bytes: &[u8]) -> Vec<u32> {
    let mut words: Vec<u32> = bytes
        .chunks(4)
        .map(|c| {
            let mut w = [0u8; 4];
            w[..c.len()].copy_from_slice(c);
            u32::from_le_bytes(w)
        })
        .collect();
    while words.len() > 1 && *words.last().unwrap() == 0 {
        words.pop();
    }
    if words.is_empty() {
        words.push(0);
    }
    words
}

/// The words of an integer seed that fits in 128 bits.
pub fn words_from_u128(value: u128) -> Vec<u32> {
    words_from_le_bytes(&value.to_le_bytes())
}

impl SeedSequence {
    /// `SeedSequence(entropy, spawn_key=spawn_key)`, with each given as NumPy's 32-bit words.
    pub fn new(entropy: Vec<u32>, spawn_key: Vec<u32>) -> Self {
        let mut run = entropy.clone();
        if !spawn_key.is_empty() && run.len() < POOL_SIZE {
            run.resize(POOL_SIZE, 0);
        }
        run.extend_from_slice(&spawn_key);
        let pool = Self::mix_entropy(&run);
        SeedSequence { entropy, spawn_key, pool }
    }

    /// `SeedSequence(seed)` for an integer seed.
    pub fn from_u128(seed: u128) -> Self {
        Self::new(words_from_u128(seed), Vec::new())
    }

    /// `SeedSequence()` with fresh OS entropy, as NumPy draws it (128 random bits).
    /// Returns the sequence and the entropy as an integer (what Gymnasium reports as the seed).
    pub fn from_os_entropy() -> Result<(Self, u128), getrandom::Error> {
        let mut bytes = [0u8; ENTROPY_BITS / 8];
        getrandom::fill(&mut bytes)?;
        let value = u128::from_le_bytes(bytes);
        Ok((Self::from_u128(value), value))
    }

    /// The `i`-th child of `spawn()`, as `SeedSequence(entropy, spawn_key=spawn_key + (i,))`.
    pub fn child(&self, i: u32) -> Self {
        let mut key = self.spawn_key.clone();
        key.push(i);
        Self::new(self.entropy.clone(), key)
    }

    pub fn entropy_words(&self) -> &[u32] {
        &self.entropy
    }

    pub fn pool(&self) -> [u32; POOL_SIZE] {
        self.pool
    }

    fn mix_entropy(entropy: &[u32]) -> [u32; POOL_SIZE] {
        let mut mixer = [0u32; POOL_SIZE];
        let mut hash_const = INIT_A;
        for (i, slot) in mixer.iter_mut().enumerate() {
            let word = entropy.get(i).copied().unwrap_or(0);
            *slot = hashmix(word, &mut hash_const);
        }
        for i_src in 0..POOL_SIZE {
            for i_dst in 0..POOL_SIZE {
                if i_src != i_dst {
                    let h = hashmix(mixer[i_src], &mut hash_const);
                    mixer[i_dst] = mix(mixer[i_dst], h);
                }
            }
        }
        for &word in entropy.iter().skip(POOL_SIZE) {
            for slot in mixer.iter_mut() {
                let h = hashmix(word, &mut hash_const);
                *slot = mix(*slot, h);
            }
        }
        mixer
    }

    /// `generate_state(n_words, dtype=np.uint32)`.
    pub fn generate_state_u32(&self, n_words: usize) -> Vec<u32> {
        let mut hash_const = INIT_B;
        (0..n_words)
            .map(|i| {
                let mut v = self.pool[i % POOL_SIZE] ^ hash_const;
                hash_const = hash_const.wrapping_mul(MULT_B);
                v = v.wrapping_mul(hash_const);
                v ^ (v >> XSHIFT)
            })
            .collect()
    }

    /// `generate_state(n_words, dtype=np.uint64)`: pairs of 32-bit words, low word first.
    pub fn generate_state_u64(&self, n_words: usize) -> Vec<u64> {
        self.generate_state_u32(2 * n_words).chunks(2).map(|p| u64::from(p[0]) | (u64::from(p[1]) << 32)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn words_drop_leading_zeros_and_keep_zero() {
        assert_eq!(words_from_u128(0), vec![0]);
        assert_eq!(words_from_u128(5), vec![5]);
        assert_eq!(words_from_u128(1 << 32), vec![0, 1]);
    }

    #[test]
    fn spawn_key_changes_the_pool() {
        let parent = SeedSequence::from_u128(7);
        assert_ne!(parent.pool(), parent.child(0).pool());
        assert_ne!(parent.child(0).pool(), parent.child(1).pool());
    }

    #[test]
    fn numpy_seed_zero_state() {
        // np.random.SeedSequence(0).generate_state(4, np.uint32)
        let s = SeedSequence::from_u128(0).generate_state_u32(4);
        assert_eq!(s, vec![2968811710, 3677149159, 745650761, 2884920346]);
    }
}
