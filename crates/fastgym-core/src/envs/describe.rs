//! What the generic bindings need to know of an env, given by the env as data: the names of
//! its parameters and state fields (read and written as [`Value`]s, for attribute access and
//! the named, versioned pickle), its action and observation spaces, its info fields, and how
//! a reset's options and an action are read. With it, one generic single-env class and one
//! generic batch class serve every env.

use super::num::Num;
use super::Env;
use crate::error::{Error, Result};
use crate::render::Canvas;

/// A value crossing to the bindings: what Python's `None`, `bool`, `int`, `float`, `str` and
/// lists (or tuples, or arrays) become.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    None,
    Bool(bool),
    Int(i64),
    Float(f64),
    Str(String),
    List(Vec<Value>),
    /// A NumPy scalar (`np.float32`, `np.float64`, a NumPy int), for the envs that keep the
    /// types they are given ([`Described::TYPED`]); the others get its Python value.
    Typed(Num),
    /// A short NumPy int8 array (an action mask), held inline: at most [`Value::MAX_INT8S`].
    Int8s {
        len: u8,
        items: [i8; Value::MAX_INT8S],
    },
}

impl Value {
    /// The longest [`Value::Int8s`].
    pub const MAX_INT8S: usize = 16;

    /// An int8 array of `items` (at most [`Value::MAX_INT8S`], the rest cut off).
    pub fn int8s(items: &[i8]) -> Value {
        let len = items.len().min(Value::MAX_INT8S);
        let mut inline = [0; Value::MAX_INT8S];
        inline[..len].copy_from_slice(&items[..len]);
        Value::Int8s { len: len as u8, items: inline }
    }

    /// A Python number as it was given: an int as an int, anything else as a float.
    pub fn number(v: f64, is_int: bool) -> Value {
        if is_int {
            Value::Int(v as i64)
        } else {
            Value::Float(v)
        }
    }

    /// The value as an integer in `0..n`, or None for `Value::None`.
    pub fn to_opt_index(&self, what: &str, n: usize) -> Result<Option<usize>> {
        match *self {
            Value::None => Ok(None),
            Value::Int(v) if (0..n as i64).contains(&v) => Ok(Some(v as usize)),
            Value::Bool(b) if n > 1 => Ok(Some(usize::from(b))),
            _ => Err(Error::Value(format!("{what}={self} is out of range: expected None or an integer in 0..{n}"))),
        }
    }

    /// The value as an integer in `0..n` (a state number, say).
    pub fn to_index(&self, what: &str, n: usize) -> Result<usize> {
        match self.to_opt_index(what, n) {
            Ok(Some(v)) => Ok(v),
            _ => Err(Error::Value(format!("{what}={self} is not a state: expected an integer in 0..{n}"))),
        }
    }

    /// The value as a float: a float, an int or a bool (as Python's `float()` takes them).
    pub fn to_f64(&self, what: &str) -> Result<f64> {
        match *self {
            Value::Float(v) => Ok(v),
            Value::Typed(n) => Ok(n.value),
            Value::Int(v) => Ok(v as f64),
            Value::Bool(v) => Ok(f64::from(u8::from(v))),
            _ => Err(Error::Type(format!("{what}: expected a number, got {self}"))),
        }
    }

    /// The value as a parameter's number: [`Value::to_f64`], refusing NaN, which would make
    /// every step that reads the parameter NaN (Gymnasium takes it and computes NaN states).
    pub fn to_param_f64(&self, what: &str) -> Result<f64> {
        let v = self.to_f64(what)?;
        if v.is_nan() {
            return Err(Error::Value(format!("{what}=nan is not a number: expected a number, not NaN")));
        }
        Ok(v)
    }

    /// The value as a bool (a bool, or an int 0 or 1).
    pub fn to_bool(&self, what: &str) -> Result<bool> {
        match *self {
            Value::Bool(v) => Ok(v),
            Value::Int(v @ (0 | 1)) => Ok(v == 1),
            _ => Err(Error::Type(format!("{what}: expected a bool, got {self}"))),
        }
    }

    /// The value as an integer in `0..=max`, or None for `Value::None`.
    pub fn to_opt_u64(&self, what: &str) -> Result<Option<u64>> {
        match *self {
            Value::None => Ok(None),
            Value::Int(v) if v >= 0 => Ok(Some(v as u64)),
            _ => Err(Error::Value(format!("{what}: expected None or a non-negative integer, got {self}"))),
        }
    }

    /// The value as `N` floats (a list of numbers of length `N`).
    pub fn to_f64s<const N: usize>(&self, what: &str) -> Result<[f64; N]> {
        match self {
            Value::List(items) if items.len() == N => {
                let mut out = [0.0; N];
                for (o, v) in out.iter_mut().zip(items) {
                    *o = v.to_f64(what)?;
                }
                Ok(out)
            }
            _ => Err(Error::Value(format!("{what}: expected {N} numbers, got {self}"))),
        }
    }

    /// A list of floats.
    pub fn floats(values: &[f64]) -> Value {
        Value::List(values.iter().map(|&v| Value::Float(v)).collect())
    }

    /// `Some(v)` as an int, `None` as `Value::None`.
    pub fn opt_u64(v: Option<u64>) -> Value {
        v.map_or(Value::None, |v| Value::Int(i64::try_from(v).unwrap_or(i64::MAX)))
    }
}

impl std::fmt::Display for Value {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Value::None => f.write_str("None"),
            Value::Bool(b) => f.write_str(if *b { "True" } else { "False" }),
            Value::Int(v) => write!(f, "{v}"),
            Value::Float(v) => write!(f, "{v:?}"),
            Value::Str(s) => write!(f, "{s:?}"),
            Value::Typed(n) => write!(f, "{:?}", n.value),
            Value::Int8s { len, items } => write!(f, "{:?}", &items[..usize::from(*len)]),
            Value::List(items) => {
                f.write_str("[")?;
                for (i, v) in items.iter().enumerate() {
                    if i > 0 {
                        f.write_str(", ")?;
                    }
                    write!(f, "{v}")?;
                }
                f.write_str("]")
            }
        }
    }
}

/// A named field of `T` (a parameter of an env's params, or a part of its state) that the
/// bindings read and write by name.
pub struct Field<T> {
    pub name: &'static str,
    pub get: fn(&T) -> Value,
    pub set: fn(&mut T, &Value) -> Result<()>,
}

/// The field `name` of `fields`, or the error listing those there are.
pub fn field<'a, T>(env: &'static str, what: &'static str, fields: &'a [Field<T>], name: &str) -> Result<&'a Field<T>> {
    fields.iter().find(|f| f.name == name).ok_or_else(|| Error::NoField {
        env,
        what,
        name: name.to_string(),
        known: fields.iter().map(|f| f.name).collect(),
    })
}

/// A field `$($path).+` of `$t`, named `$name`, held as the [`Value`] variant `$variant`
/// and read back with `Value::$read`.
#[macro_export]
macro_rules! value_field {
    ($t:ty, $name:literal, $variant:ident, $read:ident, $($path:ident).+) => {
        $crate::envs::Field::<$t> {
            name: $name,
            get: |p| $crate::envs::Value::$variant(p.$($path).+),
            set: |p, v| {
                p.$($path).+ = v.$read($name)?;
                Ok(())
            },
        }
    };
}

/// A float parameter `$($path).+` of `$t`, named `$name` (NaN refused).
#[macro_export]
macro_rules! float_field {
    ($t:ty, $name:literal, $($path:ident).+) => {
        $crate::value_field!($t, $name, Float, to_param_f64, $($path).+)
    };
}

/// A bool field `$($path).+` of `$t`, named `$name`.
#[macro_export]
macro_rules! bool_field {
    ($t:ty, $name:literal, $($path:ident).+) => {
        $crate::value_field!($t, $name, Bool, to_bool, $($path).+)
    };
}

/// A float field `$f` of the `Copy` parameters `$t`, named `$name`, whose new value the
/// parameters' `check()` must accept (the value is refused, and the parameters unchanged,
/// otherwise).
#[macro_export]
macro_rules! checked_float_field {
    ($t:ident, $name:literal, $f:ident) => {
        $crate::envs::Field::<$t> {
            name: $name,
            get: |p| $crate::envs::Value::Float(p.$f),
            set: |p, v| {
                let $f = v.to_param_f64($name)?;
                $t { $f, ..*p }.check()?;
                p.$f = $f;
                Ok(())
            },
        }
    };
}

/// The reset options `(low, high)` of the envs whose start is a uniform draw between two
/// bounds: None for `Value::None` (the env's defaults), else the two numbers of `v`.
pub fn bounds(v: &Value, what: &str) -> Result<Option<(f64, f64)>> {
    match v {
        Value::None => Ok(None),
        v => {
            let [low, high] = v.to_f64s(what)?;
            Ok(Some((low, high)))
        }
    }
}

/// NumPy's checks of `Generator.uniform(low, high)`, which raises before drawing anything:
/// `high - low` infinite or NaN ([`Error::Bounds`], NumPy's `OverflowError`), or negative,
/// -0.0 included (NumPy's `ValueError: high - low < 0`).
pub fn check_uniform(low: f64, high: f64) -> Result<()> {
    let range = high - low;
    if !range.is_finite() {
        Err(Error::Bounds { low, high })
    } else if range.is_sign_negative() {
        Err(Error::Value(format!("high - low < 0 (reset options low={low}, high={high})")))
    } else {
        Ok(())
    }
}

/// The action space as the bindings read an action for it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ActionSpace {
    /// `Discrete(n)`. `strict`: the env asserts `action_space.contains(action)`, as
    /// Gymnasium's classic-control envs do, so a NumPy uint64 (which cannot be cast safely
    /// to the space's int64) is refused.
    Discrete { n: usize, strict: bool },
    /// `Box` of shape `(1,)`, read as Gymnasium's envs read it, `action[0]` with the type
    /// it has in their arithmetic (an array's dtype, or a Python number in a list). A
    /// NaN or infinite value is refused.
    Box,
    /// `Box` of shape `(len,)` (at most [`RawAction::MAX_FLOATS`]), read as float64 values,
    /// as Gymnasium's Box2D envs read it (`np.clip(action, -1, 1).astype(np.float64)`). A
    /// NaN or infinite value, or another shape, is refused.
    Floats { len: usize },
}

/// An action as the bindings read it, before the env makes its own [`Env::Action`] of it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RawAction {
    /// An integer in `0..n`, for a NumPy unsigned integer its byte size (arithmetic on
    /// those wraps round in NumPy), and whether it is a NumPy integer rather than a Python
    /// int (which NumPy 2's promotion treats as weak: `(action - 1) * x` keeps a float32
    /// `x`'s precision for a Python int, is float64 for a NumPy one).
    Discrete { value: usize, unsigned_bytes: Option<u8>, numpy: bool },
    /// A finite number with its type ([`ActionSpace::Box`]).
    Box { value: Num },
    /// `len` finite float64 values ([`ActionSpace::Floats`]).
    Floats { len: usize, values: [f64; RawAction::MAX_FLOATS] },
    /// `len` finite values that came as float32 ([`ActionSpace::Floats`], given only to
    /// envs with [`Described::FLOAT32_ACTIONS`], whose arithmetic follows the action's type).
    Floats32 { len: usize, values: [f64; RawAction::MAX_FLOATS] },
    /// `len` finite values that came as float16 (likewise).
    Floats16 { len: usize, values: [f64; RawAction::MAX_FLOATS] },
}

impl RawAction {
    /// The longest [`RawAction::Floats`].
    pub const MAX_FLOATS: usize = 4;
}

/// How an observation is handed to Python.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ObsSpace {
    /// A `Box`: an array of `OBS_LEN` elements.
    Box,
    /// A `Discrete`: one int.
    Discrete,
    /// A `Tuple` of `Discrete`s: a tuple of `OBS_LEN` ints.
    Tuple,
    /// A `Box` of RGB images (an Atari-like frame): an array of shape `(height, width, 3)`
    /// of the env's element type (uint8), `OBS_LEN` being `height * width * 3`, written row
    /// by row.
    Image { height: usize, width: usize },
}

/// The action of an env whose actions are `Discrete(n)` with `n` at most 256, as a `u8`
/// (the bindings have checked it against the space); `env` names the env in the error.
pub fn discrete_u8(env: &str, raw: RawAction) -> Result<u8> {
    match raw {
        RawAction::Discrete { value, .. } => {
            u8::try_from(value).map_err(|_| Error::Action(format!("{env}'s action {value} is out of range")))
        }
        other => Err(Error::Action(format!("{env} takes Discrete actions, got {other:?}"))),
    }
}

/// A picture side (`screen_dim`) of 1 to `max` pixels, given as an int.
pub fn screen_dim(v: &Value, max: usize) -> Result<usize> {
    match *v {
        Value::Int(d) if d >= 1 && d as u64 <= max as u64 => Ok(d as usize),
        _ => Err(Error::Value(format!("screen_dim={v}: expected a picture side of 1 to {max} pixels"))),
    }
}

/// A picture-side field `$($path).+` of `$t` (1 to `$max` pixels, [`screen_dim`]), named
/// `$name`.
#[macro_export]
macro_rules! screen_dim_field {
    ($t:ty, $name:literal, $max:expr, $($path:ident).+) => {
        $crate::envs::Field::<$t> {
            name: $name,
            get: |p| $crate::envs::Value::Int(p.$($path).+ as i64),
            set: |p, v| {
                p.$($path).+ = $crate::envs::describe::screen_dim(v, $max)?;
                Ok(())
            },
        }
    };
}

/// The setter of an info field (infos are read-only).
pub fn read_only<T>(_: &mut T, _: &Value) -> Result<()> {
    Err(Error::Value("infos are read-only".into()))
}

/// The [`Described`] items the toy-text envs with a transition model `P` share (FrozenLake,
/// CliffWalking, Taxi), written inside their `impl Described`: the name `$name`, the action
/// space `Discrete($n_actions)` read as a `u8` (not `strict`: Gymnasium indexes `P` with the
/// action), a `Discrete` observation, a step that draws (the `random()` that picks a branch
/// of `P`), the parameters `Default` gives, and no reset options.
#[macro_export]
macro_rules! toy_text_described {
    ($name:literal, $n_actions:expr) => {
        const NAME: &'static str = $name;
        const ACTIONS: $crate::envs::ActionSpace = $crate::envs::ActionSpace::Discrete { n: $n_actions, strict: false };
        const OBS: $crate::envs::ObsSpace = $crate::envs::ObsSpace::Discrete;
        const STEP_DRAWS: bool = true;

        fn default_params() -> Self::Params {
            Default::default()
        }

        #[inline(always)]
        fn action(raw: $crate::envs::RawAction) -> $crate::error::Result<Self::Action> {
            $crate::envs::describe::discrete_u8(Self::NAME, raw)
        }

        fn options(_v: &$crate::envs::Value) -> $crate::error::Result<Self::Options> {
            Ok(Default::default())
        }
    };
}

/// The `lastaction` state field of a toy-text env with `$n_actions` actions (a state type
/// with `lastaction: Option<u8>`): None before the first step.
#[macro_export]
macro_rules! lastaction_field {
    ($n_actions:expr) => {
        $crate::envs::Field {
            name: "lastaction",
            get: |s| s.lastaction.map_or($crate::envs::Value::None, |a| $crate::envs::Value::Int(i64::from(a))),
            set: |s, v| {
                s.lastaction = v.to_opt_index("lastaction", $n_actions)?.map(|a| a as u8);
                Ok(())
            },
        }
    };
}

/// An env as the generic bindings describe it to Python.
pub trait Described: Env {
    /// The env's name in messages (its class name without `Env`).
    const NAME: &'static str;
    /// The parameters Python reads and writes by name (Gymnasium's attribute names).
    const PARAMS: &'static [Field<Self::Params>];
    /// The state's parts, by name: what Python reads and assigns, and what is pickled.
    const STATE: &'static [Field<Self::State>];
    /// The info's fields, in the order of Gymnasium's info dict (empty: an empty dict).
    const INFO: &'static [Field<Self::Info>];
    const ACTIONS: ActionSpace;
    const OBS: ObsSpace;
    /// Whether a step draws from the generator (a step that does not needs no link with
    /// `np_random` kept in step).
    const STEP_DRAWS: bool;
    /// Whether a `Discrete(n)` env also takes `-n..-1`, as Python's negative indices
    /// counted from the end: Gymnasium's env indexes a list with the action without
    /// checking it against the space (so its space is not `strict`). They reach
    /// [`Described::action`] as `n + a`.
    const NEGATIVE_ACTIONS: bool = false;
    /// `Some(k)` if Gymnasium's step computes `action - k` in the action's own NumPy type:
    /// for a NumPy unsigned action below `k` the bindings do that subtraction in NumPy, so
    /// that its overflow warning (or error, under `np.errstate`) comes as in Gymnasium. The
    /// env's arithmetic gets the wrapped value from [`RawAction::Discrete`]'s `unsigned_bytes`.
    const ACTION_MINUS: Option<usize> = None;
    /// Whether a [`ActionSpace::Floats`] action that is float32 (a float32 array, or a
    /// sequence of `np.float32`) comes as [`RawAction::Floats32`], a float16 one as
    /// [`RawAction::Floats16`]: Gymnasium's step then computes in that precision (NumPy's
    /// NEP 50), where it computes in float64 for others.
    const FLOAT32_ACTIONS: bool = false;

    /// Whether a step with these parameters draws from the generator ([`Described::STEP_DRAWS`]
    /// unless the parameters decide it, such as a noise that is off at 0).
    #[inline(always)]
    fn step_draws(_p: &Self::Params) -> bool {
        Self::STEP_DRAWS
    }
    /// Whether the env keeps the type of the numbers given to its parameters and state
    /// (NumPy scalars arrive as [`Value::Typed`]), which decides its arithmetic as in
    /// Gymnasium; the others are given Python values.
    const TYPED: bool = false;
    /// The version of the env's pickled form (`fastgym-py`'s dict of named fields): raised
    /// when a field is renamed or changes meaning, so that an older pickle fails naming its
    /// version rather than loading wrong.
    const PICKLE_VERSION: i64 = 1;

    /// Gymnasium's default parameters.
    fn default_params() -> Self::Params;
    /// The env's action of what the bindings read.
    fn action(raw: RawAction) -> Result<Self::Action>;
    /// The options of an explicit reset from their value (`Value::None`: the defaults).
    fn options(v: &Value) -> Result<Self::Options>;
    /// The `rgb_array` frame of `state`.
    fn render(p: &Self::Params, state: &Self::State) -> Canvas;
    /// Whether the step from `before` may log a warning. Only then does the single env's
    /// binding keep a copy of the state before the step, for [`Described::step_warning`];
    /// otherwise the state steps in place (the Box2D envs' states are large to copy).
    #[inline(always)]
    fn may_warn(_p: &Self::Params, _before: &Self::State) -> bool {
        false
    }
    /// The frame of another render mode `mode` the env draws besides `rgb_array` (None: the
    /// env has no such mode), as CarRacing's `state_pixels`.
    fn render_mode(_p: &Self::Params, _state: &Self::State, _mode: &str) -> Option<Canvas> {
        None
    }
    /// A warning Gymnasium logs on the step from `before` to `after` (asked only where
    /// [`Described::may_warn`] said so), and the state the env holds when it logs it, if it
    /// logs one.
    fn step_warning(
        _p: &Self::Params,
        _before: &Self::State,
        _after: &Self::State,
        _terminated: bool,
    ) -> Option<(&'static str, Self::State)> {
        None
    }

    /// The reward of a step as Python gets it (a float, or an int where Gymnasium's is).
    #[inline(always)]
    fn reward_value(_p: &Self::Params, _info: &Self::Info, reward: f64) -> Value {
        Value::Float(reward)
    }

    /// Whether `state` is a state of the env with parameters `p` (checked when Python sets
    /// a state field or a parameter, and when a pickle is loaded).
    fn check_state(_p: &Self::Params, _state: &Self::State) -> Result<()> {
        Ok(())
    }

    /// What drawing a frame changes in the state (an env whose picture keeps something of
    /// the last frame drawn, such as which way a vehicle was last drawn facing).
    fn rendered(_p: &Self::Params, _state: &mut Self::State) {}

    /// The `ansi` text of `state`, for envs that have one.
    fn ansi(_p: &Self::Params, _state: &Self::State) -> Option<String> {
        None
    }

    /// The env's transition model, Gymnasium's `P`, for tabular envs: for each state, for
    /// each action, the list of `[prob, next_state, reward, terminated]`.
    fn model(_p: &Self::Params) -> Option<Value> {
        None
    }

    /// The value of parameter `name`.
    fn param(p: &Self::Params, name: &str) -> Result<Value> {
        Ok((field(Self::NAME, "parameter", Self::PARAMS, name)?.get)(p))
    }

    /// Sets parameter `name`.
    fn set_param(p: &mut Self::Params, name: &str, v: &Value) -> Result<()> {
        (field(Self::NAME, "parameter", Self::PARAMS, name)?.set)(p, v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_convert_as_python_does_and_name_what_is_refused() {
        assert_eq!(Value::Int(3).to_f64("x"), Ok(3.0));
        assert_eq!(Value::Bool(true).to_f64("x"), Ok(1.0));
        let e = Value::Str("a".into()).to_f64("gravity").unwrap_err();
        assert_eq!(e.to_string(), "gravity: expected a number, got \"a\"");
        assert_eq!(Value::floats(&[1.0, 2.5]).to_f64s::<2>("s"), Ok([1.0, 2.5]));
        assert!(Value::floats(&[1.0]).to_f64s::<2>("s").is_err());
        assert_eq!(Value::opt_u64(None).to_opt_u64("n"), Ok(None));
        assert!(Value::Int(-1).to_opt_u64("n").is_err());
    }

    #[test]
    fn bounds_are_read_and_checked_as_numpy_checks_them() {
        assert_eq!(bounds(&Value::None, "b"), Ok(None));
        assert_eq!(bounds(&Value::floats(&[-1.0, 2.0]), "b"), Ok(Some((-1.0, 2.0))));
        assert!(bounds(&Value::floats(&[1.0]), "b").is_err());
        assert_eq!(check_uniform(1.0, 1.0), Ok(()));
        assert_eq!(check_uniform(-f64::MAX, f64::MAX), Err(Error::Bounds { low: -f64::MAX, high: f64::MAX }));
        assert!(matches!(check_uniform(0.0, -0.0), Err(Error::Value(m)) if m.starts_with("high - low < 0")));
        assert!(check_uniform(f64::NAN, 0.0).is_err());
    }
}
