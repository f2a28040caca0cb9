//! The C library's and NumPy's arithmetic as Python and NumPy call it, where the envs need
//! it bit for bit: `x**2` on a float is `pow(x, 2.0)`, which is not always `x * x`; and
//! NumPy's float32 `np.sin`/`np.cos` are its own SIMD algorithm, not `sinf`/`cosf`.

/// The C library's `pow(x, 2.0)`, exactly (`math.pow(x, 2)`, and `x**2` on Python floats
/// and NumPy float64 scalars).
///
/// glibc's `pow` and `x * x` differ in the last bit for about one input in a thousand, so
/// the product alone will not do; but calling `pow` (some 20 ns: most of a classic-control step's
/// cost once) is only needed near a tie. glibc's `pow` is within 0.54 ULP of the exact value (its source's bound), so
/// where the exact square `x * x + lo` lies less than 0.46 ULP from the rounded `x * x`,
/// `pow` must return that same `x * x`; only the rest (about one input in ten, values far
/// from 1, and inexact squares next to a power of two) call `pow` itself.
#[inline(always)]
pub fn py_square(x: f64) -> f64 {
    let h = x * x;
    let a = x.abs();
    // The bound is glibc's: with another C library (MinGW is "gnu" too), always ask it.
    if cfg!(all(target_os = "linux", target_env = "gnu")) && a > 1e-100 && a < 1e100 {
        // Dekker's exact product: x = xh + xl with 26-bit halves, x * x = h + lo exactly.
        let c = 134_217_729.0 * x;
        let xh = c - (c - x);
        let xl = x - xh;
        let lo = ((xh * xh - h) + 2.0 * xh * xl) + xl * xl;
        let bits = h.to_bits();
        let ulp = f64::from_bits(((bits >> 52) - 52) << 52);
        // An exact square (lo == 0; the link constants' are) is what `pow` returns too;
        // next to a power of two the neighbour below is nearer, so those go to `pow`.
        if lo == 0.0 || (bits & ((1 << 52) - 1) != 0 && lo.abs() < SQUARE_TIE_MARGIN * ulp) {
            return h;
        }
    }
    // The exponent is hidden from the optimiser, which would otherwise make this `x * x`.
    x.powf(std::hint::black_box(2.0))
}

/// How close to a tie (in ULP of `x * x`) [`py_square`] leaves to `pow`: 0.5 - 0.54 + 0.5
/// would be exact by glibc's bound; this keeps a little more.
const SQUARE_TIE_MARGIN: f64 = 0.45;

// ---------------------------------------------------------------------------------------
// NumPy's float32 sine and cosine.
//
// On x86-64 with AVX2 and FMA (and on AVX-512), and on AArch64, NumPy 2 computes float32
// `np.sin`/`np.cos` with its own vectorised algorithm: Cody-Waite reduction of `x` by a
// multiple of pi/2 in three fused multiply-adds, then a minimax polynomial for sine or
// cosine on [-pi/4, pi/4] chosen (and negated) by the quadrant. Arguments beyond the range
// where the reduction is accurate go to the C library's `sinf`/`cosf`. The functions below
// do that arithmetic one element at a time, with `mul_add` as the fused multiply-add, and so
// give NumPy's bits. Without FMA NumPy calls `sinf`/`cosf` for everything, as these do too.

/// `2 / pi` rounded to float32 (`0x1.45f306p-1`).
const TWO_OVER_PI: f32 = f32::from_bits(0x3f22_f983);
/// `-pi/2` split in three float32 parts for the reduction (`-0x1.921fb0p+0`,
/// `-0x1.5110b4p-22`, `-0x1.846988p-48`).
const PIO2_HIGH: f32 = f32::from_bits(0xbfc9_0fd8);
const PIO2_MED: f32 = f32::from_bits(0xb4a8_885a);
const PIO2_LOW: f32 = f32::from_bits(0xa7c2_34c4);
/// Adding and subtracting `1.5 * 2^23` rounds a float32 to the nearest integer.
const RINT_MAGIC: f32 = 12_582_912.0;
/// Largest `|x|` the reduction serves: 71476.0625 for cosine, 117435.992 for sine (NumPy's
/// literals, kept as written).
#[allow(clippy::excessive_precision)]
const MAX_REDUCED_COS: f32 = 71_476.062_5;
#[allow(clippy::excessive_precision)]
const MAX_REDUCED_SIN: f32 = 117_435.992;
/// Cosine on [-pi/4, pi/4]: `1 + c2 x² + c4 x⁴ + c6 x⁶ + c8 x⁸` (`0x1.98e616p-16`,
/// `-0x1.6c06dcp-10`, `0x1.55553cp-5`, `-0x1p-1`, `0x1p+0`).
const COS_C8: f32 = f32::from_bits(0x37cc_730b);
const COS_C6: f32 = f32::from_bits(0xbab6_036e);
const COS_C4: f32 = f32::from_bits(0x3d2a_aa9e);
const COS_C2: f32 = -0.5;
const COS_C0: f32 = 1.0;
/// Sine on [-pi/4, pi/4]: `x + s3 x³ + s5 x⁵ + s7 x⁷ + s9 x⁹` (`0x1.7d3bbcp-19`,
/// `-0x1.a06bbap-13`, `0x1.11119ap-7`, `-0x1.555556p-3`).
const SIN_S9: f32 = f32::from_bits(0x363e_9dde);
const SIN_S7: f32 = f32::from_bits(0xb950_35dd);
const SIN_S5: f32 = f32::from_bits(0x3c08_88cd);
const SIN_S3: f32 = f32::from_bits(0xbe2a_aaab);

/// Whether NumPy's vectorised float32 sine/cosine runs on this machine (it needs fused
/// multiply-add: NumPy's AVX2/FMA3 or AVX-512 builds on x86-64, NEON on AArch64).
fn numpy_uses_simd_trig() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        crate::has_avx2_fma()
    }
    #[cfg(target_arch = "aarch64")]
    {
        true
    }
    #[cfg(not(any(target_arch = "x86_64", target_arch = "aarch64")))]
    {
        false
    }
}

/// Which of NumPy's float32 functions [`np_trig_f32`] computes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Trig {
    Sin,
    Cos,
}

/// `np.sin`/`np.cos` of a float32 (scalar or array element), bit for bit (see above).
#[inline]
pub fn np_trig_f32(x: f32, op: Trig) -> f32 {
    if x.is_nan() {
        return f32::NAN;
    }
    let max = if op == Trig::Cos { MAX_REDUCED_COS } else { MAX_REDUCED_SIN };
    if !numpy_uses_simd_trig() || x.abs() > max {
        return if op == Trig::Cos { x.cos() } else { x.sin() };
    }
    // NumPy's `x * (2/pi)` then `+ magic` is compiled into one fused multiply-add.
    let quadrant = x.mul_add(TWO_OVER_PI, RINT_MAGIC) - RINT_MAGIC;
    let mut r = quadrant.mul_add(PIO2_HIGH, x);
    r = quadrant.mul_add(PIO2_MED, r);
    r = quadrant.mul_add(PIO2_LOW, r);
    let r2 = r * r;
    let cos = COS_C8.mul_add(r2, COS_C6).mul_add(r2, COS_C4).mul_add(r2, COS_C2).mul_add(r2, COS_C0);
    let sin = SIN_S9.mul_add(r2, SIN_S7).mul_add(r2, SIN_S5).mul_add(r2, SIN_S3).mul_add(r2, 0.0).mul_add(r, r);
    let q = quadrant as i32 + i32::from(op == Trig::Cos);
    let v = if q & 1 == 0 { sin } else { cos };
    if q & 2 == 2 {
        0.0 - v
    } else {
        v
    }
}

/// `np.cos` on a float32 scalar or array, bit for bit (see the notes above).
#[inline]
pub fn np_cos_f32(x: f32) -> f32 {
    np_trig_f32(x, Trig::Cos)
}

/// `np.sin` on a float32 scalar or array, bit for bit.
#[inline]
pub fn np_sin_f32(x: f32) -> f32 {
    np_trig_f32(x, Trig::Sin)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Generator;
    use std::f64::consts::PI;

    /// `m * 2^e` for an integer mantissa, exactly.
    fn hex(m: u32, e: i32) -> f32 {
        (f64::from(m) * 2f64.powi(e)) as f32
    }

    #[test]
    fn numpy_trig_constants_are_the_hex_floats() {
        assert_eq!(TWO_OVER_PI, hex(0x145f306, -25));
        assert_eq!(PIO2_HIGH, -hex(0x1921fb0, -24));
        assert_eq!(PIO2_MED, -hex(0x15110b4, -46));
        assert_eq!(PIO2_LOW, -hex(0x1846988, -72));
        assert_eq!(COS_C8, hex(0x198e616, -40));
        assert_eq!(COS_C6, -hex(0x16c06dc, -34));
        assert_eq!(COS_C4, hex(0x155553c, -29));
        assert_eq!(SIN_S9, hex(0x17d3bbc, -43));
        assert_eq!(SIN_S7, -hex(0x1a06bba, -37));
        assert_eq!(SIN_S5, hex(0x111119a, -31));
        assert_eq!(SIN_S3, -hex(0x1555556, -27));
    }

    #[test]
    fn numpy_trig_is_close_to_the_true_values() {
        let mut x = -100.0f32;
        while x < 100.0 {
            let (c, s) = (f64::from(x).cos(), f64::from(x).sin());
            assert!((f64::from(np_cos_f32(x)) - c).abs() < 3e-7, "cos {x}");
            assert!((f64::from(np_sin_f32(x)) - s).abs() < 3e-7, "sin {x}");
            x += 0.0137;
        }
        assert_eq!(np_sin_f32(-0.0).to_bits(), (-0.0f32).to_bits());
        assert_eq!(np_cos_f32(0.0), 1.0);
        assert!(np_cos_f32(f32::NAN).is_nan() && np_sin_f32(f32::INFINITY).is_nan());
    }

    #[test]
    fn py_square_is_the_c_librarys_pow_bit_for_bit() {
        let mut rng = Generator::from_seed(11);
        let mut through_pow = 0;
        let specials =
            [0.0, -0.0, 1.0, -1.0, 2.0, 0.5, 1e-101, 1e101, f64::MIN_POSITIVE, f64::MAX, f64::INFINITY, f64::NAN];
        for &x in &specials {
            let want = x.powf(std::hint::black_box(2.0));
            assert!(py_square(x).to_bits() == want.to_bits() || (want.is_nan() && py_square(x).is_nan()), "{x}");
        }
        // Exact squares (26-bit values such as the links' 0.5 and 1.0).
        for k in 0..200_000u64 {
            let x = ((k | (1 << 25)) as f64) * 2f64.powi((k % 40) as i32 - 45);
            assert_eq!(py_square(x).to_bits(), x.powf(std::hint::black_box(2.0)).to_bits(), "{x:e}");
        }
        for k in 0..2_000_000 {
            // Angles and velocities of every size the dynamics see, and far beyond.
            let scale = [1e-3, 1.0, 4.0 * PI, 9.0 * PI, 1e6][k % 5];
            let x = rng.uniform(-scale, scale);
            let want = x.powf(std::hint::black_box(2.0));
            assert_eq!(py_square(x).to_bits(), want.to_bits(), "{x:e}");
            through_pow += usize::from((x * x).to_bits() != want.to_bits());
        }
        assert!(through_pow > 100, "the inputs include squares where pow and x * x differ");
    }
}
