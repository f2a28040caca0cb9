//! The C library's arithmetic as Python and NumPy call it, where the envs need it bit for
//! bit: `x**2` on a float is `pow(x, 2.0)`, which is not always `x * x`.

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Generator;
    use std::f64::consts::PI;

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
