//! `ContinuousMountainCarCore`, for
//! `fastgym.envs.classic_control.continuous_mountain_car.Continuous_MountainCarEnv`.

use crate::action::{self, BoxDtype};
use crate::env::frame_array;
use crate::errors::to_py as core_error;
use crate::errors::{InvalidAction, ResetNeeded};
use crate::rng::{from_state, to_state, RngState};
use crate::slot::RngSlot;
use fastgym_core::envs::continuous_mountain_car::{self as cmc, ContinuousMountainCar, Num, Ty};
use fastgym_core::render::mountain_car::{mountain_car_frame, mountain_car_frame_f32};
use numpy::{PyArray1, PyArray3, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyTuple};

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyContinuousMountainCar>()?;
    Ok(())
}

fn no_episode() -> PyErr {
    ResetNeeded::new_err("cannot call step() before reset()")
}

// ---------------------------------------------------------------------------------------
// MountainCarContinuous-v0

#[pyclass(module = "fastgym._core", name = "ContinuousMountainCarCore")]
pub struct PyContinuousMountainCar {
    pub env: ContinuousMountainCar,
    state: Option<cmc::State>,
    pub slot: RngSlot,
}

/// A [`Num`] across the boundary: its value and the code of its type.
type SavedNum = (f64, u8);
/// Goal velocity, state, generator state, and the physics (`CONTINUOUS_PARAMS`, in
/// order; last, so that the others keep their places).
type SavedContinuous = (SavedNum, Option<(SavedNum, SavedNum)>, Option<RngState>, [SavedNum; 7]);

/// MountainCarContinuous's physics, by Gymnasium's attribute names.
const CONTINUOUS_PARAMS: [&str; 7] =
    ["min_action", "max_action", "min_position", "max_position", "max_speed", "goal_position", "power"];

fn continuous_param<'a>(env: &'a mut ContinuousMountainCar, name: &str) -> PyResult<&'a mut Num> {
    Ok(match name {
        "min_action" => &mut env.min_action,
        "max_action" => &mut env.max_action,
        "min_position" => &mut env.min_position,
        "max_position" => &mut env.max_position,
        "max_speed" => &mut env.max_speed,
        "goal_position" => &mut env.goal_position,
        "power" => &mut env.power,
        _ => {
            return Err(pyo3::exceptions::PyAttributeError::new_err(format!(
                "MountainCarContinuous has no parameter {name:?}; it has {CONTINUOUS_PARAMS:?}"
            )))
        }
    })
}

const TYPES: [Ty; 5] = [Ty::PyInt, Ty::PyFloat, Ty::Int, Ty::F32, Ty::F64];
/// A number and the name of its type, as Python sees them.
type NamedNum = (f64, &'static str);
/// The names Python sees for [`TYPES`].
const TYPE_NAMES: [&str; 5] = ["int", "float", "int64", "float32", "float64"];

fn ty_code(ty: Ty) -> u8 {
    TYPES.iter().position(|&t| t == ty).unwrap_or(1) as u8
}

pub(crate) fn saved(n: Num) -> SavedNum {
    (n.value, ty_code(n.ty))
}

pub(crate) fn restored((value, code): SavedNum) -> PyResult<Num> {
    let ty =
        *TYPES.get(code as usize).ok_or_else(|| PyValueError::new_err(format!("corrupt number type code {code}")))?;
    Ok(Num::new(value, ty))
}

/// A Python or NumPy number with the type Gymnasium's arithmetic would give it.
fn typed_number(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Num> {
    if obj.is_exact_instance_of::<PyFloat>() {
        return Ok(Num::new(obj.extract()?, Ty::PyFloat));
    }
    if obj.is_instance_of::<PyInt>() || obj.is_instance_of::<PyBool>() {
        let value: f64 = obj.extract().or_else(|_| obj.call_method0("__float__")?.extract())?;
        return Ok(Num::new(value, Ty::PyInt));
    }
    if let Ok(dtype) = obj.getattr("dtype") {
        let kind: char = dtype.getattr("kind")?.extract()?;
        let itemsize: usize = dtype.getattr("itemsize")?.extract()?;
        let ty = match (kind, itemsize) {
            ('f', 4) => Some(Ty::F32),
            ('f', 8) => Some(Ty::F64),
            ('i' | 'u', _) => Some(Ty::Int),
            _ => None,
        };
        if let Some(ty) = ty {
            let value: f64 = obj.call_method0("__float__")?.extract()?;
            return Ok(Num::new(value, ty));
        }
    }
    let value: f64 = obj.call_method0("__float__").and_then(|v| v.extract()).map_err(|_| {
        PyValueError::new_err(format!(
            "{what} must be a real number, got {}",
            obj.repr().map(|r| r.to_string()).unwrap_or_default()
        ))
    })?;
    Ok(Num::new(value, Ty::PyFloat))
}

/// The action's `action[0]` with its type: a NumPy array (or anything `np.asarray` reads)
/// of shape (1,) and float32, float64 or integer dtype, or a list or tuple holding one
/// Python float or int (which Gymnasium's arithmetic treats as Python numbers).
fn continuous_action(obj: &Bound<'_, PyAny>) -> PyResult<Num> {
    // The common case first: a float32 or float64 array of one finite value.
    let fast = if let Ok(a) = obj.cast::<PyArray1<f32>>() {
        a.get_owned(0).filter(|_| a.len() == 1).map(|v| Num::new(f64::from(v), Ty::F32))
    } else if let Ok(a) = obj.cast::<PyArray1<f64>>() {
        a.get_owned(0).filter(|_| a.len() == 1).map(|v| Num::new(v, Ty::F64))
    } else {
        None
    };
    if let Some(n) = fast.filter(|n| n.value.is_finite()) {
        return Ok(n);
    }
    if let Some(n) = python_number_item(obj)? {
        if !n.value.is_finite() {
            return Err(InvalidAction::new_err(format!(
                "invalid action {}: {} is not a finite number",
                obj.repr()?,
                n.value
            )));
        }
        return Ok(n);
    }
    let a = action::box_action(obj, 1)?;
    Ok(Num::new(a.values[0], ty_of(a.dtype)))
}

/// The number type a Box action's dtype gives its value.
pub(crate) fn ty_of(dtype: BoxDtype) -> Ty {
    match dtype {
        BoxDtype::F32 => Ty::F32,
        BoxDtype::F64 => Ty::F64,
        BoxDtype::Int => Ty::Int,
    }
}

/// A list or tuple of one Python float or int: its value with that Python type (which
/// Gymnasium's arithmetic keeps, unlike an array's). None for anything else.
pub(crate) fn python_number_item(obj: &Bound<'_, PyAny>) -> PyResult<Option<Num>> {
    let item = if let Ok(list) = obj.cast::<PyList>() {
        (list.len() == 1).then(|| list.get_item(0)).transpose()?
    } else if let Ok(tuple) = obj.cast::<PyTuple>() {
        (tuple.len() == 1).then(|| tuple.get_item(0)).transpose()?
    } else {
        None
    };
    let Some(item) = item else {
        return Ok(None);
    };
    let ty = if item.is_exact_instance_of::<PyFloat>() {
        Ty::PyFloat
    } else if item.is_exact_instance_of::<PyInt>() {
        Ty::PyInt
    } else {
        return Ok(None);
    };
    Ok(item.extract::<f64>().ok().map(|value| Num::new(value, ty)))
}

#[pymethods]
impl PyContinuousMountainCar {
    /// `goal_velocity` is a Python or NumPy number; its type decides how Gymnasium compares
    /// the velocity with it (a Python float is rounded to float32 against a float32).
    #[new]
    #[pyo3(signature = (goal_velocity=None))]
    fn new(goal_velocity: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let goal = match goal_velocity {
            Some(g) => typed_number(g, "goal_velocity")?,
            None => ContinuousMountainCar::default().goal_velocity,
        };
        Ok(PyContinuousMountainCar { env: ContinuousMountainCar::new(goal), state: None, slot: RngSlot::default() })
    }

    fn __getnewargs__(&self) -> (Option<f64>,) {
        (None,)
    }

    fn __getstate__(&mut self, py: Python<'_>) -> PyResult<SavedContinuous> {
        let state = self.state.map(|s| (saved(s.position), saved(s.velocity)));
        let mut env = self.env;
        let mut params = [(0.0, 0); 7];
        for (p, name) in params.iter_mut().zip(CONTINUOUS_PARAMS) {
            *p = saved(*continuous_param(&mut env, name)?);
        }
        Ok((saved(self.env.goal_velocity), state, self.slot.current(py)?.as_ref().map(to_state), params))
    }

    fn __setstate__(&mut self, s: SavedContinuous) -> PyResult<()> {
        let (goal, state, rng, params) = s;
        let mut env = ContinuousMountainCar::new(restored(goal)?);
        for (p, name) in params.iter().zip(CONTINUOUS_PARAMS) {
            *continuous_param(&mut env, name)? = restored(*p)?;
        }
        self.env = env;
        self.state = match state {
            Some((p, v)) => Some(cmc::State { position: restored(p)?, velocity: restored(v)? }),
            None => None,
        };
        self.slot = RngSlot { rng: rng.map(from_state), linked: None };
        Ok(())
    }

    /// `(value, type name)` of the goal velocity.
    #[getter]
    fn goal_velocity(&self) -> (f64, &'static str) {
        let g = self.env.goal_velocity;
        (g.value, TYPE_NAMES[ty_code(g.ty) as usize])
    }

    #[setter]
    fn set_goal_velocity(&mut self, value: &Bound<'_, PyAny>) -> PyResult<()> {
        self.env.goal_velocity = typed_number(value, "goal_velocity")?;
        Ok(())
    }

    /// `(value, type name)` of the parameter called `name` (Gymnasium's attribute names,
    /// e.g. "power").
    fn param(&mut self, name: &str) -> PyResult<(f64, &'static str)> {
        let n = *continuous_param(&mut self.env, name)?;
        Ok((n.value, TYPE_NAMES[ty_code(n.ty) as usize]))
    }

    /// Sets a parameter to a Python or NumPy number, kept with its type, used from the next
    /// step on.
    fn set_param(&mut self, name: &str, value: &Bound<'_, PyAny>) -> PyResult<()> {
        let n = typed_number(value, name)?;
        *continuous_param(&mut self.env, name)? = n;
        Ok(())
    }

    /// Starts an episode at a position uniform in `[low, high)`, at rest, and returns the
    /// observation. Seeds from OS entropy if never seeded.
    #[pyo3(signature = (low=cmc::RESET_LOW, high=cmc::RESET_HIGH))]
    fn reset<'py>(&mut self, py: Python<'py>, low: f64, high: f64) -> PyResult<Bound<'py, PyArray1<f32>>> {
        if self.slot.rng.is_none() {
            self.slot.seed_from_entropy()?;
        }
        let s = self.slot.draw(py, |rng| self.env.reset(rng, low, high))?.map_err(core_error)?;
        self.state = Some(s);
        Ok(PyArray1::from_slice(py, &s.obs()))
    }

    /// `(obs, reward, terminated, truncated, info)` after `action`, an array of one force
    /// (clipped to [-1, 1] for the push; its cost is 0.1 * action**2 unclipped).
    pub(crate) fn step<'py>(&mut self, py: Python<'py>, action: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyTuple>> {
        let a = continuous_action(action)?;
        let s = self.state.ok_or_else(no_episode)?;
        let t = self.env.step(&s, a).map_err(|e| {
            InvalidAction::new_err(format!(
                "invalid action {}: {e}",
                action.repr().map(|r| r.to_string()).unwrap_or_default()
            ))
        })?;
        self.state = Some(t.state);
        (PyArray1::from_slice(py, &t.state.obs()), t.reward, t.terminated, false, PyDict::new(py)).into_pyobject(py)
    }

    fn obs<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f32>>> {
        self.state.map(|s| PyArray1::from_slice(py, &s.obs()))
    }

    /// `((position, type name), (velocity, type name))`, or None before the first reset.
    fn state_parts(&self) -> Option<(NamedNum, NamedNum)> {
        let named = |n: Num| (n.value, TYPE_NAMES[ty_code(n.ty) as usize]);
        self.state.map(|s| (named(s.position), named(s.velocity)))
    }

    /// Sets `(position, velocity)`, each a Python or NumPy number keeping its type (a
    /// float32 state makes the next step's arithmetic float32, as in Gymnasium).
    fn set_state(&mut self, position: &Bound<'_, PyAny>, velocity: &Bound<'_, PyAny>) -> PyResult<()> {
        self.state = Some(cmc::State {
            position: typed_number(position, "position")?,
            velocity: typed_number(velocity, "velocity")?,
        });
        Ok(())
    }

    /// The `rgb_array` frame of the current state (None before the first reset).
    fn render<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyArray3<u8>>>> {
        let Some(s) = self.state else { return Ok(None) };
        let goal = self.env.goal_position.value;
        let canvas = py.detach(|| match s.position.ty {
            Ty::F32 => mountain_car_frame_f32(s.position.value as f32, goal),
            _ => mountain_car_frame(s.position.value, goal),
        });
        frame_array(py, canvas).map(Some)
    }
}

crate::rng_slot_methods!(PyContinuousMountainCar);
