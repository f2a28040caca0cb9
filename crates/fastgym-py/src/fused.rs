//! One call for `env.step` through the wrappers `make` puts on a fastgym env.
//!
//! `gymnasium.make` wraps an env in `PassiveEnvChecker`, `OrderEnforcing` and `TimeLimit`,
//! each a Python method call per step. `FusedStep` does what those three do, reading and
//! writing the wrappers' own attributes (`checked_step`, `_has_reset`, `_elapsed_steps`), so
//! the wrappers stay the real ones and anything reading them sees the usual values; only
//! the Python frames are gone. The first step, and any step the fast path does not cover
//! (before a reset), goes through the wrappers' own Python code.

use pyo3::intern;
use pyo3::prelude::*;
use pyo3::types::PyTuple;

#[pyclass(module = "fastgym._core", name = "FusedStep")]
pub struct FusedStep {
    /// The outermost wrapper and its class's own `step`, for the slow path.
    outer: Py<PyAny>,
    outer_step: Py<PyAny>,
    /// The env's step (the core's method).
    env_step: Py<PyAny>,
    checker: Option<Py<PyAny>>,
    order: Option<Py<PyAny>>,
    limit: Option<Py<PyAny>>,
}

#[pymethods]
impl FusedStep {
    #[new]
    #[pyo3(signature = (outer, outer_step, env_step, checker=None, order=None, limit=None))]
    fn new(
        outer: Py<PyAny>,
        outer_step: Py<PyAny>,
        env_step: Py<PyAny>,
        checker: Option<Py<PyAny>>,
        order: Option<Py<PyAny>>,
        limit: Option<Py<PyAny>>,
    ) -> Self {
        FusedStep { outer, outer_step, env_step, checker, order, limit }
    }

    fn __call__<'py>(&self, py: Python<'py>, action: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let slow = || self.outer_step.bind(py).call1((self.outer.bind(py), action));
        if let Some(checker) = &self.checker {
            if !checker.bind(py).getattr(intern!(py, "checked_step"))?.is_truthy()? {
                return slow();
            }
        }
        if let Some(order) = &self.order {
            if !order.bind(py).getattr(intern!(py, "_has_reset"))?.is_truthy()? {
                return slow();
            }
        }
        let result = self.env_step.bind(py).call1((action,))?;
        let Some(limit) = &self.limit else {
            return Ok(result);
        };
        // TimeLimit: `self._elapsed_steps += 1; if self._elapsed_steps >= self._max_episode_steps`.
        let limit = limit.bind(py);
        let elapsed = limit.getattr(intern!(py, "_elapsed_steps"))?.add(1)?;
        limit.setattr(intern!(py, "_elapsed_steps"), &elapsed)?;
        if !elapsed.ge(limit.getattr(intern!(py, "_max_episode_steps"))?)? {
            return Ok(result);
        }
        let t = result.cast_into::<PyTuple>()?;
        if t.len() != 5 {
            return Ok(t.into_any());
        }
        Ok(PyTuple::new(py, [t.get_item(0)?, t.get_item(1)?, t.get_item(2)?, true.into_pyobject(py)?.to_owned().into_any(), t.get_item(4)?])?.into_any())
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<FusedStep>()
}
