//! `MountainCarCore`, for `fastgym.envs.classic_control.mountain_car.MountainCarEnv`, and
//! `render_mountain_car`, the picture it draws (MountainCarContinuous-v0's too).

use crate::action::discrete_unsigned;
use crate::env::frame_array;
use crate::errors::to_py as core_error;
use crate::errors::ResetNeeded;
use crate::rng::{from_state, to_state, RngState};
use crate::slot::RngSlot;
use fastgym_core::envs::mountain_car::{self as mc, MountainCar, N_ACTIONS};
use fastgym_core::render::mountain_car::mountain_car_frame;
use numpy::{PyArray1, PyArray3};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyMountainCar>()?;
    m.add_function(wrap_pyfunction!(render_mountain_car, m)?)?;
    Ok(())
}

/// MountainCar-v0's ``rgb_array`` picture of the car at ``position`` with the flag at
/// ``goal_position`` (0.5 for MountainCar-v0, 0.45 for MountainCarContinuous-v0). Returns a
/// ``numpy.uint8`` array of shape ``(400, 600, 3)``.
#[pyfunction]
#[pyo3(signature = (position, goal_position=mc::GOAL_POSITION))]
fn render_mountain_car<'py>(py: Python<'py>, position: f64, goal_position: f64) -> PyResult<Bound<'py, PyArray3<u8>>> {
    let canvas = py.detach(|| mountain_car_frame(position, goal_position));
    frame_array(py, canvas)
}

fn no_episode() -> PyErr {
    ResetNeeded::new_err("cannot call step() before reset()")
}

// ---------------------------------------------------------------------------------------
// MountainCar-v0

#[pyclass(module = "fastgym._core", name = "MountainCarCore")]
pub struct PyMountainCar {
    pub env: MountainCar,
    state: Option<mc::State>,
    /// Whether the state came from a step (Gymnasium then holds a tuple, not an array).
    from_step: bool,
    pub slot: RngSlot,
}

/// The pickled form: goal velocity, state and where it came from, generator state, and
/// the physics (`PARAM_NAMES`, in order; last, so that the others keep their places).
type SavedCar = (f64, Option<(f64, f64)>, bool, Option<RngState>, [f64; 6]);

/// MountainCar's physics, by Gymnasium's attribute names.
const PARAM_NAMES: [&str; 6] = ["min_position", "max_position", "max_speed", "goal_position", "force", "gravity"];

fn param_mut<'a>(env: &'a mut MountainCar, name: &str) -> PyResult<&'a mut f64> {
    Ok(match name {
        "min_position" => &mut env.min_position,
        "max_position" => &mut env.max_position,
        "max_speed" => &mut env.max_speed,
        "goal_position" => &mut env.goal_position,
        "force" => &mut env.force,
        "gravity" => &mut env.gravity,
        _ => {
            return Err(pyo3::exceptions::PyAttributeError::new_err(format!(
                "MountainCar has no parameter {name:?}; it has {PARAM_NAMES:?}"
            )))
        }
    })
}

/// `float(action - 1)` for a NumPy unsigned integer action, computed by NumPy itself: a
/// zero wraps round (with NumPy's overflow warning), as it does in Gymnasium's step.
fn unsigned_push(action: &Bound<'_, PyAny>) -> PyResult<f64> {
    action.call_method1("__sub__", (1,))?.call_method0("__float__")?.extract()
}

#[pymethods]
impl PyMountainCar {
    #[new]
    #[pyo3(signature = (goal_velocity=0.0))]
    fn new(goal_velocity: f64) -> Self {
        PyMountainCar { env: MountainCar::new(goal_velocity), state: None, from_step: false, slot: RngSlot::default() }
    }

    fn __getnewargs__(&self) -> (f64,) {
        (self.env.goal_velocity,)
    }

    fn __getstate__(&mut self, py: Python<'_>) -> PyResult<SavedCar> {
        let state = self.state.map(|s| (s.position, s.velocity));
        let mut env = self.env;
        let mut params = [0.0; 6];
        for (v, name) in params.iter_mut().zip(PARAM_NAMES) {
            *v = *param_mut(&mut env, name)?;
        }
        Ok((self.env.goal_velocity, state, self.from_step, self.slot.current(py)?.as_ref().map(to_state), params))
    }

    fn __setstate__(&mut self, saved: SavedCar) -> PyResult<()> {
        let (goal_velocity, state, from_step, rng, params) = saved;
        let mut env = MountainCar::new(goal_velocity);
        for (v, name) in params.iter().zip(PARAM_NAMES) {
            *param_mut(&mut env, name)? = *v;
        }
        self.env = env;
        self.state = state.map(|(position, velocity)| mc::State { position, velocity });
        self.from_step = from_step;
        self.slot = RngSlot { rng: rng.map(from_state), linked: None };
        Ok(())
    }

    /// The parameter called `name` (one of Gymnasium's attribute names, e.g. "force").
    fn param(&mut self, name: &str) -> PyResult<f64> {
        Ok(*param_mut(&mut self.env, name)?)
    }

    /// Sets a parameter, used from the next step on.
    fn set_param(&mut self, name: &str, value: f64) -> PyResult<()> {
        *param_mut(&mut self.env, name)? = value;
        Ok(())
    }

    #[getter]
    fn goal_velocity(&self) -> f64 {
        self.env.goal_velocity
    }

    #[setter]
    fn set_goal_velocity(&mut self, value: f64) {
        self.env.goal_velocity = value;
    }

    /// Starts an episode at a position uniform in `[low, high)`, at rest, and returns the
    /// observation. Seeds from OS entropy if never seeded.
    #[pyo3(signature = (low=mc::RESET_LOW, high=mc::RESET_HIGH))]
    fn reset<'py>(&mut self, py: Python<'py>, low: f64, high: f64) -> PyResult<Bound<'py, PyArray1<f32>>> {
        if self.slot.rng.is_none() {
            self.slot.seed_from_entropy()?;
        }
        let s = self.slot.draw(py, |rng| self.env.reset(rng, low, high))?.map_err(core_error)?;
        self.state = Some(s);
        self.from_step = false;
        Ok(PyArray1::from_slice(py, &s.obs()))
    }

    /// `(obs, reward, terminated, truncated, info)` after `action` (0 left, 1 none, 2 right).
    pub(crate) fn step<'py>(&mut self, py: Python<'py>, action: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyTuple>> {
        let (a, unsigned) = discrete_unsigned(action, N_ACTIONS, true)?;
        let s = self.state.ok_or_else(no_episode)?;
        let t = match unsigned {
            Some(_) => self.env.step_push(&s, unsigned_push(action)?),
            None => self.env.step(&s, a),
        };
        self.state = Some(t.state);
        self.from_step = true;
        (PyArray1::from_slice(py, &t.state.obs()), t.reward, t.terminated, false, PyDict::new(py)).into_pyobject(py)
    }

    fn obs<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f32>>> {
        self.state.map(|s| PyArray1::from_slice(py, &s.obs()))
    }

    /// `(position, velocity, from_step)`, or None before the first reset.
    fn state_parts(&self) -> Option<(f64, f64, bool)> {
        self.state.map(|s| (s.position, s.velocity, self.from_step))
    }

    /// Sets `(position, velocity)`, stored in float64.
    fn set_state(&mut self, position: f64, velocity: f64) {
        self.state = Some(mc::State { position, velocity });
        self.from_step = false;
    }

    /// The `rgb_array` frame of the current state (None before the first reset).
    fn render<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyArray3<u8>>>> {
        let Some(s) = self.state else { return Ok(None) };
        let goal = self.env.goal_position;
        let canvas = py.detach(|| mountain_car_frame(s.position, goal));
        frame_array(py, canvas).map(Some)
    }
}

crate::rng_slot_methods!(PyMountainCar);
