//! [`Value`]s, the core's description of parameters and state fields, to and from Python.

use fastgym_core::envs::Value;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyFloat, PyInt, PyList, PyString, PyTuple};

/// A Python object as a value: None, a bool, an int, a float (or anything with
/// `__float__`, such as a NumPy scalar), a str, or a list, tuple or array of those.
pub fn from_py(obj: &Bound<'_, PyAny>) -> PyResult<Value> {
    if obj.is_none() {
        return Ok(Value::None);
    }
    if obj.is_instance_of::<PyBool>() {
        return Ok(Value::Bool(obj.extract()?));
    }
    if obj.is_instance_of::<PyInt>() {
        return match obj.extract::<i64>() {
            Ok(v) => Ok(Value::Int(v)),
            Err(_) => Ok(Value::Float(obj.extract()?)),
        };
    }
    if obj.is_instance_of::<PyFloat>() {
        return Ok(Value::Float(obj.extract()?));
    }
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(Value::Str(s.to_str()?.to_owned()));
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        return Ok(Value::List(obj.try_iter()?.map(|v| from_py(&v?)).collect::<PyResult<_>>()?));
    }
    if obj.hasattr("tolist")? {
        // A NumPy array or scalar: its Python values.
        return from_py(&obj.call_method0("tolist")?);
    }
    if let Ok(v) = obj.call_method0("__float__") {
        return Ok(Value::Float(v.extract()?));
    }
    Err(PyTypeError::new_err(format!(
        "cannot read {} (of type {}) as a number, bool, str or list",
        obj.repr()?,
        obj.get_type().name()?
    )))
}

/// A value as a Python object (lists as tuples, so that a state read stays read-only; an
/// int8 array as a NumPy array).
pub fn to_py<'py>(py: Python<'py>, v: &Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        Value::None => py.None().into_bound(py),
        Value::Bool(b) => PyBool::new(py, *b).to_owned().into_any(),
        Value::Int(i) => i.into_pyobject(py)?.into_any(),
        Value::Float(f) => f.into_pyobject(py)?.into_any(),
        Value::Str(s) => s.into_pyobject(py)?.into_any(),
        Value::Int8s { len, items } => numpy::PyArray1::from_slice(py, &items[..usize::from(*len)]).into_any(),
        Value::List(items) => {
            let items: Vec<Bound<'py, PyAny>> = items.iter().map(|v| to_py(py, v)).collect::<PyResult<_>>()?;
            PyTuple::new(py, items)?.into_any()
        }
    })
}
