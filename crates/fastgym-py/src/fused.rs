//! One call for `env.step` through the wrappers `make` puts on a fastgym env.
//!
//! `gymnasium.make` wraps an env in `PassiveEnvChecker`, `OrderEnforcing` and `TimeLimit`,
//! each a Python method call per step, and each step of theirs reads and writes Python
//! attributes. `FusedStep` does what those three do in one call into the extension: it
//! holds their state itself (`checked_step`, `_has_reset`, `_elapsed_steps`,
//! `_max_episode_steps`, which the wrappers of `fastgym.wrappers` read and write through
//! properties, so anything reading them sees the usual values) and calls the env core's
//! step directly in Rust. The first step (which runs Gymnasium's env checker) and any step
//! the fast path does not cover (before a reset, or an exotic time-limit value) go through
//! the wrappers' own Python code, and so does every step once the env's `step` has been
//! replaced by assignment (`unfuse`), so that the replacement runs as it would in Gymnasium.

use crate::{
    acrobot::PyAcrobot, blackjack::PyBlackjack, cartpole::PyCartPole, cliff_walking::PyCliffWalking,
    frozen_lake::PyFrozenLake, infinite_variance::PyInfiniteVariance, mountain_car::PyContinuousMountainCar,
    mountain_car::PyMountainCar, pendulum::PyPendulum, taxi::PyTaxi,
};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyInt, PyTuple};
use pyo3::{PyTraverseError, PyVisit};

/// A core's step called from Rust: `(core, action) -> (obs, reward, terminated, truncated, info)`.
type StepFn = for<'py> fn(&Bound<'py, PyAny>, &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyTuple>>;

/// The step of the env core class `T`, for a core object known to be a `T`.
macro_rules! core_steps {
    ($($ty:ty),* $(,)?) => {
        /// The direct step of `core`'s class, or None for an object that is no env core.
        fn step_fn_of(core: &Bound<'_, PyAny>) -> Option<StepFn> {
            $(
                if core.is_exact_instance_of::<$ty>() {
                    return Some(|core, action| {
                        let core = core.cast::<$ty>()?;
                        let mut core = core.try_borrow_mut()?;
                        core.step(action.py(), action)
                    });
                }
            )*
            None
        }
    };
}

core_steps!(
    PyCartPole,
    PyMountainCar,
    PyContinuousMountainCar,
    PyAcrobot,
    PyPendulum,
    PyBlackjack,
    PyFrozenLake,
    PyCliffWalking,
    PyTaxi,
    PyInfiniteVariance,
);

/// A `TimeLimit` counter as Gymnasium stores it: normally an int (or None before the first
/// reset), but any Python object a user assigns is kept as it is.
enum Counter {
    Int(i64),
    Other(Py<PyAny>),
}

impl Counter {
    fn from_py(value: &Bound<'_, PyAny>) -> Counter {
        if value.is_exact_instance_of::<PyInt>() {
            if let Ok(v) = value.extract::<i64>() {
                return Counter::Int(v);
            }
        }
        Counter::Other(value.clone().unbind())
    }

    fn to_py<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        match self {
            Counter::Int(v) => Ok(v.into_pyobject(py)?.into_any()),
            Counter::Other(o) => Ok(o.bind(py).clone()),
        }
    }
}

#[pyclass(module = "fastgym._core", name = "FusedStep", weakref)]
pub struct FusedStep {
    /// The outermost wrapper and its class's own `step`, for the slow path.
    outer: Py<PyAny>,
    outer_step: Py<PyAny>,
    /// The env core and its step.
    core: Py<PyAny>,
    core_step: StepFn,
    /// Whether the chain has a `TimeLimit`.
    has_limit: bool,
    /// `PassiveEnvChecker.checked_step`, `OrderEnforcing._has_reset` (true when the chain
    /// lacks that wrapper).
    checked_step: bool,
    has_reset: bool,
    /// `TimeLimit._elapsed_steps` and `_max_episode_steps`.
    elapsed: Counter,
    max_steps: Counter,
    /// Set once the env's `step` was assigned: every step takes the slow path.
    unfused: bool,
}

#[pymethods]
impl FusedStep {
    /// Fuses the step of the chain whose outermost wrapper is `outer` (stepping with its
    /// class's `outer_step` on the slow path) over the env core `core`, with the wrappers'
    /// state now: `checked_step` and `has_reset` true for a chain without the checker or
    /// the order enforcing, and `limit` whether it has a time limit.
    #[new]
    #[pyo3(signature = (outer, outer_step, core, limit, checked_step, has_reset, elapsed_steps, max_episode_steps))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        outer: Py<PyAny>,
        outer_step: Py<PyAny>,
        core: &Bound<'_, PyAny>,
        limit: bool,
        checked_step: &Bound<'_, PyAny>,
        has_reset: &Bound<'_, PyAny>,
        elapsed_steps: &Bound<'_, PyAny>,
        max_episode_steps: &Bound<'_, PyAny>,
    ) -> PyResult<Self> {
        let Some(core_step) = step_fn_of(core) else {
            return Err(PyTypeError::new_err(format!(
                "FusedStep needs a fastgym env core, got {}",
                core.get_type().name()?
            )));
        };
        Ok(FusedStep {
            outer,
            outer_step,
            core: core.clone().unbind(),
            core_step,
            has_limit: limit,
            checked_step: checked_step.is_truthy()?,
            has_reset: has_reset.is_truthy()?,
            elapsed: Counter::from_py(elapsed_steps),
            max_steps: Counter::from_py(max_episode_steps),
            unfused: false,
        })
    }

    /// From now on every step goes through the wrappers' and the env's Python `step`
    /// (called when the env's `step` is replaced by assignment).
    fn unfuse(&mut self) {
        self.unfused = true;
    }

    /// Whether `unfuse` was called.
    #[getter]
    fn get_unfused(&self) -> bool {
        self.unfused
    }

    /// `env.step(action)` through the whole chain.
    fn step<'py>(slf: &Bound<'py, Self>, action: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let py = slf.py();
        let (core, core_step) = {
            let this = slf.borrow();
            let ready = !this.unfused
                && this.checked_step
                && this.has_reset
                && (!this.has_limit || matches!((&this.elapsed, &this.max_steps), (Counter::Int(_), Counter::Int(_))));
            if !ready {
                let (outer, outer_step) = (this.outer.clone_ref(py), this.outer_step.clone_ref(py));
                drop(this);
                return outer_step.bind(py).call1((outer, action));
            }
            (this.core.clone_ref(py), this.core_step)
        };
        let result = core_step(core.bind(py), action)?;
        let mut this = slf.borrow_mut();
        if !this.has_limit {
            return Ok(result.into_any());
        }
        // TimeLimit: `self._elapsed_steps += 1; if self._elapsed_steps >= self._max_episode_steps`.
        let FusedStep { elapsed, max_steps, .. } = &mut *this;
        let (Counter::Int(elapsed), Counter::Int(max)) = (elapsed, &*max_steps) else {
            return Ok(result.into_any());
        };
        *elapsed += 1;
        if *elapsed < *max || result.len() != 5 {
            return Ok(result.into_any());
        }
        drop(this);
        let t = result;
        Ok(PyTuple::new(
            py,
            [
                t.get_item(0)?,
                t.get_item(1)?,
                t.get_item(2)?,
                PyBool::new(py, true).to_owned().into_any(),
                t.get_item(4)?,
            ],
        )?
        .into_any())
    }

    /// The references this object holds, for Python's cycle collector (the outermost
    /// wrapper holds this object in turn).
    fn __traverse__(&self, visit: PyVisit<'_>) -> Result<(), PyTraverseError> {
        visit.call(&self.outer)?;
        visit.call(&self.outer_step)?;
        visit.call(&self.core)?;
        for counter in [&self.elapsed, &self.max_steps] {
            if let Counter::Other(o) = counter {
                visit.call(o)?;
            }
        }
        Ok(())
    }

    /// `PassiveEnvChecker.checked_step`.
    #[getter]
    fn get_checked_step(&self) -> bool {
        self.checked_step
    }

    #[setter]
    fn set_checked_step(&mut self, value: &Bound<'_, PyAny>) -> PyResult<()> {
        self.checked_step = value.is_truthy()?;
        Ok(())
    }

    /// `OrderEnforcing._has_reset`.
    #[getter]
    fn get_has_reset(&self) -> bool {
        self.has_reset
    }

    #[setter]
    fn set_has_reset(&mut self, value: &Bound<'_, PyAny>) -> PyResult<()> {
        self.has_reset = value.is_truthy()?;
        Ok(())
    }

    /// `TimeLimit._elapsed_steps`.
    #[getter]
    fn get_elapsed_steps<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.elapsed.to_py(py)
    }

    #[setter]
    fn set_elapsed_steps(&mut self, value: &Bound<'_, PyAny>) {
        self.elapsed = Counter::from_py(value);
    }

    /// `TimeLimit._max_episode_steps`.
    #[getter]
    fn get_max_episode_steps<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.max_steps.to_py(py)
    }

    #[setter]
    fn set_max_episode_steps(&mut self, value: &Bound<'_, PyAny>) {
        self.max_steps = Counter::from_py(value);
    }
}

/// The floor of a step with Gymnasium's return value: takes an action and returns
/// `(a fresh float32 array of 4 zeros, 1.0, False, False, {})` without stepping anything.
#[pyfunction]
fn step_floor<'py>(py: Python<'py>, action: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyTuple>> {
    let _ = action;
    (numpy::PyArray1::from_slice(py, &[0.0f32; 4]), 1.0, false, false, pyo3::types::PyDict::new(py)).into_pyobject(py)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(step_floor, m)?)?;
    m.add_class::<FusedStep>()
}
