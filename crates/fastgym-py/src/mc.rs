//! Native Monte Carlo prediction and control on a fastgym env core.

use crate::blackjack::PyBlackjack;
use crate::infinite_variance::PyInfiniteVariance;
use crate::rng::{from_state, to_state, RngState};
use fastgym_core::envs::blackjack::{Blackjack, N_ACTIONS, N_OBS};
use fastgym_core::envs::infinite_variance::InfiniteVariance;
use fastgym_core::envs::DiscreteEnv;
use fastgym_core::rng::Generator;
use fastgym_core::tabular::mc::{
    Behavior, Common, ConstantAlphaControl, EpsilonGreedy, ExploringStarts, McError, McPrediction, OffPolicyMc,
    OffPolicyStateValue, OnPolicyControl, Policy, StepSize, Target, Weighting,
};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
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

// -- the book's chapter 5, on any env core with a native loop ---------------------------

/// The env cores the chapter's algorithms run on natively, with the generator each holds.
enum EnvCore {
    Blackjack(Blackjack),
    InfiniteVariance(InfiniteVariance),
}

/// One algorithm, built for one of the env cores (a generic algorithm needs one type per env).
enum OnEnv<B, I> {
    Blackjack(B),
    InfiniteVariance(I),
}

/// Runs `$body` with `$x` bound to the algorithm, whichever env it plays.
macro_rules! each {
    ($e:expr, $x:ident => $body:expr) => {
        match $e {
            OnEnv::Blackjack($x) => $body,
            OnEnv::InfiniteVariance($x) => $body,
        }
    };
}

/// Builds an algorithm on the env of `core` with `$make(env)`.
macro_rules! build {
    ($env:expr, $g:ident => $make:expr) => {
        match $env {
            EnvCore::Blackjack($g) => OnEnv::Blackjack($make.map_err(mc_error)?),
            EnvCore::InfiniteVariance($g) => OnEnv::InfiniteVariance($make.map_err(mc_error)?),
        }
    };
}

fn mc_error(e: McError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// The game and the current generator of a `BlackjackCore` or `InfiniteVarianceCore`.
fn env_core(py: Python<'_>, core: &Bound<'_, PyAny>) -> PyResult<(EnvCore, Generator)> {
    let unseeded = || PyRuntimeError::new_err("the env has not been seeded");
    if let Ok(c) = core.cast::<PyBlackjack>() {
        let mut c = c.try_borrow_mut()?;
        let rng = c.rng_state_now(py)?.ok_or_else(unseeded)?;
        return Ok((EnvCore::Blackjack(c.game), from_state(rng)));
    }
    if let Ok(c) = core.cast::<PyInfiniteVariance>() {
        let mut c = c.try_borrow_mut()?;
        let rng = c.rng_state_now(py)?.ok_or_else(unseeded)?;
        return Ok((EnvCore::InfiniteVariance(c.game), from_state(rng)));
    }
    Err(PyTypeError::new_err(format!(
        "expected a BlackjackCore or InfiniteVarianceCore, got {}",
        core.get_type().name().map(|n| n.to_string()).unwrap_or_default()
    )))
}

fn env_shape(env: &EnvCore) -> (usize, usize) {
    match env {
        EnvCore::Blackjack(g) => (g.n_obs(), g.n_actions()),
        EnvCore::InfiniteVariance(g) => (g.n_obs(), g.n_actions()),
    }
}

/// A `(n_obs, n_actions)` float64 array of probabilities as the core's flat table.
fn prob_table(what: &str, table: &PyReadonlyArray2<'_, f64>, n_obs: usize, n_actions: usize) -> PyResult<Vec<f64>> {
    let shape = table.shape();
    if shape != [n_obs, n_actions] {
        return Err(PyValueError::new_err(format!(
            "the {what} table must have shape ({n_obs}, {n_actions}), got {shape:?}"
        )));
    }
    Ok(table.as_array().iter().copied().collect())
}

fn behavior(
    b: Option<PyReadonlyArray2<'_, f64>>,
    epsilon: Option<f64>,
    n_obs: usize,
    n_actions: usize,
) -> PyResult<Behavior> {
    match (b, epsilon) {
        (Some(_), Some(_)) => Err(PyValueError::new_err("give a behaviour table or an epsilon, not both")),
        (Some(t), None) => Ok(Behavior::Probs(prob_table("behaviour policy", &t, n_obs, n_actions)?)),
        (None, Some(e)) => Ok(Behavior::EpsilonGreedy(EpsilonGreedy::new(e, n_actions))),
        (None, None) => Ok(Behavior::Uniform),
    }
}

fn weighting(weighted: bool, alpha: Option<f64>) -> PyResult<Weighting> {
    if weighted {
        if alpha.is_some() {
            return Err(PyValueError::new_err(
                "weighted importance sampling steps by W / C; alpha is for ordinary sampling",
            ));
        }
        Ok(Weighting::Weighted)
    } else {
        Ok(Weighting::Ordinary(StepSize::new(alpha).map_err(mc_error)?))
    }
}

/// The methods the chapter's algorithm classes share: `run`, `q`, `counts` (read, for an
/// algorithm `$a`, from the given expressions), `episodes` and the two generators' states.
macro_rules! chapter_methods {
    ($ty:ty, $a:ident => $q:expr, $counts:expr) => {
        #[pymethods]
        impl $ty {
            /// Plays `n` more episodes, with the interpreter free for other threads.
            fn run(&mut self, py: Python<'_>, n: u64) {
                let inner = &mut self.inner;
                py.detach(|| each!(inner, a => a.run(n)));
            }

            fn q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
                each!(&self.inner, $a => table(py, $q, $a.env.n_actions()))
            }

            fn counts<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
                each!(&self.inner, $a => table(py, $counts, $a.env.n_actions()))
            }

            #[getter]
            fn episodes(&self) -> u64 {
                each!(&self.inner, a => a.episodes)
            }

            fn env_rng_state(&self) -> RngState {
                each!(&self.inner, a => to_state(&a.env_rng))
            }

            fn agent_rng_state(&self) -> RngState {
                each!(&self.inner, a => to_state(&a.agent_rng))
            }
        }
    };
}

/// Monte Carlo ES (the book's Figure 5.2) on a fastgym env core: episodes start at
/// `starts[agent_rng.integers(0, len(starts))]` (observation indices) with the action
/// `agent_rng.integers(0, n_actions)`, then act greedily in Q.
#[pyclass(module = "fastgym._core", name = "ExploringStarts")]
pub struct PyExploringStarts {
    inner: OnEnv<ExploringStarts<Blackjack>, ExploringStarts<InfiniteVariance>>,
}

#[pymethods]
impl PyExploringStarts {
    #[new]
    #[pyo3(signature = (core, agent_rng, starts, gamma, first_visit, alpha=None, initial_value=0.0, max_steps=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        core: &Bound<'_, PyAny>,
        agent_rng: RngState,
        starts: Vec<usize>,
        gamma: f64,
        first_visit: bool,
        alpha: Option<f64>,
        initial_value: f64,
        max_steps: Option<usize>,
    ) -> PyResult<Self> {
        let (env, env_rng) = env_core(py, core)?;
        let step = StepSize::new(alpha).map_err(mc_error)?;
        let common = Common { gamma, max_steps };
        let agent = from_state(agent_rng);
        let inner =
            build!(env, g => ExploringStarts::new(g, common, step, first_visit, initial_value, starts, env_rng, agent));
        Ok(PyExploringStarts { inner })
    }
}

chapter_methods!(PyExploringStarts, a => &a.values.q, &a.values.counts);

/// On-policy first-visit MC control with a fixed-epsilon epsilon-greedy policy (the book's
/// section 5.4) on a fastgym env core.
#[pyclass(module = "fastgym._core", name = "OnPolicyControl")]
pub struct PyOnPolicyControl {
    inner: OnEnv<OnPolicyControl<Blackjack>, OnPolicyControl<InfiniteVariance>>,
}

#[pymethods]
impl PyOnPolicyControl {
    #[new]
    #[pyo3(signature = (core, agent_rng, epsilon, gamma, first_visit, alpha=None, initial_value=0.0, max_steps=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        core: &Bound<'_, PyAny>,
        agent_rng: RngState,
        epsilon: f64,
        gamma: f64,
        first_visit: bool,
        alpha: Option<f64>,
        initial_value: f64,
        max_steps: Option<usize>,
    ) -> PyResult<Self> {
        let (env, env_rng) = env_core(py, core)?;
        let step = StepSize::new(alpha).map_err(mc_error)?;
        let common = Common { gamma, max_steps };
        let agent = from_state(agent_rng);
        let inner = build!(env, g => OnPolicyControl::new(g, common, step, first_visit, initial_value, epsilon, env_rng, agent));
        Ok(PyOnPolicyControl { inner })
    }
}

chapter_methods!(PyOnPolicyControl, a => &a.values.q, &a.values.counts);

/// Off-policy MC prediction (`target` a `(n_obs, n_actions)` probability table) or control
/// (`target=None`: greedy in Q) by weighted or ordinary importance sampling (the book's
/// sections 5.6 and 5.7). The behaviour is uniform (`behavior=None`, no `behavior_epsilon`),
/// a probability table, or epsilon-greedy in Q (`behavior_epsilon`, control).
#[pyclass(module = "fastgym._core", name = "OffPolicyMc")]
pub struct PyOffPolicyMc {
    inner: OnEnv<OffPolicyMc<Blackjack>, OffPolicyMc<InfiniteVariance>>,
}

#[pymethods]
impl PyOffPolicyMc {
    #[new]
    #[pyo3(signature = (core, agent_rng, target, behavior, behavior_epsilon, weighted, gamma, first_visit, alpha=None, initial_value=0.0, max_steps=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        core: &Bound<'_, PyAny>,
        agent_rng: RngState,
        target: Option<PyReadonlyArray2<'_, f64>>,
        behavior: Option<PyReadonlyArray2<'_, f64>>,
        behavior_epsilon: Option<f64>,
        weighted: bool,
        gamma: f64,
        first_visit: bool,
        alpha: Option<f64>,
        initial_value: f64,
        max_steps: Option<usize>,
    ) -> PyResult<Self> {
        let (env, env_rng) = env_core(py, core)?;
        let (n_obs, n_actions) = env_shape(&env);
        let target = match target {
            Some(t) => Target::Probs(prob_table("target policy", &t, n_obs, n_actions)?),
            None => Target::Greedy,
        };
        let behavior = self::behavior(behavior, behavior_epsilon, n_obs, n_actions)?;
        let weighting = weighting(weighted, alpha)?;
        let common = Common { gamma, max_steps };
        let agent = from_state(agent_rng);
        let inner = build!(env, g => OffPolicyMc::new(g, common, target, behavior, weighting, first_visit, initial_value, env_rng, agent));
        Ok(PyOffPolicyMc { inner })
    }

    /// `C(s, a)`, the cumulative weights of weighted importance sampling.
    fn weights<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        each!(&self.inner, a => table(py, &a.weights, a.env.n_actions()))
    }
}

chapter_methods!(PyOffPolicyMc, a => &a.q, &a.counts);

/// The value of the state at observation index `start` under the `target` probability
/// table, estimated off-policy from episodes that all start there, recorded after every
/// episode or after each of `checkpoints` (increasing episode numbers, from 1).
#[pyclass(module = "fastgym._core", name = "OffPolicyStateValue")]
pub struct PyOffPolicyStateValue {
    inner: OnEnv<OffPolicyStateValue<Blackjack>, OffPolicyStateValue<InfiniteVariance>>,
}

#[pymethods]
impl PyOffPolicyStateValue {
    #[new]
    #[pyo3(signature = (core, agent_rng, start, target, behavior, weighted, gamma, first_visit, alpha=None, initial_value=0.0, checkpoints=None, max_steps=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        core: &Bound<'_, PyAny>,
        agent_rng: RngState,
        start: usize,
        target: PyReadonlyArray2<'_, f64>,
        behavior: Option<PyReadonlyArray2<'_, f64>>,
        weighted: bool,
        gamma: f64,
        first_visit: bool,
        alpha: Option<f64>,
        initial_value: f64,
        checkpoints: Option<Vec<u64>>,
        max_steps: Option<usize>,
    ) -> PyResult<Self> {
        let (env, env_rng) = env_core(py, core)?;
        let (n_obs, n_actions) = env_shape(&env);
        let target = prob_table("target policy", &target, n_obs, n_actions)?;
        let behavior = self::behavior(behavior, None, n_obs, n_actions)?;
        let weighting = weighting(weighted, alpha)?;
        if let Some(at) = &checkpoints {
            if at.first() == Some(&0) || at.windows(2).any(|w| w[0] >= w[1]) {
                return Err(PyValueError::new_err("checkpoints must be increasing episode numbers from 1"));
            }
        }
        let common = Common { gamma, max_steps };
        let agent = from_state(agent_rng);
        let inner = build!(env, g => OffPolicyStateValue::new(
            g, common, start, target, behavior, weighting, first_visit, initial_value, checkpoints, env_rng, agent
        ));
        Ok(PyOffPolicyStateValue { inner })
    }

    fn run(&mut self, py: Python<'_>, n: u64) {
        let inner = &mut self.inner;
        py.detach(|| each!(inner, a => a.run(n)));
    }

    /// The estimates recorded so far, as a float64 array.
    fn trajectory<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        each!(&self.inner, a => a.trajectory.clone().into_pyarray(py))
    }

    /// The current estimate.
    #[getter]
    fn value(&self) -> f64 {
        each!(&self.inner, a => a.value)
    }

    /// `(cumulative weight, number of returns)` averaged in so far.
    #[getter]
    fn totals(&self) -> (f64, f64) {
        each!(&self.inner, a => (a.weight, a.count))
    }

    #[getter]
    fn episodes(&self) -> u64 {
        each!(&self.inner, a => a.episodes)
    }

    fn env_rng_state(&self) -> RngState {
        each!(&self.inner, a => to_state(&a.env_rng))
    }

    fn agent_rng_state(&self) -> RngState {
        each!(&self.inner, a => to_state(&a.agent_rng))
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyControl>()?;
    m.add_class::<PyPrediction>()?;
    m.add_class::<PyExploringStarts>()?;
    m.add_class::<PyOnPolicyControl>()?;
    m.add_class::<PyOffPolicyMc>()?;
    m.add_class::<PyOffPolicyStateValue>()?;
    Ok(())
}
