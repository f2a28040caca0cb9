//! Reading actions the way Gymnasium's spaces accept them, with clear errors otherwise.

use crate::errors::InvalidAction;
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyBool, PyInt, PyType};

static NUMPY_INTEGER: PyOnceLock<Py<PyType>> = PyOnceLock::new();
static NUMPY_UNSIGNED: PyOnceLock<Py<PyType>> = PyOnceLock::new();

/// Whether `obj` is a NumPy integer scalar (`np.int64(3)`, `np.uint8(1)`, ...).
#[inline(always)]
pub fn is_numpy_integer(obj: &Bound<'_, PyAny>) -> bool {
    NUMPY_INTEGER.import(obj.py(), "numpy", "integer").and_then(|t| obj.is_instance(t)).unwrap_or(false)
}

/// The byte size of a NumPy unsigned integer (a scalar or a 0-d array), or None for
/// anything else.
pub fn numpy_unsigned_itemsize(obj: &Bound<'_, PyAny>) -> PyResult<Option<usize>> {
    if is_numpy_integer(obj) {
        let unsigned = NUMPY_UNSIGNED.import(obj.py(), "numpy", "unsignedinteger")?;
        if !obj.is_instance(unsigned)? {
            return Ok(None);
        }
    } else if !obj.hasattr("dtype")? {
        return Ok(None);
    }
    let dtype = obj.getattr("dtype")?;
    let kind: String = dtype.getattr("kind")?.extract()?;
    if kind != "u" {
        return Ok(None);
    }
    Ok(Some(dtype.getattr("itemsize")?.extract()?))
}

/// The integer of an action for a `Discrete` space: a Python int (bools included, as
/// `Discrete.contains` allows) or a NumPy integer scalar or 0-d integer array; None for
/// anything else.
#[inline(always)]
fn integer_action(obj: &Bound<'_, PyAny>) -> Option<i64> {
    if obj.is_exact_instance_of::<PyInt>() || obj.is_instance_of::<PyBool>() {
        obj.extract::<i64>().ok()
    } else if is_numpy_integer(obj) {
        // NumPy integer scalars convert through `__index__`.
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
    }
}

/// An action for `Discrete(n)`: a Python int (bools included, as `Discrete.contains`
/// allows) or a NumPy integer scalar or 0-d integer array, in `0..n`.
#[inline(always)]
pub fn discrete(obj: &Bound<'_, PyAny>, n: usize) -> PyResult<usize> {
    match integer_action(obj) {
        Some(v) if v >= 0 && (v as u64) < n as u64 => Ok(v as usize),
        _ => Err(InvalidAction::new_err(format!(
            "invalid action {}: expected an integer in Discrete({n}), one of 0..{}",
            obj.repr().map(|r| r.to_string()).unwrap_or_else(|_| "?".into()),
            n - 1
        ))),
    }
}

/// [`discrete`] for an env that also takes `-n..-1`, Python's negative indices counted
/// from the end (Gymnasium's env indexes a list with the action): those are read as `n + a`.
#[inline(always)]
pub fn discrete_index(obj: &Bound<'_, PyAny>, n: usize) -> PyResult<usize> {
    match integer_action(obj) {
        Some(v) if v >= 0 && (v as u64) < n as u64 => Ok(v as usize),
        Some(v) if v < 0 && v.unsigned_abs() <= n as u64 => Ok(n - v.unsigned_abs() as usize),
        _ => Err(InvalidAction::new_err(format!(
            "invalid action {}: expected an integer in Discrete({n}), one of 0..{} (or -{n}..-1, counted from the end)",
            obj.repr().map(|r| r.to_string()).unwrap_or_else(|_| "?".into()),
            n - 1
        ))),
    }
}

/// An action for `Discrete(n)` as [`discrete`] reads it, and, for a NumPy unsigned integer,
/// its byte size (arithmetic on those wraps round in NumPy; signed integers and Python ints
/// behave as plain integers). With `strict` (an env that asserts
/// `action_space.contains(action)`), a NumPy uint64 is refused as Gymnasium refuses it: it
/// cannot be cast safely to the space's int64.
#[inline(always)]
pub fn discrete_unsigned(obj: &Bound<'_, PyAny>, n: usize, strict: bool) -> PyResult<(usize, Option<u8>)> {
    let a = discrete(obj, n)?;
    if obj.is_instance_of::<PyInt>() {
        return Ok((a, None));
    }
    match numpy_unsigned_itemsize(obj)? {
        Some(8) if strict => Err(InvalidAction::new_err(format!(
            "invalid action {}: uint64 cannot be cast safely to the int64 of Discrete({n}); use a signed integer",
            obj.repr()?
        ))),
        Some(itemsize) => Ok((a, Some(itemsize as u8))),
        None => Ok((a, None)),
    }
}

/// A batch's discrete actions, and for an unsigned array its item size and the array.
pub type DiscreteRows<'py> = (Vec<u8>, Option<(usize, Bound<'py, PyAny>)>);

/// The actions of a batch of `n` sub-envs of `Discrete(k)`: `n` integers in `0..k`, the
/// first bad sub-env named. For an unsigned array, also its item size and the array
/// (`strict`: a uint64 array is refused, as [`discrete_unsigned`] refuses one action).
pub fn discrete_batch<'py>(
    actions: &Bound<'py, PyAny>,
    n: usize,
    k: usize,
    strict: bool,
) -> PyResult<DiscreteRows<'py>> {
    discrete_rows(actions, n, k, strict, false)
}

/// [`discrete_batch`] for an env that also takes `-k..-1` ([`discrete_index`]), each read
/// as `k + a`.
pub fn index_batch<'py>(actions: &Bound<'py, PyAny>, n: usize, k: usize) -> PyResult<DiscreteRows<'py>> {
    discrete_rows(actions, n, k, false, true)
}

fn discrete_rows<'py>(
    actions: &Bound<'py, PyAny>,
    n: usize,
    k: usize,
    strict: bool,
    negative: bool,
) -> PyResult<DiscreteRows<'py>> {
    let py = actions.py();
    // The usual case, a contiguous int64 array: checked and narrowed in one pass.
    if let Ok(a) = actions.cast::<PyArray1<i64>>() {
        if let Ok(r) = a.try_readonly() {
            if let Ok(values) = r.as_slice() {
                if values.len() == n && values.iter().all(|&v| (0..k as i64).contains(&v)) {
                    return Ok((values.iter().map(|&v| v as u8).collect(), None));
                }
            }
        }
    }
    let mut unsigned = None;
    let values: Vec<i64> = if let Ok(a) = actions.extract::<PyReadonlyArray1<i64>>() {
        a.as_slice().map(|s| s.to_vec()).unwrap_or_else(|_| a.as_array().to_vec())
    } else {
        let np = py.import("numpy")?;
        let a = np.call_method1("asarray", (actions,))?;
        let dtype = a.getattr("dtype")?;
        let kind: String = dtype.getattr("kind")?.extract()?;
        if kind != "i" && kind != "u" && kind != "b" {
            return Err(InvalidAction::new_err(format!(
                "invalid actions: dtype {} but the action space is MultiDiscrete({k} x {n}); expected an integer array of shape ({n},)",
                dtype.str()?
            )));
        }
        let shape: Vec<usize> = a.getattr("shape")?.extract()?;
        if shape != [n] {
            return Err(InvalidAction::new_err(format!(
                "invalid actions: shape {shape:?} but the batch has {n} sub-envs; expected an integer array of shape ({n},)"
            )));
        }
        if kind == "b" && actions.is_instance(&np.getattr("ndarray")?)? {
            // The sync env passes each sub-env an np.bool_, which no Discrete contains (a
            // list of Python bools, on the other hand, passes ints).
            return Err(InvalidAction::new_err(format!(
                "invalid action {} for sub-env 0: expected an integer in Discrete({k}), one of 0..{}; \
                 a bool array is not an integer array",
                a.get_item(0)?.repr()?,
                k - 1
            )));
        }
        if kind == "u" {
            let itemsize: usize = dtype.getattr("itemsize")?.extract()?;
            if itemsize == 8 && strict {
                // As the single envs (and Gymnasium's `Discrete.contains`) refuse it.
                return Err(InvalidAction::new_err(format!(
                    "invalid action for sub-env 0: uint64 cannot be cast safely to the int64 of Discrete({k}); use a signed integer"
                )));
            }
            let u: Vec<u64> = a.call_method0("tolist")?.extract()?;
            unsigned = Some((itemsize, a));
            u.into_iter().map(|v| i64::try_from(v).unwrap_or(i64::MAX)).collect()
        } else {
            a.call_method1("astype", ("int64",))?.call_method0("tolist")?.extract()?
        }
    };
    if values.len() != n {
        return Err(InvalidAction::new_err(format!(
            "invalid actions: shape ({},) but the batch has {n} sub-envs; expected an integer array of shape ({n},)",
            values.len()
        )));
    }
    let mut out = Vec::with_capacity(n);
    for (i, &v) in values.iter().enumerate() {
        if negative && v < 0 && v.unsigned_abs() <= k as u64 {
            out.push((k as i64 + v) as u8);
            continue;
        }
        if v < 0 || v as u64 >= k as u64 {
            let also = if negative { format!(" (or -{k}..-1, counted from the end)") } else { String::new() };
            return Err(InvalidAction::new_err(format!(
                "invalid action {v} for sub-env {i}: expected an integer in Discrete({k}), one of 0..{}{also}",
                k - 1
            )));
        }
        out.push(v as u8);
    }
    Ok((out, unsigned))
}

/// The precision NumPy would compute a continuous action in: Gymnasium's envs do their
/// arithmetic on the action as given, so a float32 action keeps float32 arithmetic where
/// NumPy 2's promotion rules keep it (a float32 times a Python float stays float32).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BoxDtype {
    F32,
    F64,
    /// An integer array: NumPy promotes it to float64 in arithmetic with Python floats.
    Int,
}

impl BoxDtype {
    /// The kind of an array's NumPy dtype (`dtype.kind`, `dtype.itemsize`), or None for a
    /// dtype a box action cannot have.
    pub fn of(kind: &str, itemsize: usize) -> Option<BoxDtype> {
        match (kind, itemsize) {
            ("f", 4) => Some(BoxDtype::F32),
            ("f", 8) => Some(BoxDtype::F64),
            ("i", _) | ("u", _) => Some(BoxDtype::Int),
            _ => None,
        }
    }
}

/// A continuous action: its values (exactly, as f64) and the dtype it came in.
#[derive(Clone, Debug, PartialEq)]
pub struct BoxAction {
    pub values: Vec<f64>,
    pub dtype: BoxDtype,
}

/// Reads an action for a `Box` of shape `(n,)`: a NumPy array, or anything `np.asarray`
/// turns into one (a list of floats, say), of float32, float64 or integer dtype, with
/// exactly `n` finite values. Range is not checked: the envs clip as Gymnasium does.
pub fn box_action(obj: &Bound<'_, PyAny>, n: usize) -> PyResult<BoxAction> {
    // The common case first: a float32 or float64 array of the right length (what
    // `action_space.sample()` and most agents give), read without Python calls.
    if let Some(action) = box_action_fast(obj, n) {
        return Ok(action);
    }
    let py = obj.py();
    let describe = || obj.repr().map(|r| r.to_string()).unwrap_or_else(|_| "?".into());
    let array = if obj.hasattr("dtype")? && obj.hasattr("shape")? {
        obj.clone()
    } else {
        py.import("numpy")?.call_method1("asarray", (obj,)).map_err(|_| {
            InvalidAction::new_err(format!("invalid action {}: expected an array of {n} float(s)", describe()))
        })?
    };
    let dtype = array.getattr("dtype")?;
    let kind: String = dtype.getattr("kind")?.extract()?;
    let itemsize: usize = dtype.getattr("itemsize")?.extract()?;
    let Some(tag) = BoxDtype::of(&kind, itemsize) else {
        return Err(InvalidAction::new_err(format!(
            "invalid action {}: dtype {} is not supported; expected float32, float64 or an integer dtype",
            describe(),
            dtype.str()?
        )));
    };
    let shape: Vec<usize> = array.getattr("shape")?.extract()?;
    if shape != [n] {
        return Err(InvalidAction::new_err(format!(
            "invalid action {}: shape {:?} but the action space has shape ({n},)",
            describe(),
            shape
        )));
    }
    let values: Vec<f64> = array.call_method0("tolist")?.extract()?;
    if let Some(bad) = values.iter().find(|v| !v.is_finite()) {
        return Err(InvalidAction::new_err(format!("invalid action {}: {bad} is not a finite number", describe())));
    }
    Ok(BoxAction { values, dtype: tag })
}

/// [`box_action`] for a 1-d float32 or float64 NumPy array of length `n` with finite
/// values; None sends anything else (other dtypes, shapes, non-finite values, lists)
/// through the general path and its messages.
fn box_action_fast(obj: &Bound<'_, PyAny>, n: usize) -> Option<BoxAction> {
    let (values, dtype) = if let Ok(a) = obj.cast::<PyArray1<f32>>() {
        let a = a.try_readonly().ok()?;
        (a.as_array().iter().map(|&v| f64::from(v)).collect::<Vec<f64>>(), BoxDtype::F32)
    } else if let Ok(a) = obj.cast::<PyArray1<f64>>() {
        let a = a.try_readonly().ok()?;
        (a.as_array().to_vec(), BoxDtype::F64)
    } else {
        return None;
    };
    (values.len() == n && values.iter().all(|v| v.is_finite())).then_some(BoxAction { values, dtype })
}
