//! Native Monte Carlo prediction and control on a fastgym env core.

use crate::blackjack::PyBlackjack;
use crate::rng::{from_state, to_state, RngState};
use fastgym_core::envs::blackjack::{Blackjack, N_ACTIONS, N_OBS};
use fastgym_core::tabular::mc::{Common, ConstantAlphaControl, McPrediction, Policy};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2, PyReadonlyArray1};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;

fn env_rng(py: Python<'_>, core: &mut PyBlackjack) -> PyResult<RngState> {
    core.rng_state_now(py)?.ok_or_else(|| PyRuntimeError::new_err("the env has not been seeded"))
}

fn table<'py>(py: Python<'py>, v: &[f64], n_actions: usize) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_vec((v.len() / n_actions, n_actions), v.to_vec())
        .expect("a table's length is a multiple of its row length")
        .into_pyarray(py)
}

fn common(gamma: f64, max_steps: Option<usize>) -> PyResult<Common> {
    if !(0.0..=1.0).contains(&gamma) {
        return Err(PyValueError::new_err(format!("gamma must be in [0, 1], got {gamma}")));
    }
    Ok(Common { gamma, max_steps })
}

/// Every-visit constant-alpha MC control with decaying epsilon, on Blackjack.
#[pyclass(module = "fastgym._core", name = "BlackjackConstantAlphaControl")]
pub struct PyControl {
    inner: ConstantAlphaControl<Blackjack>,
}

#[pymethods]
impl PyControl {
    #[new]
    #[pyo3(signature = (core, agent_rng, alpha, gamma, epsilon, epsilon_decay, epsilon_min, max_steps=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        mut core: PyRefMut<'_, PyBlackjack>,
        agent_rng: RngState,
        alpha: f64,
        gamma: f64,
        epsilon: f64,
        epsilon_decay: f64,
        epsilon_min: f64,
        max_steps: Option<usize>,
    ) -> PyResult<Self> {
        let env_rng = env_rng(py, &mut core)?;
        Ok(PyControl {
            inner: ConstantAlphaControl::new(
                core.game,
                common(gamma, max_steps)?,
                alpha,
                epsilon,
                epsilon_decay,
                epsilon_min,
                from_state(env_rng),
                from_state(agent_rng),
            ),
        })
    }

    /// Plays `n` more episodes, with the interpreter free for other threads.
    fn run(&mut self, py: Python<'_>, n: u64) {
        let inner = &mut self.inner;
        py.detach(|| inner.run(n));
    }

    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        table(py, &self.inner.q, N_ACTIONS)
    }

    fn counts<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        table(py, &self.inner.counts, N_ACTIONS)
    }

    #[getter]
    fn epsilon(&self) -> f64 {
        self.inner.epsilon
    }

    #[getter]
    fn episodes(&self) -> u64 {
        self.inner.episodes
    }

    fn env_rng_state(&self) -> RngState {
        to_state(&self.inner.env_rng)
    }

    fn agent_rng_state(&self) -> RngState {
        to_state(&self.inner.agent_rng)
    }
}

/// First- or every-visit MC prediction of action values, on Blackjack.
#[pyclass(module = "fastgym._core", name = "BlackjackMcPrediction")]
pub struct PyPrediction {
    inner: McPrediction<Blackjack>,
}

#[pymethods]
impl PyPrediction {
    /// `policy`: one action per observation index (int64 array of length N_OBS), or None
    /// for the uniformly random policy.
    #[new]
    #[pyo3(signature = (core, agent_rng, policy, gamma, first_visit, max_steps=None))]
    fn new(
        py: Python<'_>,
        mut core: PyRefMut<'_, PyBlackjack>,
        agent_rng: RngState,
        policy: Option<PyReadonlyArray1<'_, i64>>,
        gamma: f64,
        first_visit: bool,
        max_steps: Option<usize>,
    ) -> PyResult<Self> {
        let env_rng = env_rng(py, &mut core)?;
        let policy = match policy {
            None => Policy::Uniform,
            Some(arr) => {
                let arr = arr.as_slice()?;
                if arr.len() != N_OBS {
                    return Err(PyValueError::new_err(format!(
                        "a policy table needs {N_OBS} entries, got {}",
                        arr.len()
                    )));
                }
                if let Some(bad) = arr.iter().find(|&&a| a < 0 || a as usize >= N_ACTIONS) {
                    return Err(PyValueError::new_err(format!("policy action {bad} is not in 0..{N_ACTIONS}")));
                }
                Policy::Table(arr.iter().map(|&a| a as usize).collect())
            }
        };
        Ok(PyPrediction {
            inner: McPrediction::new(
                core.game,
                policy,
                common(gamma, max_steps)?,
                first_visit,
                from_state(env_rng),
                from_state(agent_rng),
            ),
        })
    }

    fn run(&mut self, py: Python<'_>, n: u64) {
        let inner = &mut self.inner;
        py.detach(|| inner.run(n));
    }

    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        table(py, &self.inner.q(), N_ACTIONS)
    }

    fn counts<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        table(py, &self.inner.counts, N_ACTIONS)
    }

    #[getter]
    fn episodes(&self) -> u64 {
        self.inner.episodes
    }

    fn env_rng_state(&self) -> RngState {
        to_state(&self.inner.env_rng)
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyControl>()?;
    m.add_class::<PyPrediction>()?;
    Ok(())
}
