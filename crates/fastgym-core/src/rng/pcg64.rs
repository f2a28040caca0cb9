//! NumPy's `PCG64` bit generator: a 128-bit LCG with the XSL-RR output function,
//! including NumPy's way of handing out 32-bit values (one 64-bit draw serves two).

use super::SeedSequence;

/// The 128-bit LCG multiplier (`PCG_DEFAULT_MULTIPLIER_128`).
pub const MULTIPLIER: u128 = 0x2360_ED05_1FC6_5DA4_4385_DF64_9FCC_F645;

/// The full state of NumPy's PCG64, as its `bit_generator.state` dict holds it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Pcg64 {
    /// LCG state (`state["state"]["state"]`).
    pub state: u128,
    /// LCG increment, always odd (`state["state"]["inc"]`).
    pub inc: u128,
    /// Whether the upper half of the last 64-bit draw is waiting (`has_uint32`).
    pub has_uint32: bool,
    /// The waiting upper half (`uinteger`).
    pub uinteger: u32,
}

impl Pcg64 {
    /// `pcg64_set_seed(initstate, initseq)`.
    pub fn from_seed_parts(initstate: u128, initseq: u128) -> Self {
        let mut rng = Pcg64 { state: 0, inc: (initseq << 1) | 1, has_uint32: false, uinteger: 0 };
        rng.step();
        rng.state = rng.state.wrapping_add(initstate);
        rng.step();
        rng
    }

    /// `PCG64(seed_seq)`: four 64-bit words from the sequence give the state and the stream.
    pub fn from_seed_sequence(seq: &SeedSequence) -> Self {
        let v = seq.generate_state_u64(4);
        let initstate = (u128::from(v[0]) << 64) | u128::from(v[1]);
        let initseq = (u128::from(v[2]) << 64) | u128::from(v[3]);
        Self::from_seed_parts(initstate, initseq)
    }

    #[inline(always)]
    fn step(&mut self) {
        self.state = self.state.wrapping_mul(MULTIPLIER).wrapping_add(self.inc);
    }

    /// The next 64-bit output: advance, then XOR-fold the state and rotate by its top six bits.
    #[inline(always)]
    pub fn next_u64(&mut self) -> u64 {
        self.step();
        let s = self.state;
        let folded = ((s >> 64) as u64) ^ (s as u64);
        folded.rotate_right((s >> 122) as u32)
    }

    /// The next 32-bit output: the low half of a fresh 64-bit draw, keeping the high half
    /// for the following call, exactly as NumPy's `pcg64_next32` does.
    #[inline(always)]
    pub fn next_u32(&mut self) -> u32 {
        if self.has_uint32 {
            self.has_uint32 = false;
            return self.uinteger;
        }
        let next = self.next_u64();
        self.has_uint32 = true;
        self.uinteger = (next >> 32) as u32;
        next as u32
    }

    /// A double in [0, 1) from the top 53 bits of a 64-bit draw.
    #[inline(always)]
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / 9_007_199_254_740_992.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn halves_of_one_draw_serve_two_u32_calls() {
        let mut a = Pcg64::from_seed_sequence(&SeedSequence::from_u128(3));
        let mut b = a;
        let x = a.next_u64();
        assert_eq!(b.next_u32(), x as u32);
        assert_eq!(b.next_u32(), (x >> 32) as u32);
        assert_eq!((a.state, a.has_uint32), (b.state, b.has_uint32));
    }

    #[test]
    fn numpy_seed_zero_first_draw() {
        // np.random.PCG64(0).random_raw()
        let mut rng = Pcg64::from_seed_sequence(&SeedSequence::from_u128(0));
        assert_eq!(rng.next_u64(), 0xa30f_ebcf_d9c2_825f);
    }
}
