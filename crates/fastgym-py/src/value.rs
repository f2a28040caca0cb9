//! [`Value`]s, the core's description of parameters and state fields, to and from Python.

use fastgym_core::envs::num::{Num, Ty};
use fastgym_core::envs::Value;
use numpy::npyffi::PY_ARRAY_API;
use numpy::{Element, PyArrayDescrMethods, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyBool, PyFloat, PyInt, PyList, PyString, PyTuple, PyType};

static NUMPY_GENERIC: PyOnceLock<Py<PyType>> = PyOnceLock::new();

/// [`from_py`], or [`from_py_typed`] for an env that keeps the types of numbers.
pub fn read(obj: &Bound<'_, PyAny>, typed: bool) -> PyResult<Value> {
    if typed {
        from_py_typed(obj)
    } else {
        from_py(obj)
    }
}

/// The type of a NumPy scalar's or array's elements, if it is one a [`Num`] can carry.
fn numpy_ty(dtype: &Bound<'_, PyAny>) -> PyResult<Option<Ty>> {
    let kind: String = dtype.getattr("kind")?.extract()?;
    let itemsize: usize = dtype.getattr("itemsize")?.extract()?;
    Ok(match (kind.as_str(), itemsize) {
        ("f", 2) => Some(Ty::F16),
        ("f", 4) => Some(Ty::F32),
        ("f", 8) => Some(Ty::F64),
        ("i" | "u", _) => Some(Ty::Int),
        _ => None,
    })
}

/// [`from_py`], but a NumPy scalar (or an array's element) of float32, float64 or an
/// integer type keeps its type, as [`Value::Typed`].
pub fn from_py_typed(obj: &Bound<'_, PyAny>) -> PyResult<Value> {
    let py = obj.py();
    if obj.is_instance(NUMPY_GENERIC.import(py, "numpy", "generic")?)? {
        if let Some(ty) = numpy_ty(&obj.getattr("dtype")?)? {
            let value: f64 = obj.call_method0("__float__")?.extract()?;
            return Ok(Value::Typed(Num::new(value, ty)));
        }
        return from_py(obj);
    }
    if let Ok(a) = obj.cast::<PyUntypedArray>() {
        if a.ndim() == 0 {
            return from_py_typed(&obj.get_item(())?);
        }
        return Ok(Value::List(obj.try_iter()?.map(|v| from_py_typed(&v?)).collect::<PyResult<_>>()?));
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        return Ok(Value::List(obj.try_iter()?.map(|v| from_py_typed(&v?)).collect::<PyResult<_>>()?));
    }
    from_py(obj)
}

/// A NumPy scalar (`np.float64`, `np.float32`, ...) holding `value`, as NumPy's arithmetic
/// returns it.
pub fn numpy_scalar<'py, T: Element + Copy>(py: Python<'py>, value: T) -> PyResult<Bound<'py, PyAny>> {
    let descr = numpy::dtype::<T>(py);
    let mut value = value;
    // SAFETY: `value` is a live `T` that the descriptor describes; PyArray_Scalar copies it
    // and neither keeps the pointer nor steals the descriptor's reference.
    unsafe {
        let ptr =
            PY_ARRAY_API.PyArray_Scalar(py, (&mut value as *mut T).cast(), descr.as_dtype_ptr(), std::ptr::null_mut());
        Bound::from_owned_ptr_or_err(py, ptr)
    }
}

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
        Value::Typed(n) => match n.ty {
            Ty::F16 => py.import("numpy")?.call_method1("float16", (n.value,))?,
            Ty::F32 => numpy_scalar(py, n.value as f32)?,
            Ty::F64 => numpy_scalar(py, n.value)?,
            Ty::Int => numpy_scalar(py, n.value as i64)?,
            Ty::PyInt => (n.value as i64).into_pyobject(py)?.into_any(),
            Ty::PyFloat => n.value.into_pyobject(py)?.into_any(),
        },
        Value::Str(s) => s.into_pyobject(py)?.into_any(),
        Value::Int8s { len, items } => numpy::PyArray1::from_slice(py, &items[..usize::from(*len)]).into_any(),
        Value::List(items) => {
            let items: Vec<Bound<'py, PyAny>> = items.iter().map(|v| to_py(py, v)).collect::<PyResult<_>>()?;
            PyTuple::new(py, items)?.into_any()
        }
    })
}
