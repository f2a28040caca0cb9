//! Reading actions the way Gymnasium's spaces accept them, with clear errors otherwise.

use crate::errors::InvalidAction;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyInt};

/// An action for `Discrete(n)`: a Python int (bools included, as `Discrete.contains`
/// allows) or a NumPy integer scalar or 0-d integer array, in `0..n`.
#[inline(always)]
pub fn discrete(obj: &Bound<'_, PyAny>, n: usize) -> PyResult<usize> {
    let value: Option<i64> = if obj.is_exact_instance_of::<PyInt>() || obj.is_instance_of::<PyBool>() {
        obj.extract::<i64>().ok()
    } else if let Ok(dtype) = obj.getattr("dtype") {
        let kind: String = dtype.getattr("kind").and_then(|k| k.extract()).unwrap_or_default();
        let ndim: usize = obj.getattr("ndim").and_then(|d| d.extract()).unwrap_or(1);
        if (kind == "i" || kind == "u") && ndim == 0 {
            obj.call_method0("__int__").and_then(|v| v.extract::<i64>()).ok()
        } else {
            None
        }
    } else if obj.is_instance_of::<PyInt>() {
        obj.extract::<i64>().ok()
    } else {
        None
    };
    match value {
        Some(v) if v >= 0 && (v as u64) < n as u64 => Ok(v as usize),
        _ => Err(InvalidAction::new_err(format!(
            "invalid action {}: expected an integer in Discrete({n}), one of 0..{}",
            obj.repr().map(|r| r.to_string()).unwrap_or_else(|_| "?".into()),
            n - 1
        ))),
    }
}
