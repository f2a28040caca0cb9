//! Reading actions the way Gymnasium's spaces accept them, with clear errors otherwise.

use crate::errors::{InvalidAction, InvalidActionKey, InvalidActionType};
use fastgym_core::envs::num::{Num, Ty};
use fastgym_core::envs::RawAction;
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyBool, PyFloat, PyInt, PyList, PyTuple, PyType};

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
        // Not an integer: Gymnasium's env indexes a list with it, which raises TypeError.
        None => Err(InvalidActionType::new_err(format!(
            "invalid action {}: expected an integer in Discrete({n}), one of 0..{} (or -{n}..-1, counted from the end)",
            obj.repr().map(|r| r.to_string()).unwrap_or_else(|_| "?".into()),
            n - 1
        ))),
        _ => Err(InvalidAction::new_err(format!(
            "invalid action {}: expected an integer in Discrete({n}), one of 0..{} (or -{n}..-1, counted from the end)",
            obj.repr().map(|r| r.to_string()).unwrap_or_else(|_| "?".into()),
            n - 1
        ))),
    }
}

/// The integer of an action that Gymnasium's toy-text envs find in `P[s]` although it is no
/// integer: a Python float or NumPy floating-point scalar with an integral value (`P[s][3.0]`
/// is `P[s][3]`, as the two are equal and hash alike) or an `np.bool_`. None for anything
/// else (a non-integral or non-finite float gives None: Gymnasium's lookup raises `KeyError`).
fn integral_key(obj: &Bound<'_, PyAny>) -> Option<i64> {
    static NUMPY_FLOATING: PyOnceLock<Py<PyType>> = PyOnceLock::new();
    static NUMPY_BOOL: PyOnceLock<Py<PyType>> = PyOnceLock::new();
    let py = obj.py();
    let is = |cell: &PyOnceLock<Py<PyType>>, name: &str| {
        cell.import(py, "numpy", name).and_then(|t| obj.is_instance(t)).unwrap_or(false)
    };
    if is(&NUMPY_BOOL, "bool_") {
        return obj.is_truthy().ok().map(i64::from);
    }
    if !(obj.is_instance_of::<PyFloat>() || is(&NUMPY_FLOATING, "floating")) {
        return None;
    }
    let v: f64 = obj.call_method0("__float__").and_then(|f| f.extract()).ok()?;
    // Integral and within i64 (2**63 is the first float beyond it).
    (v.fract() == 0.0 && v.abs() < i64::MAX as f64).then_some(v as i64)
}

/// An action for the `Discrete(n)` of a toy-text env, read as Gymnasium's envs read it, as
/// a key of `P[s]`: what [`discrete_unsigned`] takes (a Python int first, the fast path),
/// and also a float with an integral value or an `np.bool_` ([`integral_key`]). A NumPy
/// array, even of 0 dimensions, is refused with an exception that is also a `TypeError`,
/// the error Gymnasium's lookup raises (`unhashable type: 'numpy.ndarray'`).
#[inline(always)]
pub fn discrete_key(obj: &Bound<'_, PyAny>, n: usize) -> PyResult<(usize, Option<u8>)> {
    if obj.is_exact_instance_of::<PyInt>() {
        if let Ok(v) = obj.extract::<i64>() {
            if v >= 0 && (v as u64) < n as u64 {
                return Ok((v as usize, None));
            }
        }
    }
    discrete_key_slow(obj, n)
}

#[cold]
fn discrete_key_slow(obj: &Bound<'_, PyAny>, n: usize) -> PyResult<(usize, Option<u8>)> {
    let py = obj.py();
    let shown = || obj.repr().map(|r| r.to_string()).unwrap_or_else(|_| "?".into());
    if obj.hash().is_err() {
        return Err(InvalidActionType::new_err(format!(
            "invalid action {}: expected an integer in Discrete({n}); Gymnasium's env looks the action up in \
             P[s], which raises TypeError for an unhashable {} (for a NumPy array, give int(a) or a.item())",
            shown(),
            obj.get_type().name().map(|t| t.to_string()).unwrap_or_default()
        )));
    }
    let found = match integral_key(obj) {
        Some(v) if v >= 0 && (v as u64) < n as u64 => Ok((v as usize, None)),
        Some(_) => Err(InvalidAction::new_err(format!(
            "invalid action {}: expected an integer in Discrete({n}), one of 0..{}",
            shown(),
            n - 1
        ))),
        None => discrete_unsigned(obj, n, false),
    };
    // Not in P[s]: also the KeyError Gymnasium's lookup raises.
    found.map_err(|e| {
        if e.is_instance_of::<InvalidAction>(py) {
            InvalidActionKey::new_err(e.value(py).to_string())
        } else {
            e
        }
    })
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
    discrete_rows(actions, n, k, strict, false, false)
}

/// [`discrete_batch`] for a toy-text env ([`discrete_key`]): a float array with integral
/// values and a bool array are also taken, as `SyncVectorEnv` hands each sub-env an
/// `np.float64` or `np.bool_` that its `P[s]` finds.
pub fn key_batch<'py>(actions: &Bound<'py, PyAny>, n: usize, k: usize) -> PyResult<DiscreteRows<'py>> {
    let py = actions.py();
    // An action not in P[s]: also the KeyError the sub-env's lookup raises.
    discrete_rows(actions, n, k, false, false, true).map_err(|e| {
        if e.is_instance_of::<InvalidAction>(py) {
            InvalidActionKey::new_err(e.value(py).to_string())
        } else {
            e
        }
    })
}

/// [`discrete_batch`] for an env that also takes `-k..-1` ([`discrete_index`]), each read
/// as `k + a`.
pub fn index_batch<'py>(actions: &Bound<'py, PyAny>, n: usize, k: usize) -> PyResult<DiscreteRows<'py>> {
    discrete_rows(actions, n, k, false, true, false)
}

fn discrete_rows<'py>(
    actions: &Bound<'py, PyAny>,
    n: usize,
    k: usize,
    strict: bool,
    negative: bool,
    key: bool,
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
        if key && kind == "f" {
            return float_keys(&a, n, k);
        }
        // An env that indexes a list with the action raises TypeError for a non-integer.
        let refuse = |msg: String| if negative { InvalidActionType::new_err(msg) } else { InvalidAction::new_err(msg) };
        if kind != "i" && kind != "u" && kind != "b" {
            return Err(refuse(format!(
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
        // A bool array, or a list holding an np.bool_, hands the sub-envs np.bool_ values.
        let numpy_bools = kind == "b"
            && (actions.is_instance(&np.getattr("ndarray")?)? || {
                let bool_type = np.getattr("bool_")?;
                let mut any = false;
                for item in actions.try_iter()? {
                    any |= item?.is_instance(&bool_type)?;
                }
                any
            });
        if numpy_bools && !key {
            // The sync env passes each sub-env an np.bool_, which no Discrete contains (a
            // list of Python bools, on the other hand, passes ints).
            return Err(refuse(format!(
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

/// The rows of a float array of actions for a toy-text batch: each an integer in `0..k`
/// written as a float (what the sub-env's `P[s]` finds), else the first bad sub-env named.
fn float_keys<'py>(a: &Bound<'py, PyAny>, n: usize, k: usize) -> PyResult<DiscreteRows<'py>> {
    let shape: Vec<usize> = a.getattr("shape")?.extract()?;
    if shape != [n] {
        return Err(InvalidAction::new_err(format!(
            "invalid actions: shape {shape:?} but the batch has {n} sub-envs; expected an array of shape ({n},)"
        )));
    }
    let values: Vec<f64> = a.call_method1("astype", ("float64",))?.call_method0("tolist")?.extract()?;
    let mut out = Vec::with_capacity(n);
    for (i, &v) in values.iter().enumerate() {
        if !(v.fract() == 0.0 && v >= 0.0 && v < k as f64) {
            return Err(InvalidAction::new_err(format!(
                "invalid action {v} for sub-env {i}: expected an integer in Discrete({k}), one of 0..{} \
                 (a float with an integral value is taken)",
                k - 1
            )));
        }
        out.push(v as u8);
    }
    Ok((out, None))
}

/// The type NumPy gives an element of an array of this dtype (`dtype.kind`,
/// `dtype.itemsize`) in Gymnasium's arithmetic, or None for a dtype a Box action cannot have.
fn element_ty(kind: &str, itemsize: usize) -> Option<Ty> {
    match (kind, itemsize) {
        ("f", 2) => Some(Ty::F16),
        ("f", 4) => Some(Ty::F32),
        ("f", 8) => Some(Ty::F64),
        ("i", _) | ("u", _) => Some(Ty::Int),
        _ => None,
    }
}

/// The type of a Python float or int (exactly those types), or None.
fn python_number_ty(item: &Bound<'_, PyAny>) -> Option<Ty> {
    if item.is_exact_instance_of::<PyFloat>() {
        Some(Ty::PyFloat)
    } else if item.is_exact_instance_of::<PyInt>() {
        Some(Ty::PyInt)
    } else {
        None
    }
}

/// A list or tuple of Python floats and ints: its first value (Gymnasium's `action[0]`)
/// with that Python type (which Gymnasium's arithmetic keeps, unlike an array's). None for
/// anything else.
fn python_number_item(obj: &Bound<'_, PyAny>) -> PyResult<Option<Num>> {
    let items: Vec<Bound<'_, PyAny>> = if let Ok(list) = obj.cast::<PyList>() {
        list.iter().collect()
    } else if let Ok(tuple) = obj.cast::<PyTuple>() {
        tuple.iter().collect()
    } else {
        return Ok(None);
    };
    if items.is_empty() || !items.iter().all(|i| python_number_ty(i).is_some()) {
        return Ok(None);
    }
    let Some(ty) = python_number_ty(&items[0]) else { return Ok(None) };
    Ok(items[0].extract::<f64>().ok().map(|value| Num::new(value, ty)))
}

/// Why an array of this dtype kind and item size cannot be a Box action.
fn unsupported_dtype(kind: &str, itemsize: usize) -> &'static str {
    if kind == "f" && itemsize > 8 {
        "Gymnasium computes with it in the C long double's extended precision, which fastgym's core \
         does not have; expected float16, float32, float64 or an integer dtype"
    } else {
        "expected float16, float32, float64 or an integer dtype"
    }
}

fn refuse_non_finite(obj: &Bound<'_, PyAny>, n: Num) -> PyResult<Num> {
    if n.value.is_finite() {
        return Ok(n);
    }
    let shown = obj.repr().map(|r| r.to_string()).unwrap_or_else(|_| "?".into());
    Err(InvalidAction::new_err(format!("invalid action {shown}: {} is not a finite number", n.value)))
}

/// Reads an action for a `Box` of shape `(1,)` as Gymnasium's envs read it, `action[0]`
/// with the type it has in their arithmetic: a NumPy array (or anything `np.asarray` turns
/// into one) of shape `(k,)`, `k >= 1` (Gymnasium reads the first element and ignores the
/// others), of float16, float32, float64 or integer dtype gives its first element in that
/// dtype; a list or tuple of Python floats and ints gives the first Python number. The
/// value must be finite. Range is not checked: the envs clip as Gymnasium does.
#[inline(always)]
pub fn box_value(obj: &Bound<'_, PyAny>) -> PyResult<Num> {
    // The common case first: a float32 or float64 array of one value (what
    // `action_space.sample()` and most agents give), read without Python calls.
    let fast = if let Ok(a) = obj.cast::<PyArray1<f32>>() {
        a.get_owned(0).filter(|_| a.len() == 1).map(|v| Num::new(f64::from(v), Ty::F32))
    } else if let Ok(a) = obj.cast::<PyArray1<f64>>() {
        a.get_owned(0).filter(|_| a.len() == 1).map(|v| Num::new(v, Ty::F64))
    } else {
        None
    };
    if let Some(n) = fast {
        return refuse_non_finite(obj, n);
    }
    if let Some(n) = python_number_item(obj)? {
        return refuse_non_finite(obj, n);
    }
    let py = obj.py();
    let describe = || obj.repr().map(|r| r.to_string()).unwrap_or_else(|_| "?".into());
    let array = if obj.hasattr("dtype")? && obj.hasattr("shape")? {
        obj.clone()
    } else {
        py.import("numpy")?.call_method1("asarray", (obj,)).map_err(|_| {
            InvalidAction::new_err(format!("invalid action {}: expected an array of 1 float", describe()))
        })?
    };
    let dtype = array.getattr("dtype")?;
    let kind: String = dtype.getattr("kind")?.extract()?;
    let itemsize: usize = dtype.getattr("itemsize")?.extract()?;
    let Some(ty) = element_ty(&kind, itemsize) else {
        return Err(InvalidAction::new_err(format!(
            "invalid action {}: dtype {} is not supported: {}",
            describe(),
            dtype.str()?,
            unsupported_dtype(&kind, itemsize)
        )));
    };
    let shape: Vec<usize> = array.getattr("shape")?.extract()?;
    if shape.len() != 1 || shape[0] == 0 {
        return Err(InvalidAction::new_err(format!(
            "invalid action {}: shape {shape:?} but the action space has shape (1,) (an array of \
             one dimension is read as Gymnasium reads it, its first element)",
            describe()
        )));
    }
    let first: f64 = array.get_item(0)?.call_method0("__float__")?.extract()?;
    refuse_non_finite(obj, Num::new(first, ty))
}

/// Reads the actions of a batch of `n` sub-envs of `Box(shape=(1,))`: sub-env `i` gets row
/// `i` as `SyncVectorEnv` gives it to its single env, with the array's dtype (which decides
/// the precision of its step); anything but an array goes row by row through [`box_value`],
/// as the single env reads each row. Errors name the first bad sub-env.
pub fn box_batch(actions: &Bound<'_, PyAny>, n: usize) -> PyResult<Vec<Num>> {
    let expected = format!("expected an array of shape ({n}, 1) (one row of one value per sub-env)");
    let checked = |i: usize, v: f64, ty: Ty| -> PyResult<Num> {
        if !v.is_finite() {
            return Err(InvalidAction::new_err(format!("invalid action for sub-env {i}: {v} is not a finite number")));
        }
        Ok(Num::new(v, ty))
    };
    // The common case: a float32 or float64 array of shape (n, 1).
    if let Ok(a) = actions.cast::<PyArray2<f32>>() {
        if let Ok(r) = a.try_readonly() {
            let v = r.as_array();
            if v.shape() == [n, 1] {
                return v.iter().enumerate().map(|(i, &x)| checked(i, f64::from(x), Ty::F32)).collect();
            }
        }
    } else if let Ok(a) = actions.cast::<PyArray2<f64>>() {
        if let Ok(r) = a.try_readonly() {
            let v = r.as_array();
            if v.shape() == [n, 1] {
                return v.iter().enumerate().map(|(i, &x)| checked(i, x, Ty::F64)).collect();
            }
        }
    }
    if actions.cast::<PyUntypedArray>().is_ok() {
        let dtype = actions.getattr("dtype")?;
        let kind: String = dtype.getattr("kind")?.extract()?;
        let itemsize: usize = dtype.getattr("itemsize")?.extract()?;
        let Some(ty) = element_ty(&kind, itemsize) else {
            return Err(InvalidAction::new_err(format!(
                "invalid actions: dtype {} is not supported: {}; {expected}",
                dtype.str()?,
                unsupported_dtype(&kind, itemsize)
            )));
        };
        let shape: Vec<usize> = actions.getattr("shape")?.extract()?;
        if shape.len() != 2 || shape[0] != n || shape[1] == 0 {
            return Err(InvalidAction::new_err(format!("invalid actions: shape {shape:?}; {expected}")));
        }
        // Each sub-env reads its row's first element, as Gymnasium's envs read `action[0]`.
        let first = actions.get_item((pyo3::types::PySlice::full(actions.py()), 0))?;
        let values: Vec<f64> = first.call_method1("astype", ("float64",))?.call_method0("tolist")?.extract()?;
        return values.iter().enumerate().map(|(i, &v)| checked(i, v, ty)).collect();
    }
    // Anything else (a list of rows, say) row by row, as SyncVectorEnv hands it over.
    let describe = || actions.repr().map(|r| r.to_string()).unwrap_or_else(|_| "?".into());
    let items: Vec<Bound<'_, PyAny>> = match actions.try_iter() {
        Ok(it) => it.collect::<PyResult<_>>()?,
        Err(_) => return Err(InvalidAction::new_err(format!("invalid actions {}: {expected}", describe()))),
    };
    if items.len() != n {
        return Err(InvalidAction::new_err(format!(
            "invalid actions: {} rows but the batch has {n} sub-envs; {expected}",
            items.len()
        )));
    }
    items
        .iter()
        .enumerate()
        .map(|(i, x)| {
            box_value(x).map_err(|e| {
                let msg = e.value(actions.py()).to_string();
                InvalidAction::new_err(format!("sub-env {i}: {msg}"))
            })
        })
        .collect()
}

/// The float type of the values [`floats_typed`] read.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FloatWidth {
    /// float32 (a float32 array, or a sequence NumPy makes a float32 array of).
    Single,
    /// float16: an env whose arithmetic follows the action's type computes in float16.
    Half,
    /// float64, or integers.
    Other,
}

/// The [`RawAction`] of values read by [`floats_typed`]: [`RawAction::Floats32`] for float32
/// values and [`RawAction::Floats16`] for float16 ones if the env asks for it
/// (`float32_actions`: its Gymnasium step computes in the action's precision), else
/// [`RawAction::Floats`].
pub fn floats_raw(
    typed: ([f64; RawAction::MAX_FLOATS], FloatWidth),
    len: usize,
    float32_actions: bool,
) -> PyResult<RawAction> {
    Ok(match typed {
        (values, FloatWidth::Half) if float32_actions => RawAction::Floats16 { len, values },
        (values, FloatWidth::Single) if float32_actions => RawAction::Floats32 { len, values },
        (values, _) => RawAction::Floats { len, values },
    })
}

/// The values of an action of `Box(shape=(len,))` read as float64, as Gymnasium's Box2D
/// envs read theirs (`np.clip(action, -1, 1).astype(np.float64)`): anything NumPy takes as
/// an array of `len` numbers of float16, float32, float64 or integer dtype. Another shape,
/// another dtype (bool, long double, ...: refused as [`box_value`] refuses them), or a NaN
/// or infinite value is refused, naming it.
/// Also says whether the values are float32 (a float32 array, or a sequence NumPy makes a
/// float32 array of, such as one of `np.float32` scalars).
pub fn floats_typed(obj: &Bound<'_, PyAny>, len: usize) -> PyResult<([f64; RawAction::MAX_FLOATS], FloatWidth)> {
    let mut out = [0.0; RawAction::MAX_FLOATS];
    if let Ok(a) = obj.cast::<PyArray1<f32>>() {
        if let Ok(r) = a.try_readonly() {
            if r.len() == len {
                for (o, &v) in out.iter_mut().zip(r.as_array().iter()) {
                    *o = f64::from(v);
                }
                return Ok((finite_floats(obj, out, len)?, FloatWidth::Single));
            }
        }
    } else if let Ok(a) = obj.cast::<PyArray1<f64>>() {
        if let Ok(r) = a.try_readonly() {
            if r.len() == len {
                for (o, &v) in out.iter_mut().zip(r.as_array().iter()) {
                    *o = v;
                }
                return Ok((finite_floats(obj, out, len)?, FloatWidth::Other));
            }
        }
    }
    let describe = || obj.repr().map(|r| r.to_string()).unwrap_or_else(|_| "?".into());
    let expected = format!("expected an array of shape ({len},) of numbers");
    let array = obj
        .py()
        .import("numpy")?
        .call_method1("asarray", (obj,))
        .map_err(|_| InvalidAction::new_err(format!("invalid action {}: {expected}", describe())))?;
    let dtype = array.getattr("dtype")?;
    let kind: String = dtype.getattr("kind")?.extract()?;
    let itemsize: usize = dtype.getattr("itemsize")?.extract()?;
    // The dtypes and messages of `box_value`, the shape-(1,) reader.
    let width = match element_ty(&kind, itemsize) {
        Some(Ty::F32) => FloatWidth::Single,
        Some(Ty::F16) => FloatWidth::Half,
        Some(_) => FloatWidth::Other,
        None => {
            return Err(InvalidAction::new_err(format!(
                "invalid action {}: dtype {} is not supported: {}",
                describe(),
                dtype.str()?,
                unsupported_dtype(&kind, itemsize)
            )))
        }
    };
    let shape: Vec<usize> = array.getattr("shape")?.extract()?;
    if shape != [len] {
        return Err(InvalidAction::new_err(format!(
            "invalid action {}: shape {shape:?} but the action space has shape ({len},); {expected}",
            describe()
        )));
    }
    let values: Vec<f64> = array.call_method1("astype", ("float64",))?.call_method0("tolist")?.extract()?;
    out[..len].copy_from_slice(&values);
    Ok((finite_floats(obj, out, len)?, width))
}

fn finite_floats(
    obj: &Bound<'_, PyAny>,
    out: [f64; RawAction::MAX_FLOATS],
    len: usize,
) -> PyResult<[f64; RawAction::MAX_FLOATS]> {
    if let Some(v) = out[..len].iter().find(|v| !v.is_finite()) {
        let describe = obj.repr().map(|r| r.to_string()).unwrap_or_else(|_| "?".into());
        return Err(InvalidAction::new_err(format!("invalid action {describe}: {v} is not a finite number")));
    }
    Ok(out)
}

/// The actions of a batch of `n` sub-envs of `Box(shape=(len,))`: row `i` for sub-env `i`,
/// each read by [`floats_typed`]; errors name the first bad sub-env.
pub fn floats_batch(
    actions: &Bound<'_, PyAny>,
    n: usize,
    len: usize,
) -> PyResult<Vec<([f64; RawAction::MAX_FLOATS], FloatWidth)>> {
    let expected = format!("expected an array of shape ({n}, {len}) (one row per sub-env)");
    let array = actions
        .py()
        .import("numpy")?
        .call_method1("asarray", (actions,))
        .map_err(|_| InvalidAction::new_err(format!("invalid actions: {expected}")))?;
    let shape: Vec<usize> = array.getattr("shape")?.extract()?;
    if shape.len() != 2 || shape[0] != n || shape[1] != len {
        return Err(InvalidAction::new_err(format!("invalid actions: shape {shape:?}; {expected}")));
    }
    (0..n)
        .map(|i| {
            floats_typed(&array.get_item(i)?, len).map_err(|e| {
                let msg = e.value(actions.py()).to_string();
                InvalidAction::new_err(format!("sub-env {i}: {msg}"))
            })
        })
        .collect()
}
