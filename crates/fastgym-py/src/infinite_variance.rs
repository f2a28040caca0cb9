//! `InfiniteVarianceCore`: the one-state MDP of Sutton & Barto's Example 5.5, for
//! `fastgym.envs.toy_text.infinite_variance.InfiniteVarianceEnv`.

use crate::action;
use crate::errors::ResetNeeded;
use crate::rng::{from_state, to_state, RngState};
use crate::slot::RngSlot;
use fastgym_core::envs::infinite_variance::{InfiniteVariance, N_ACTIONS, N_OBS, S};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

#[pyclass(module = "fastgym._core", name = "InfiniteVarianceCore")]
pub struct PyInfiniteVariance {
    pub game: InfiniteVariance,
    state: Option<usize>,
    done: bool,
    pub slot: RngSlot,
}

/// The pickled form: state, episode flag, generator state.
type Saved = (Option<usize>, bool, Option<RngState>);

impl PyInfiniteVariance {
    pub fn rng_state_now(&mut self, py: Python<'_>) -> PyResult<Option<RngState>> {
        Ok(self.slot.current(py)?.as_ref().map(to_state))
    }
}

#[pymethods]
impl PyInfiniteVariance {
    #[new]
    fn new() -> Self {
        PyInfiniteVariance { game: InfiniteVariance, state: None, done: false, slot: RngSlot::default() }
    }

    fn __getstate__(&mut self, py: Python<'_>) -> PyResult<Saved> {
        Ok((self.state, self.done, self.rng_state_now(py)?))
    }

    fn __setstate__(&mut self, saved: Saved) -> PyResult<()> {
        let (state, done, rng) = saved;
        if state.is_some_and(|s| s >= N_OBS) {
            return Err(PyValueError::new_err("corrupt InfiniteVariance state"));
        }
        self.state = state;
        self.done = done;
        self.slot = RngSlot { rng: rng.map(from_state), linked: None };
        Ok(())
    }

    /// Starts an episode in `s` (observation 0). Draws nothing, but seeds from OS entropy
    /// if never seeded, so `np_random` exists as after any Gymnasium reset.
    fn reset(&mut self) -> PyResult<usize> {
        if self.slot.rng.is_none() {
            self.slot.seed_from_entropy()?;
        }
        let s = self.game.reset();
        self.state = Some(s);
        self.done = false;
        Ok(s)
    }

    /// `(obs, reward, terminated, truncated, info)` after `action` (0 left, 1 right).
    pub(crate) fn step<'py>(&mut self, py: Python<'py>, action: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyTuple>> {
        let a = action::discrete(action, N_ACTIONS)?;
        let Some(s) = self.state else {
            return Err(ResetNeeded::new_err("cannot call step() before reset()"));
        };
        if self.done {
            return Err(ResetNeeded::new_err("the episode has ended (terminated is True); call reset() before step()"));
        }
        let t = self.slot.draw(py, |rng| self.game.step(s, a, rng))?;
        self.state = Some(t.state);
        self.done = t.terminated;
        (t.state, t.reward, t.terminated, false, PyDict::new(py)).into_pyobject(py)
    }

    /// The current observation, or None before the first reset.
    fn obs(&self) -> Option<usize> {
        self.state
    }

    #[getter]
    fn done(&self) -> bool {
        self.done
    }

    /// `[(prob, next_state, reward, terminated), ...]` for `action` in `state`.
    fn transitions(&self, state: usize, action: usize) -> PyResult<Vec<(f64, usize, f64, bool)>> {
        if state >= N_OBS || action >= N_ACTIONS {
            return Err(PyValueError::new_err(format!(
                "no transition from state {state} by action {action}: states are 0..{N_OBS}, actions 0..{N_ACTIONS}"
            )));
        }
        Ok(self.game.transitions(state, action))
    }

    /// The nonterminal state's observation.
    #[classattr]
    fn start_state() -> usize {
        S
    }
}

crate::rng_slot_methods!(PyInfiniteVariance);

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyInfiniteVariance>()
}
