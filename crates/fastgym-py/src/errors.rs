//! The Python exceptions the bindings raise, defined once in `fastgym.error`, and the one
//! mapping of the core's [`fastgym_core::Error`] to them.

use fastgym_core::Error;
use pyo3::exceptions::{PyAttributeError, PyKeyboardInterrupt, PyOverflowError, PyTypeError, PyValueError};
use pyo3::PyErr;

pyo3::import_exception!(fastgym.error, InvalidAction);
pyo3::import_exception!(fastgym.error, InvalidActionType);
pyo3::import_exception!(fastgym.error, InvalidActionKey);
pyo3::import_exception!(fastgym.error, ResetNeeded);

/// The Python exception of a core error: NumPy's `OverflowError` for a range `uniform`
/// refuses, `AttributeError` for a field an env lacks, `InvalidAction` and `ResetNeeded`
/// from `fastgym.error`, and `TypeError`/`ValueError` for the rest.
pub fn to_py(e: Error) -> PyErr {
    let msg = e.to_string();
    match e {
        Error::Bounds { .. } | Error::Overflow(_) => PyOverflowError::new_err(msg),
        Error::Type(_) => PyTypeError::new_err(msg),
        Error::Action(_) | Error::Length { what: "actions", .. } => InvalidAction::new_err(msg),
        Error::ResetNeeded(_) => ResetNeeded::new_err(msg),
        Error::NoField { .. } => PyAttributeError::new_err(msg),
        Error::Interrupted => PyKeyboardInterrupt::new_err(msg),
        Error::Value(_) | Error::Length { .. } | Error::Pickle(_) => PyValueError::new_err(msg),
    }
}
