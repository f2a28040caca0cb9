//! `PendulumCore`: one Pendulum for `fastgym.envs.classic_control.pendulum.PendulumEnv`,
//! and `render_pendulum`, its picture.

use crate::action::{self, BoxDtype};
use crate::env::frame_array as canvas_to_array;
use crate::errors::ResetNeeded;
use crate::rng::{from_state, to_state, RngState};
use crate::slot::RngSlot;
use fastgym_core::envs::pendulum::{Params, Pendulum, State, Torque, UniformError};
use fastgym_core::render::pendulum::{frame, MAX_SCREEN_DIM, SCREEN_DIM};
use numpy::npyffi::PY_ARRAY_API;
use numpy::{Element, PyArray1, PyArray3, PyArrayDescrMethods, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::{PyOverflowError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyPendulum>()?;
    m.add_function(wrap_pyfunction!(render_pendulum, m)?)?;
    Ok(())
}

/// Checks a picture size.
fn check_screen_dim(screen_dim: usize) -> PyResult<usize> {
    if screen_dim == 0 || screen_dim > MAX_SCREEN_DIM {
        return Err(PyValueError::new_err(format!(
            "screen_dim={screen_dim}: expected a picture side of 1 to {MAX_SCREEN_DIM} pixels"
        )));
    }
    Ok(screen_dim)
}

/// `(max_speed, max_torque, dt, g, m, l)`.
type ParamsTuple = (f64, f64, f64, f64, f64, f64);

/// The pickled form: parameters, `(th, thdot)`, `last_u` (value and whether float32),
/// generator state.
type Saved = (ParamsTuple, Option<(f64, f64)>, Option<(f64, bool)>, Option<RngState>);

fn params_tuple(p: &Params) -> ParamsTuple {
    (p.max_speed, p.max_torque, p.dt, p.g, p.m, p.l)
}

fn params_from((max_speed, max_torque, dt, g, m, l): ParamsTuple) -> Params {
    Params { max_speed, max_torque, dt, g, m, l }
}

pub(crate) fn torque_tuple(u: Torque) -> (f64, bool) {
    (u.value(), matches!(u, Torque::F32(_)))
}

pub(crate) fn torque_from((value, float32): (f64, bool)) -> Torque {
    if float32 {
        Torque::F32(value as f32)
    } else {
        Torque::F64(value)
    }
}

/// A NumPy scalar (`np.float64`, `np.float32`) holding `value`, as NumPy's arithmetic
/// returns it.
fn numpy_scalar<'py, T: Element + Copy>(py: Python<'py>, value: T) -> PyResult<Bound<'py, PyAny>> {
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

/// The action's one value and whether it is float32: a fast path for float32 and float64
/// arrays of shape `(1,)`, `action::box_action` (with its errors) for anything else.
#[inline(always)]
fn read_action(obj: &Bound<'_, PyAny>) -> PyResult<(f64, bool)> {
    if let Ok(a) = obj.cast::<PyArray1<f32>>() {
        if let (1, Some(v)) = (a.len(), a.get_owned(0)) {
            if v.is_finite() {
                return Ok((f64::from(v), true));
            }
        }
    } else if let Ok(a) = obj.cast::<PyArray1<f64>>() {
        if let (1, Some(v)) = (a.len(), a.get_owned(0)) {
            if v.is_finite() {
                return Ok((v, false));
            }
        }
    }
    let b = action::box_action(obj, 1)?;
    Ok((b.values[0], b.dtype == BoxDtype::F32))
}

#[pyclass(module = "fastgym._core", name = "PendulumCore")]
pub struct PyPendulum {
    pub game: Pendulum,
    state: Option<State>,
    last_u: Option<Torque>,
    pub slot: RngSlot,
}

impl PyPendulum {
    fn rng_state_now(&mut self, py: Python<'_>) -> PyResult<Option<RngState>> {
        Ok(self.slot.current(py)?.as_ref().map(to_state))
    }
}

#[pymethods]
impl PyPendulum {
    #[new]
    fn new() -> Self {
        PyPendulum { game: Pendulum::default(), state: None, last_u: None, slot: RngSlot::default() }
    }

    fn __getnewargs__<'py>(&self, py: Python<'py>) -> Bound<'py, PyTuple> {
        PyTuple::empty(py)
    }

    fn __getstate__(&mut self, py: Python<'_>) -> PyResult<Saved> {
        let state = self.state.map(|s| (s.th, s.thdot));
        Ok((params_tuple(&self.game.params), state, self.last_u.map(torque_tuple), self.rng_state_now(py)?))
    }

    fn __setstate__(&mut self, saved: Saved) {
        let (params, state, last_u, rng) = saved;
        self.game = Pendulum::new(params_from(params));
        self.state = state.map(|(th, thdot)| State { th, thdot });
        self.last_u = last_u.map(torque_from);
        self.slot = RngSlot { rng: rng.map(from_state), linked: None };
    }

    /// Sets the dynamics: the `PendulumEnv` attributes, as floats.
    #[pyo3(signature = (*, max_speed, max_torque, dt, g, m, l))]
    fn set_params(&mut self, max_speed: f64, max_torque: f64, dt: f64, g: f64, m: f64, l: f64) {
        self.game.params = Params { max_speed, max_torque, dt, g, m, l };
    }

    /// The dynamics as `set_params` takes them, as a dict.
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let p = &self.game.params;
        let d = PyDict::new(py);
        for (k, v) in
            [("max_speed", p.max_speed), ("max_torque", p.max_torque), ("dt", p.dt), ("g", p.g), ("m", p.m), ("l", p.l)]
        {
            d.set_item(k, v)?;
        }
        Ok(d)
    }

    /// Starts an episode with the angle uniform in `[-x, x)` and the velocity in `[-y, y)`
    /// and returns the observation. Seeds from OS entropy if never seeded. Raises
    /// `OverflowError` or `ValueError` where NumPy's `uniform` does.
    fn reset<'py>(&mut self, py: Python<'py>, x: f64, y: f64) -> PyResult<Bound<'py, PyArray1<f32>>> {
        if self.slot.rng.is_none() {
            self.slot.seed_from_entropy()?;
        }
        let s = self.slot.draw(py, |rng| self.game.reset(rng, x, y))?.map_err(|e| match e {
            UniformError::NotFinite { .. } => PyOverflowError::new_err(e.to_string()),
            UniformError::Negative { .. } => PyValueError::new_err(e.to_string()),
        })?;
        self.state = Some(s);
        self.last_u = None;
        Ok(PyArray1::from_slice(py, &s.obs()))
    }

    /// `(obs, reward, terminated, truncated, info)` after the torque `action`, an array of
    /// shape `(1,)` (float32, float64 or integer; clipped to `[-max_torque, max_torque]`).
    /// The reward is a `numpy.float64`, as Gymnasium's is.
    pub(crate) fn step<'py>(&mut self, py: Python<'py>, action: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyTuple>> {
        let (u, float32) = read_action(action)?;
        let Some(s) = self.state else {
            return Err(ResetNeeded::new_err("cannot call step() before reset()"));
        };
        let (t, torque) = self.game.step(&s, u, float32);
        self.state = Some(t.state);
        self.last_u = Some(torque);
        let obs = PyArray1::from_slice(py, &t.state.obs());
        (obs, numpy_scalar(py, t.reward)?, false, false, PyDict::new(py)).into_pyobject(py)
    }

    /// The current observation, or None before the first reset.
    fn obs<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f32>>> {
        self.state.map(|s| PyArray1::from_slice(py, &s.obs()))
    }

    /// `(th, thdot)`, or None before the first reset.
    fn get_state(&self) -> Option<(f64, f64)> {
        self.state.map(|s| (s.th, s.thdot))
    }

    /// Sets the state (None forgets it, as before the first reset).
    fn set_state(&mut self, state: Option<(f64, f64)>) {
        self.state = state.map(|(th, thdot)| State { th, thdot });
    }

    /// The last clipped torque as Gymnasium keeps it (`np.float32` for a float32 action,
    /// else `np.float64`), or None after a reset.
    fn last_u<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.last_u
            .map(|u| match u {
                Torque::F32(v) => numpy_scalar(py, v),
                Torque::F64(v) => numpy_scalar(py, v),
            })
            .transpose()
    }

    /// Sets `last_u` (None after a reset; `float32` as for a float32 action).
    #[pyo3(signature = (value, float32=false))]
    fn set_last_u(&mut self, value: Option<f64>, float32: bool) {
        self.last_u = value.map(|v| torque_from((v, float32)));
    }

    /// The picture of the current state (see `render_pendulum`), or None before a reset.
    #[pyo3(signature = (screen_dim=SCREEN_DIM))]
    fn render<'py>(&self, py: Python<'py>, screen_dim: usize) -> PyResult<Option<Bound<'py, PyArray3<u8>>>> {
        let Some(s) = self.state else { return Ok(None) };
        let dim = check_screen_dim(screen_dim)?;
        let u = self.last_u.map(Torque::value);
        let canvas = py.detach(|| frame(s.th, u, dim));
        canvas_to_array(py, canvas).map(Some)
    }
}

crate::rng_slot_methods!(PyPendulum);

/// Pendulum-v1's ``rgb_array`` picture of the pendulum at angle ``theta`` (0 upright,
/// counter-clockwise positive) with the arrow of the last torque ``last_u`` (none if None),
/// laid out as Gymnasium 1.4 draws it.
///
/// Returns a ``numpy.uint8`` array of shape ``(screen_dim, screen_dim, 3)``.
#[pyfunction]
#[pyo3(signature = (theta, last_u=None, screen_dim=SCREEN_DIM))]
fn render_pendulum(
    py: Python<'_>,
    theta: f64,
    last_u: Option<f64>,
    screen_dim: usize,
) -> PyResult<Bound<'_, PyArray3<u8>>> {
    let dim = check_screen_dim(screen_dim)?;
    let canvas = py.detach(|| frame(theta, last_u, dim));
    canvas_to_array(py, canvas)
}
