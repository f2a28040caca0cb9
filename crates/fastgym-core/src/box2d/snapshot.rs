//! A world, and an env's state around it, as a flat list of 32-bit words and back, bit for
//! bit: what the generic bindings pickle, so that a copy of an env continues exactly as the
//! original (every float kept as its bits, the lists in their order, the solver's warm-start
//! impulses and the time-of-impact flags included).
//!
//! Each struct is written and read with all its fields named (an exhaustive pattern and an
//! exhaustive literal), so a field added to a struct and not to its line here is a compile
//! error rather than a field the copy silently loses. A list of words that does not read
//! back (too short, too long, a bool that is not 0 or 1, an index past its storage) is
//! refused: [`Words::take`] gives None.

use super::collision::{Manifold, ManifoldPoint, ManifoldType, Polygon, Shape, POLYGON_CAPACITY};
use super::math::{Aabb, Mat33, Rot, Sweep, Transform, Vec2, Vec3};

/// Reads words in order.
pub struct Reader<'a> {
    words: &'a [u32],
    at: usize,
}

impl<'a> Reader<'a> {
    pub fn new(words: &'a [u32]) -> Reader<'a> {
        Reader { words, at: 0 }
    }

    pub fn word(&mut self) -> Option<u32> {
        let w = *self.words.get(self.at)?;
        self.at += 1;
        Some(w)
    }

    /// Whether every word was read.
    pub fn done(&self) -> bool {
        self.at == self.words.len()
    }
}

/// A value that is written as words and read back as the same value.
pub trait Words: Sized {
    fn put(&self, out: &mut Vec<u32>);
    fn take(r: &mut Reader) -> Option<Self>;
}

/// `value` as words.
pub fn to_words<T: Words>(value: &T) -> Vec<u32> {
    let mut out = Vec::new();
    value.put(&mut out);
    out
}

/// The value `words` hold, if they hold exactly one.
pub fn from_words<T: Words>(words: &[u32]) -> Option<T> {
    let mut r = Reader::new(words);
    let v = T::take(&mut r)?;
    r.done().then_some(v)
}

/// Words as a hex string (eight digits a word).
pub fn to_hex(words: &[u32]) -> String {
    let mut s = String::with_capacity(words.len() * 8);
    for w in words {
        s.push_str(&format!("{w:08x}"));
    }
    s
}

/// The words of [`to_hex`]'s string.
pub fn from_hex(s: &str) -> Option<Vec<u32>> {
    if !s.len().is_multiple_of(8) || !s.is_ascii() {
        return None;
    }
    (0..s.len() / 8).map(|i| u32::from_str_radix(&s[8 * i..8 * i + 8], 16).ok()).collect()
}

/// `value` as the hex string of its words: an env's state field `snapshot`, the whole state.
pub fn to_snapshot<T: Words>(value: &T) -> String {
    to_hex(&to_words(value))
}

/// The value [`to_snapshot`] wrote (`env` names the env in the error).
pub fn from_snapshot<T: Words>(v: &crate::envs::Value, env: &str) -> crate::error::Result<T> {
    let bad =
        || crate::error::Error::Value(format!("snapshot: expected the string a {env}'s state field `snapshot` gives"));
    let crate::envs::Value::Str(hex) = v else { return Err(bad()) };
    let words = from_hex(hex).ok_or_else(bad)?;
    from_words(&words).ok_or_else(bad)
}

/// The setter of `name`, a read-only view of a state beside its `snapshot`: it takes only the
/// value `get` gives already (so that a pickle, which sets every field after `snapshot`,
/// loads) and refuses any other.
pub fn keep_view<S>(
    s: &S,
    v: &crate::envs::Value,
    name: &str,
    get: fn(&S) -> crate::envs::Value,
) -> crate::error::Result<()> {
    if *v == get(s) {
        Ok(())
    } else {
        Err(crate::error::Error::Value(format!(
            "{name} is read-only: it is a view of the state (the whole state is `snapshot`)"
        )))
    }
}

macro_rules! small_uint {
    ($($t:ty),*) => {$(
        impl Words for $t {
            fn put(&self, out: &mut Vec<u32>) {
                out.push(u32::from(*self));
            }
            fn take(r: &mut Reader) -> Option<Self> {
                <$t>::try_from(r.word()?).ok()
            }
        }
    )*};
}
small_uint!(u8, u16, u32);

impl Words for usize {
    fn put(&self, out: &mut Vec<u32>) {
        out.push(u32::try_from(*self).unwrap_or(u32::MAX));
    }
    fn take(r: &mut Reader) -> Option<Self> {
        let w = r.word()?;
        (w != u32::MAX).then_some(w as usize)
    }
}

impl Words for i32 {
    fn put(&self, out: &mut Vec<u32>) {
        out.push(*self as u32);
    }
    fn take(r: &mut Reader) -> Option<Self> {
        Some(r.word()? as i32)
    }
}

impl Words for u64 {
    fn put(&self, out: &mut Vec<u32>) {
        out.push(*self as u32);
        out.push((*self >> 32) as u32);
    }
    fn take(r: &mut Reader) -> Option<Self> {
        Some(u64::from(r.word()?) | u64::from(r.word()?) << 32)
    }
}

impl Words for i64 {
    fn put(&self, out: &mut Vec<u32>) {
        (*self as u64).put(out);
    }
    fn take(r: &mut Reader) -> Option<Self> {
        Some(u64::take(r)? as i64)
    }
}

impl Words for f32 {
    fn put(&self, out: &mut Vec<u32>) {
        out.push(self.to_bits());
    }
    fn take(r: &mut Reader) -> Option<Self> {
        Some(f32::from_bits(r.word()?))
    }
}

impl Words for f64 {
    fn put(&self, out: &mut Vec<u32>) {
        self.to_bits().put(out);
    }
    fn take(r: &mut Reader) -> Option<Self> {
        Some(f64::from_bits(u64::take(r)?))
    }
}

impl Words for bool {
    fn put(&self, out: &mut Vec<u32>) {
        out.push(u32::from(*self));
    }
    fn take(r: &mut Reader) -> Option<Self> {
        match r.word()? {
            0 => Some(false),
            1 => Some(true),
            _ => None,
        }
    }
}

impl<T: Words> Words for Option<T> {
    fn put(&self, out: &mut Vec<u32>) {
        match self {
            None => out.push(0),
            Some(v) => {
                out.push(1);
                v.put(out);
            }
        }
    }
    fn take(r: &mut Reader) -> Option<Self> {
        match r.word()? {
            0 => Some(None),
            1 => Some(Some(T::take(r)?)),
            _ => None,
        }
    }
}

impl<T: Words, const N: usize> Words for [T; N] {
    fn put(&self, out: &mut Vec<u32>) {
        for v in self {
            v.put(out);
        }
    }
    fn take(r: &mut Reader) -> Option<Self> {
        let items: Vec<T> = (0..N).map(|_| T::take(r)).collect::<Option<_>>()?;
        items.try_into().ok()
    }
}

/// A list of any length: its count, then its items (only those it holds).
impl<T: Words> Words for Vec<T> {
    fn put(&self, out: &mut Vec<u32>) {
        self.len().put(out);
        for v in self {
            v.put(out);
        }
    }
    fn take(r: &mut Reader) -> Option<Self> {
        // Items are read one by one (no allocation sized by the count read): a count past
        // the words left fails at the end of the words.
        let n = usize::take(r)?;
        (0..n).map(|_| T::take(r)).collect()
    }
}

impl<A: Words, B: Words> Words for (A, B) {
    fn put(&self, out: &mut Vec<u32>) {
        self.0.put(out);
        self.1.put(out);
    }
    fn take(r: &mut Reader) -> Option<Self> {
        Some((A::take(r)?, B::take(r)?))
    }
}

/// `impl Words` for a struct, naming every field: `words_struct!(Vec2 { x, y });`, or with
/// a check of the value read: `words_struct!(World { ... } where check);` (`check(&World) -> bool`).
macro_rules! words_struct {
    ($t:ident { $($f:ident),* $(,)? } where $check:path) => {
        impl $crate::box2d::snapshot::Words for $t {
            fn put(&self, out: &mut Vec<u32>) {
                let $t { $($f),* } = self;
                $( $crate::box2d::snapshot::Words::put($f, out); )*
            }
            fn take(r: &mut $crate::box2d::snapshot::Reader) -> Option<Self> {
                let v = $t { $($f: $crate::box2d::snapshot::Words::take(r)?),* };
                $check(&v).then_some(v)
            }
        }
    };
    ($($t:ident { $($f:ident),* $(,)? });* $(;)?) => {$(
        impl $crate::box2d::snapshot::Words for $t {
            fn put(&self, out: &mut Vec<u32>) {
                let $t { $($f),* } = self;
                $( $crate::box2d::snapshot::Words::put($f, out); )*
            }
            fn take(r: &mut $crate::box2d::snapshot::Reader) -> Option<Self> {
                Some($t { $($f: $crate::box2d::snapshot::Words::take(r)?),* })
            }
        }
    )*};
}
pub(crate) use words_struct;

/// `impl Words` for a field-less enum, by the index of its variant.
macro_rules! words_enum {
    ($t:ident { $($v:ident),* $(,)? }) => {
        impl $crate::box2d::snapshot::Words for $t {
            fn put(&self, out: &mut Vec<u32>) {
                let all = [$($t::$v),*];
                out.push(all.iter().position(|v| v == self).unwrap_or(0) as u32);
            }
            fn take(r: &mut $crate::box2d::snapshot::Reader) -> Option<Self> {
                [$($t::$v),*].get(r.word()? as usize).copied()
            }
        }
    };
}
pub(crate) use words_enum;

words_struct! {
    Vec2 { x, y };
    Vec3 { x, y, z };
    Mat33 { ex, ey, ez };
    Rot { s, c };
    Transform { p, q };
    Sweep { local_center, c0, c, a0, a, alpha0 };
    Aabb { lower, upper };
    ManifoldPoint { local_point, normal_impulse, tangent_impulse, id };
}
words_enum!(ManifoldType { Circles, FaceA, FaceB });

impl Words for Manifold {
    fn put(&self, out: &mut Vec<u32>) {
        let Manifold { points, local_normal, local_point, kind, point_count } = self;
        points.put(out);
        local_normal.put(out);
        local_point.put(out);
        kind.put(out);
        point_count.put(out);
    }
    fn take(r: &mut Reader) -> Option<Self> {
        let m = Manifold {
            points: Words::take(r)?,
            local_normal: Words::take(r)?,
            local_point: Words::take(r)?,
            kind: Words::take(r)?,
            point_count: Words::take(r)?,
        };
        (m.point_count <= m.points.len()).then_some(m)
    }
}

impl Words for Polygon {
    fn put(&self, out: &mut Vec<u32>) {
        let Polygon { count, vertices, normals, centroid } = self;
        count.put(out);
        vertices.put(out);
        normals.put(out);
        centroid.put(out);
    }
    fn take(r: &mut Reader) -> Option<Self> {
        let p = Polygon {
            count: Words::take(r)?,
            vertices: Words::take(r)?,
            normals: Words::take(r)?,
            centroid: Words::take(r)?,
        };
        (p.count <= POLYGON_CAPACITY).then_some(p)
    }
}

impl Words for Shape {
    fn put(&self, out: &mut Vec<u32>) {
        match self {
            Shape::Circle { p, radius } => {
                out.push(0);
                p.put(out);
                radius.put(out);
            }
            Shape::Edge { v1, v2 } => {
                out.push(1);
                v1.put(out);
                v2.put(out);
            }
            Shape::Polygon(poly) => {
                out.push(2);
                poly.put(out);
            }
        }
    }
    fn take(r: &mut Reader) -> Option<Self> {
        match r.word()? {
            0 => Some(Shape::Circle { p: Words::take(r)?, radius: Words::take(r)? }),
            1 => Some(Shape::Edge { v1: Words::take(r)?, v2: Words::take(r)? }),
            2 => Some(Shape::Polygon(Words::take(r)?)),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_round_trip_and_bad_words_are_refused() {
        let v = (Some(-3i64), [1.5f32, -0.0], f64::NAN);
        let words = to_words(&v.0);
        assert_eq!(from_words::<Option<i64>>(&words), Some(Some(-3)));
        let words = to_words(&v.1);
        assert_eq!(from_words::<[f32; 2]>(&words).map(|a| a.map(f32::to_bits)), Some(v.1.map(f32::to_bits)));
        assert_eq!(from_words::<f64>(&to_words(&v.2)).map(f64::to_bits), Some(v.2.to_bits()));
        assert_eq!(from_words::<bool>(&[2]), None);
        assert_eq!(from_words::<u8>(&[256]), None);
        assert_eq!(from_words::<u8>(&[1, 2]), None, "a word left over");
        assert_eq!(from_words::<[u8; 2]>(&[1]), None, "a word missing");
        let shape = Shape::Edge { v1: Vec2 { x: 1.0, y: 2.0 }, v2: Vec2 { x: 3.0, y: -4.0 } };
        assert_eq!(from_words::<Shape>(&to_words(&shape)), Some(shape));
        assert_eq!(from_hex(&to_hex(&[0, 1, u32::MAX])), Some(vec![0, 1, u32::MAX]));
        assert_eq!(from_hex("0000000g"), None);
        assert_eq!(from_hex("000"), None);
    }
}
