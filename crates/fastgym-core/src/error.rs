//! The one error type of the core. Every refusal an env, a batch or a binding's reading of
//! a value can give is a variant here; the Python bindings map each variant to its Python
//! exception in one place.

use std::fmt;

/// Why the core refused something. The messages name the bad value and what was expected.
#[derive(Clone, Debug, PartialEq)]
pub enum Error {
    /// NumPy's `uniform(low, high)` refuses a range that is not finite (`OverflowError`).
    Bounds { low: f64, high: f64 },
    /// Another range NumPy refuses as too large, or a result Python's math refuses
    /// (`OverflowError`), with NumPy's or Python's message.
    Overflow(String),
    /// A value outside what is accepted (`ValueError`).
    Value(String),
    /// A value of the wrong kind (`TypeError`).
    Type(String),
    /// An action outside the action space (`fastgym.error.InvalidAction`).
    Action(String),
    /// A step that needs a reset first (`fastgym.error.ResetNeeded`).
    ResetNeeded(String),
    /// A parameter or state field the env does not have (`AttributeError`).
    NoField { env: &'static str, what: &'static str, name: String, known: Vec<&'static str> },
    /// A buffer given to a batch has the wrong length (`ValueError`; `InvalidAction` for actions).
    Length { what: &'static str, expected: usize, got: usize },
    /// A pickled form this version cannot read (`ValueError`).
    Pickle(String),
    /// A long run stopped by its caller's stop check (Ctrl-C: `KeyboardInterrupt`).
    Interrupted,
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Bounds { low, high } => {
                write!(f, "high - low range exceeds valid bounds (reset options low={low}, high={high})")
            }
            Error::Value(m)
            | Error::Overflow(m)
            | Error::Type(m)
            | Error::Action(m)
            | Error::ResetNeeded(m)
            | Error::Pickle(m) => f.write_str(m),
            Error::NoField { env, what, name, known } => {
                write!(f, "{env} has no {what} {name:?}; it has {known:?}")
            }
            Error::Length { what, expected, got } => {
                write!(f, "{what} has {got} entries but the batch has {expected} sub-envs")
            }
            Error::Interrupted => f.write_str("interrupted"),
        }
    }
}

impl std::error::Error for Error {}

/// The core's results.
pub type Result<T, E = Error> = std::result::Result<T, E>;
