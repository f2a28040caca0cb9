//! Numbers as Gymnasium's Python steps hold them: a value and the type it has there (a
//! Python int or float, or a NumPy int, float32 or float64 scalar). Under NumPy 2's
//! promotion rules (NEP 50) the type decides the precision of every operation a value
//! enters, so an env whose arithmetic depends on the types it is given (an action's dtype,
//! a parameter set to a `np.float32`) computes with [`Num`]s, whose operations follow
//! those rules, and the bindings carry the type across ([`super::Value::Typed`]).

use super::libm::{np_trig_f32, Trig};
use super::Value;
use crate::error::{Error, Result};

/// The type a value has in Gymnasium's step, which decides the precision of what it meets.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Ty {
    /// A Python int: "weak", takes the other operand's type.
    PyInt,
    /// A Python float: weak, but makes a float of an integer.
    PyFloat,
    /// A NumPy integer scalar (an element of an integer array).
    Int,
    /// `np.float16`: NumPy computes each operation in float32 and rounds it to half.
    F16,
    /// `np.float32`.
    F32,
    /// `np.float64`.
    #[default]
    F64,
}

impl Ty {
    /// The type NumPy 2 computes `a op b` (and compares `a` with `b`) in.
    pub fn promote(a: Ty, b: Ty) -> Ty {
        use Ty::*;
        match (a, b) {
            _ if a == b => a,
            (PyInt, PyFloat) | (PyFloat, PyInt) => PyFloat,
            // An integer scalar with a Python float: NumPy's default float.
            (PyFloat, Int) | (Int, PyFloat) => F64,
            // A Python number takes the NumPy scalar's type.
            (PyInt | PyFloat, strong) | (strong, PyInt | PyFloat) => strong,
            (F16, F32) | (F32, F16) => F32,
            // Two different NumPy types (int64, float32, float64): float64.
            _ => F64,
        }
    }
}

impl Ty {
    /// The name of a float dtype a state array can have, as the bindings carry it.
    pub fn dtype_value(self) -> Value {
        Value::Str(
            match self {
                Ty::F16 => "float16",
                Ty::F32 => "float32",
                _ => "float64",
            }
            .into(),
        )
    }

    /// The dtype `v` names for a state array holding `values`: `"float64"`, or
    /// `"float32"`/`"float16"` when every value is one of that type (refused otherwise).
    pub fn state_dtype(v: &Value, values: &[f64]) -> Result<Ty> {
        let ty = match v {
            Value::Str(s) if s == "float64" => return Ok(Ty::F64),
            Value::Str(s) if s == "float32" => Ty::F32,
            Value::Str(s) if s == "float16" => Ty::F16,
            _ => return Err(Error::Value(format!("state_dtype: expected 'float64', 'float32' or 'float16', got {v}"))),
        };
        match values.iter().find(|&&x| Num::in_ty(x, ty).to_bits() != x.to_bits() && !x.is_nan()) {
            Some(x) => Err(Error::Value(format!("state_dtype: {x} is not a {v} value"))),
            None => Ok(ty),
        }
    }
}

/// A value as Gymnasium's step holds it: the number (exactly, as f64) and its type.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Num {
    pub value: f64,
    pub ty: Ty,
}

impl Num {
    pub const fn new(value: f64, ty: Ty) -> Num {
        Num { value, ty }
    }

    /// A Python float literal.
    pub const fn py(value: f64) -> Num {
        Num { value, ty: Ty::PyFloat }
    }

    /// The value rounded to the type: float32 values are rounded to float32.
    #[inline(always)]
    fn in_ty(value: f64, ty: Ty) -> f64 {
        match ty {
            Ty::F32 => value as f32 as f64,
            Ty::F16 => f16_round(value),
            _ => value,
        }
    }

    #[inline(always)]
    fn binary(self, other: Num, f32_op: fn(f32, f32) -> f32, f64_op: fn(f64, f64) -> f64) -> Num {
        let ty = Ty::promote(self.ty, other.ty);
        let value = match ty {
            Ty::F32 => f64::from(f32_op(self.value as f32, other.value as f32)),
            Ty::F16 => {
                let (a, b) = (Num::in_ty(self.value, ty) as f32, Num::in_ty(other.value, ty) as f32);
                f16_round(f64::from(f32_op(a, b)))
            }
            _ => f64_op(self.value, other.value),
        };
        Num { value, ty }
    }

    /// Both operands in the type they are compared in.
    #[inline(always)]
    fn pair(self, other: Num) -> (f64, f64) {
        let ty = Ty::promote(self.ty, other.ty);
        (Num::in_ty(self.value, ty), Num::in_ty(other.value, ty))
    }

    #[inline(always)]
    pub fn gt(self, other: Num) -> bool {
        let (a, b) = self.pair(other);
        a > b
    }

    #[inline(always)]
    pub fn lt(self, other: Num) -> bool {
        let (a, b) = self.pair(other);
        a < b
    }

    #[inline(always)]
    pub fn ge(self, other: Num) -> bool {
        let (a, b) = self.pair(other);
        a >= b
    }

    #[inline(always)]
    pub fn equals(self, other: Num) -> bool {
        let (a, b) = self.pair(other);
        a == b
    }
}

impl Num {
    /// `np.clip(self, low, high)`: in the type the three promote to (each rounded to it),
    /// [`np_clip`]; a NumPy scalar even of Python numbers (float64, or int64 of ints).
    #[inline]
    pub fn clip(self, low: Num, high: Num) -> Num {
        let ty = match Ty::promote(Ty::promote(self.ty, low.ty), high.ty) {
            Ty::PyFloat => Ty::F64,
            Ty::PyInt => Ty::Int,
            ty => ty,
        };
        Num::new(np_clip(Num::in_ty(self.value, ty), Num::in_ty(low.value, ty), Num::in_ty(high.value, ty)), ty)
    }

    /// `self ** 2`: an int's exact square, a float's the C library's `pow(x, 2)` in its
    /// precision (`powf` for float32; for float16 that, rounded to half, as NumPy's half
    /// power computes it).
    #[inline]
    pub fn square(self) -> Num {
        let value = match self.ty {
            Ty::PyInt | Ty::Int => self.value * self.value,
            Ty::F32 => f64::from(powf_2(self.value as f32)),
            Ty::F16 => f16_round(f64::from(powf_2(self.value as f32))),
            Ty::PyFloat | Ty::F64 => super::libm::py_square(self.value),
        };
        Num::new(value, self.ty)
    }

    /// `self % other` on floats (Python's and NumPy's floored remainder): the C `fmod` in
    /// the promoted precision (float16 through float32, as NumPy's half loop does), moved
    /// into the sign of `other`.
    #[inline]
    pub fn remainder(self, other: Num) -> Num {
        self.binary(other, floored_rem, floored_rem)
    }
}

/// `np.clip(x, low, high)` of one value, as NumPy's float loop computes it:
/// `min(max(x, low), high)` where `max(a, b)` is `a` if `a` is NaN or `a > b`, else `b`
/// (and `min` likewise), so NaN passes through and `high` wins when `low > high`.
#[inline(always)]
#[allow(clippy::eq_op)] // `x != x`: NaN, for any float type
pub fn np_clip<F: Copy + PartialOrd>(x: F, low: F, high: F) -> F {
    let v = if x != x || x > low { x } else { low };
    if v != v || v < high {
        v
    } else {
        high
    }
}

/// `powf(x, 2.0f)`, not folded into `x * x`.
#[inline(always)]
pub fn powf_2(x: f32) -> f32 {
    x.powf(std::hint::black_box(2.0))
}

/// NumPy's (and Python's) float `a % b`: `fmod(a, b)` moved into the sign of `b` by adding
/// `b` once, a zero taking the sign of `b`; a zero `b` gives `fmod`'s NaN.
#[inline(always)]
pub fn floored_rem<F>(a: F, b: F) -> F
where
    F: Copy + PartialOrd + std::ops::Rem<Output = F> + std::ops::Add<Output = F> + From<i8> + Signed,
{
    let zero = F::from(0);
    let m = a % b;
    if b == zero {
        m
    } else if m != zero {
        if (b < zero) != (m < zero) {
            m + b
        } else {
            m
        }
    } else {
        zero.copy_sign(b)
    }
}

/// `copysign` for [`floored_rem`]'s two float types.
pub trait Signed {
    fn copy_sign(self, sign: Self) -> Self;
}

impl Signed for f32 {
    #[inline(always)]
    fn copy_sign(self, sign: f32) -> f32 {
        self.copysign(sign)
    }
}

impl Signed for f64 {
    #[inline(always)]
    fn copy_sign(self, sign: f64) -> f64 {
        self.copysign(sign)
    }
}

impl std::ops::Add for Num {
    type Output = Num;
    #[inline(always)]
    fn add(self, other: Num) -> Num {
        self.binary(other, |a, b| a + b, |a, b| a + b)
    }
}

impl std::ops::Sub for Num {
    type Output = Num;
    #[inline(always)]
    fn sub(self, other: Num) -> Num {
        self.binary(other, |a, b| a - b, |a, b| a - b)
    }
}

impl std::ops::Neg for Num {
    type Output = Num;
    /// Python's `-x`, which keeps the type.
    #[inline(always)]
    fn neg(self) -> Num {
        Num { value: -self.value, ty: self.ty }
    }
}

impl std::ops::Div for Num {
    type Output = Num;
    #[inline(always)]
    fn div(self, other: Num) -> Num {
        self.binary(other, |a, b| a / b, |a, b| a / b)
    }
}

impl std::ops::Mul for Num {
    type Output = Num;
    #[inline(always)]
    fn mul(self, other: Num) -> Num {
        self.binary(other, |a, b| a * b, |a, b| a * b)
    }
}

/// The arithmetic a step is written once in, for three kinds of numbers: plain `f64` (the
/// float64 path every seeded episode takes, compiled as if written with `f64` alone), `f32`
/// (a float32 value among Python floats, such as Pendulum's float32 torque) and [`Num`]
/// (a state assigned by hand in float32 or float16, NumPy parameters: each operation in
/// the precision NumPy 2 gives it). An env's step generic over `Real` is one piece of code;
/// what it is given picks which kind it runs with.
pub trait Real:
    Copy
    + std::ops::Add<Output = Self>
    + std::ops::Sub<Output = Self>
    + std::ops::Mul<Output = Self>
    + std::ops::Div<Output = Self>
    + std::ops::Neg<Output = Self>
{
    /// A Python float (a literal or a float attribute): weak, it takes the other
    /// operand's precision.
    fn py(v: f64) -> Self;
    /// A Python int literal: weak, as a Python float, but an int to an int.
    fn int(v: f64) -> Self;
    /// A parameter as the env holds it (a Python number, or the NumPy scalar it was set
    /// to), or a value computed from parameters, as this kind of number meets it: for
    /// `f64`, its value, which float64 arithmetic promotes it to anyway; for `f32`, its
    /// value in float32 (exact for a Python number meeting a float32, or a float32 or
    /// float16 scalar: the caller keeps float64 and integer scalars away).
    fn param(n: Num) -> Self;
    /// `np.sin` of the value, in its precision.
    fn np_sin(self) -> Self;
    /// `np.cos` of the value, in its precision.
    fn np_cos(self) -> Self;
    /// `self < other`, compared in the precision NumPy compares them in.
    fn less(self, other: Self) -> bool;
    /// `self >= other`, likewise.
    fn at_least(self, other: Self) -> bool;
    /// `self == other`, likewise.
    fn equals(self, other: Self) -> bool;
    /// `self ** 2` ([`Num::square`]).
    fn square(self) -> Self;
    /// `np.clip(self, low, high)` ([`Num::clip`]).
    fn clip(self, low: Self, high: Self) -> Self;
    /// `self % other` on floats ([`Num::remainder`]).
    fn remainder(self, other: Self) -> Self;
    /// The value and its type.
    fn num(self) -> Num;
    /// The value, exactly.
    #[inline(always)]
    fn value(self) -> f64 {
        self.num().value
    }
}

impl Real for f64 {
    #[inline(always)]
    fn py(v: f64) -> f64 {
        v
    }
    #[inline(always)]
    fn int(v: f64) -> f64 {
        v
    }
    #[inline(always)]
    fn param(n: Num) -> f64 {
        n.value
    }
    #[inline(always)]
    fn np_sin(self) -> f64 {
        self.sin()
    }
    #[inline(always)]
    fn np_cos(self) -> f64 {
        self.cos()
    }
    #[inline(always)]
    fn less(self, other: f64) -> bool {
        self < other
    }
    #[inline(always)]
    fn at_least(self, other: f64) -> bool {
        self >= other
    }
    #[inline(always)]
    fn equals(self, other: f64) -> bool {
        self == other
    }
    #[inline(always)]
    fn square(self) -> f64 {
        super::libm::py_square(self)
    }
    #[inline(always)]
    fn clip(self, low: f64, high: f64) -> f64 {
        np_clip(self, low, high)
    }
    #[inline(always)]
    fn remainder(self, other: f64) -> f64 {
        floored_rem(self, other)
    }
    #[inline(always)]
    fn num(self) -> Num {
        Num::new(self, Ty::F64)
    }
}

impl Real for f32 {
    #[inline(always)]
    fn py(v: f64) -> f32 {
        v as f32
    }
    #[inline(always)]
    fn int(v: f64) -> f32 {
        v as f32
    }
    #[inline(always)]
    fn param(n: Num) -> f32 {
        debug_assert!(!matches!(n.ty, Ty::F64 | Ty::Int), "{n:?} would promote a float32 to float64");
        n.value as f32
    }
    #[inline(always)]
    fn np_sin(self) -> f32 {
        np_trig_f32(self, Trig::Sin)
    }
    #[inline(always)]
    fn np_cos(self) -> f32 {
        np_trig_f32(self, Trig::Cos)
    }
    #[inline(always)]
    fn less(self, other: f32) -> bool {
        self < other
    }
    #[inline(always)]
    fn at_least(self, other: f32) -> bool {
        self >= other
    }
    #[inline(always)]
    fn equals(self, other: f32) -> bool {
        self == other
    }
    #[inline(always)]
    fn square(self) -> f32 {
        powf_2(self)
    }
    #[inline(always)]
    fn clip(self, low: f32, high: f32) -> f32 {
        np_clip(self, low, high)
    }
    #[inline(always)]
    fn remainder(self, other: f32) -> f32 {
        floored_rem(self, other)
    }
    #[inline(always)]
    fn num(self) -> Num {
        Num::new(f64::from(self), Ty::F32)
    }
}

impl Num {
    /// `np.sin`/`np.cos` of the value: float32 as NumPy's float32 loop computes it
    /// ([`np_trig_f32`]), float16 that rounded to half (what NumPy's half loop gives for
    /// a scalar: measured equal on every finite half), anything else the C library's
    /// float64 function, as a `np.float64`.
    #[inline]
    pub fn np_trig(self, f: Trig) -> Num {
        match self.ty {
            Ty::F32 => Num::new(f64::from(np_trig_f32(self.value as f32, f)), Ty::F32),
            Ty::F16 => Num::new(f16_round(f64::from(np_trig_f32(self.value as f32, f))), Ty::F16),
            _ => Num::new(
                match f {
                    Trig::Sin => self.value.sin(),
                    Trig::Cos => self.value.cos(),
                },
                Ty::F64,
            ),
        }
    }
}

impl Real for Num {
    #[inline(always)]
    fn py(v: f64) -> Num {
        Num::py(v)
    }
    #[inline(always)]
    fn int(v: f64) -> Num {
        Num::new(v, Ty::PyInt)
    }
    #[inline(always)]
    fn param(n: Num) -> Num {
        n
    }
    #[inline(always)]
    fn np_sin(self) -> Num {
        self.np_trig(Trig::Sin)
    }
    #[inline(always)]
    fn np_cos(self) -> Num {
        self.np_trig(Trig::Cos)
    }
    #[inline(always)]
    fn less(self, other: Num) -> bool {
        self.lt(other)
    }
    #[inline(always)]
    fn at_least(self, other: Num) -> bool {
        self.ge(other)
    }
    #[inline(always)]
    fn equals(self, other: Num) -> bool {
        Num::equals(self, other)
    }
    #[inline(always)]
    fn square(self) -> Num {
        Num::square(self)
    }
    #[inline(always)]
    fn clip(self, low: Num, high: Num) -> Num {
        Num::clip(self, low, high)
    }
    #[inline(always)]
    fn remainder(self, other: Num) -> Num {
        Num::remainder(self, other)
    }
    #[inline(always)]
    fn num(self) -> Num {
        self
    }
}

/// `x` rounded to the nearest IEEE half-precision value (ties to even; beyond the largest,
/// 65504, infinite), as NumPy's `npy_double_to_half` rounds it; NaN stays NaN.
pub fn f16_round(x: f64) -> f64 {
    if !x.is_finite() || x == 0.0 {
        return x;
    }
    let a = x.abs();
    if a >= 65520.0 {
        return f64::INFINITY.copysign(x);
    }
    // The spacing of halves near `a`: 2^(e - 10) for normal halves, 2^-24 below 2^-14.
    let e = ((a.to_bits() >> 52) as i32 - 1023).max(-14);
    let quantum = f64::from_bits(((e - 10 + 1023) as u64) << 52);
    ((a / quantum).round_ties_even() * quantum).copysign(x)
}

impl Num {
    /// The number as the bindings carry it: a Python int or float as such, a NumPy
    /// scalar as [`Value::Typed`].
    pub fn to_value(self) -> Value {
        match self.ty {
            Ty::PyInt if self.value.fract() == 0.0 && self.value.abs() < 9.2e18 => Value::Int(self.value as i64),
            Ty::PyInt | Ty::PyFloat => Value::Float(self.value),
            _ => Value::Typed(self),
        }
    }

    /// The number of a value: an int (or bool) is a Python int, a float a Python float, a
    /// NumPy scalar keeps its type. Anything else is refused, naming `what`.
    pub fn from_value(v: &Value, what: &str) -> Result<Num> {
        match *v {
            Value::Typed(n) => Ok(n),
            Value::Int(i) => Ok(Num::new(i as f64, Ty::PyInt)),
            Value::Bool(b) => Ok(Num::new(f64::from(u8::from(b)), Ty::PyInt)),
            Value::Float(f) => Ok(Num::py(f)),
            _ => Err(Error::Type(format!("{what}: expected a number, got {v}"))),
        }
    }
}

/// A [`Num`] parameter `$($path).+` of `$t`, named `$name`, keeping the type it is given
/// (NaN refused, as [`crate::envs::Value::to_param_f64`] refuses it).
#[macro_export]
macro_rules! num_field {
    ($t:ty, $name:literal, $($path:ident).+) => {
        $crate::envs::Field::<$t> {
            name: $name,
            get: |p| p.$($path).+.to_value(),
            set: |p, v| {
                v.to_param_f64($name)?;
                p.$($path).+ = $crate::envs::num::Num::from_value(v, $name)?;
                Ok(())
            },
        }
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn promotion_follows_nep_50() {
        use Ty::*;
        assert_eq!(Ty::promote(F32, PyFloat), F32);
        assert_eq!(Ty::promote(PyInt, F32), F32);
        assert_eq!(Ty::promote(F32, F64), F64);
        assert_eq!(Ty::promote(Int, PyFloat), F64);
        assert_eq!(Ty::promote(PyInt, PyFloat), PyFloat);
        assert_eq!(Ty::promote(Int, F32), F64);
        // np.float32(0.1) == 0.1 holds: the Python float is rounded to float32 first.
        assert!(Num::new(0.1f32 as f64, F32).equals(Num::py(0.1)));
        assert!(!Num::new(0.1f32 as f64, F64).equals(Num::py(0.1)));
    }

    #[test]
    fn float32_arithmetic_rounds_each_operation() {
        let a = Num::new(3.0, Ty::F32);
        let p = a * Num::py(0.1);
        assert_eq!(p.ty, Ty::F32);
        assert_eq!(p.value, f64::from(3.0f32 * 0.1f32));
    }

    #[test]
    fn halves_round_as_numpy_rounds_them() {
        assert_eq!(f16_round(1.0), 1.0);
        assert_eq!(f16_round(0.1), 0.0999755859375);
        assert_eq!(f16_round(65504.0), 65504.0);
        assert_eq!(f16_round(65519.0), 65504.0);
        assert_eq!(f16_round(65520.0), f64::INFINITY);
        assert_eq!(f16_round(-1e-8), -0.0);
        assert_eq!(f16_round(6e-8), 2f64.powi(-24));
        // Ties go to even: 1 + 2^-11 lies halfway between 1 and 1 + 2^-10.
        assert_eq!(f16_round(1.0 + 2f64.powi(-11)), 1.0);
        assert_eq!(f16_round(1.0 + 3.0 * 2f64.powi(-11)), 1.0 + 2f64.powi(-9));
        let h = Num::new(f16_round(0.7), Ty::F16) * Num::py(0.0015);
        assert_eq!(h.ty, Ty::F16);
        assert_eq!(h.value, f16_round(f64::from(f16_round(0.7) as f32 * f16_round(0.0015) as f32)));
    }

    #[test]
    fn clip_square_and_remainder_keep_numpys_types() {
        let x = Num::new(f64::from(7.3f32), Ty::F32);
        let c = x.clip(Num::new(-8.0, Ty::PyInt), Num::new(1.5, Ty::PyFloat));
        assert_eq!(c, Num::new(1.5, Ty::F32));
        // np.clip of Python numbers is a NumPy scalar; a float64 bound promotes.
        assert_eq!(Num::py(3.0).clip(Num::py(0.0), Num::py(1.0)).ty, Ty::F64);
        assert_eq!(x.clip(Num::new(0.0, Ty::F64), Num::py(9.0)).ty, Ty::F64);
        assert_eq!(x.square(), Num::new(f64::from(7.3f32.powf(2.0)), Ty::F32));
        assert_eq!(Num::new(3.0, Ty::PyInt).square(), Num::new(9.0, Ty::PyInt));
        // Floored: the sign of the divisor, in float32 for a float32 operand.
        let r = Num::new(-1.0, Ty::F32).remainder(Num::py(std::f64::consts::TAU));
        assert_eq!(r, Num::new(f64::from(-1.0f32 + std::f64::consts::TAU as f32), Ty::F32));
        assert_eq!(floored_rem(-3.0f64, 3.0).to_bits(), 0.0f64.to_bits());
        assert_eq!(floored_rem(3.0f64, -3.0).to_bits(), (-0.0f64).to_bits());
        assert!(floored_rem(1.0f32, 0.0).is_nan());
    }

    #[test]
    fn numbers_cross_as_values_with_their_types() {
        for n in [Num::new(2.0, Ty::PyInt), Num::py(0.5), Num::new(0.25, Ty::F32), Num::new(3.0, Ty::Int)] {
            assert_eq!(Num::from_value(&n.to_value(), "x"), Ok(n));
        }
        assert_eq!(Num::new(2.0, Ty::PyInt).to_value(), Value::Int(2));
        assert!(Num::from_value(&Value::Str("10".into()), "g").is_err());
    }
}
