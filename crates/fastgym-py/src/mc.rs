//! Native Monte Carlo prediction and control on any fastgym env core marked `tabular` in
//! the registry (`starts` for the algorithms that start episodes at a chosen observation).
//! Each class holds its algorithm behind [`Played`], built for the env by the registry.

use crate::registry::{on_starts, on_tabular};
use crate::rng::{from_state, RngState};
use crate::tabular::{
    algorithm, algorithm_methods, run_in_pieces, table, Discrete, NativeAlgorithm, OnStarts, OnTabular, Startable,
};
use fastgym_core::rng::Generator;
use fastgym_core::tabular::mc::{
    Behavior, Common, ConstantAlphaControl, EpsilonGreedy, ExploringStarts, McError, McPrediction, OffPolicyMc,
    OffPolicyStateValue, OnPolicyControl, Policy, StepSize, Target, Weighting,
};
use numpy::{PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;

fn common(gamma: f64, max_steps: Option<usize>) -> PyResult<Common> {
    if !(0.0..=1.0).contains(&gamma) {
        return Err(PyValueError::new_err(format!("gamma must be in [0, 1], got {gamma}")));
    }
    Ok(Common { gamma, max_steps })
}

fn mc_error(e: McError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// The estimate of one state's value (`OffPolicyStateValue`): the recorded estimates, the
/// current one, and the cumulative weight and number of returns averaged in.
pub struct StateValue<'a> {
    trajectory: &'a [f64],
    value: f64,
    weight: f64,
    count: f64,
}

/// An MC algorithm as Python reads it, whichever env it plays.
pub trait Played: NativeAlgorithm {
    /// Plays `n` more episodes.
    fn run(&mut self, n: u64);
    /// `Q[obs * n_actions + action]`.
    fn q(&self) -> Vec<f64>;
    fn counts(&self) -> &[f64];
    /// `C(s, a)` of weighted importance sampling (off-policy MC).
    fn weights(&self) -> &[f64] {
        &[]
    }
    /// The current epsilon (constant-alpha control).
    fn epsilon(&self) -> f64 {
        0.0
    }
    /// The estimate of one state's value (`OffPolicyStateValue`).
    fn state_value(&self) -> Option<StateValue<'_>> {
        None
    }
}

/// [`Played`] for the algorithm `$ty`, its tables read (for an algorithm `$a`) by the
/// expressions given, and any further methods.
macro_rules! played {
    ($ty:ident<$d:ident: $bound:path>, $a:ident => $q:expr, $counts:expr $(, $($more:tt)*)?) => {
        algorithm!($ty<$d: $bound>);

        impl<$d: $bound> Played for $ty<$d> {
            fn run(&mut self, n: u64) {
                $ty::run(self, n)
            }
            fn q(&self) -> Vec<f64> {
                let $a = self;
                $q
            }
            fn counts(&self) -> &[f64] {
                let $a = self;
                $counts
            }
            $($($more)*)?
        }
    };
}

played!(ConstantAlphaControl<D: Discrete>, a => a.q.clone(), &a.counts, fn epsilon(&self) -> f64 { self.epsilon });
played!(McPrediction<D: Discrete>, a => McPrediction::q(a), &a.counts);
played!(ExploringStarts<D: Startable>, a => a.values.q.clone(), &a.values.counts);
played!(OnPolicyControl<D: Discrete>, a => a.values.q.clone(), &a.values.counts);
played!(OffPolicyMc<D: Discrete>, a => a.q.clone(), &a.counts, fn weights(&self) -> &[f64] { &self.weights });
played!(
    OffPolicyStateValue<D: Startable>,
    _a => Vec::new(),
    &[],
    fn state_value(&self) -> Option<StateValue<'_>> {
        Some(StateValue { trajectory: &self.trajectory, value: self.value, weight: self.weight, count: self.count })
    }
);

/// An algorithm behind [`Played`].
type Algorithm = Box<dyn Played>;

/// The methods every MC class has: `run` and [`algorithm_methods`] (`tables`: and `q` and
/// `counts`).
macro_rules! chapter_methods {
    ($ty:ty, tables) => {
        chapter_methods!($ty);

        #[pymethods]
        impl $ty {
            fn q<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
                table(py, &self.inner.q(), self.inner.n_actions())
            }

            fn counts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
                table(py, self.inner.counts(), self.inner.n_actions())
            }
        }
    };
    ($ty:ty) => {
        #[pymethods]
        impl $ty {
            /// Plays `n` more episodes, with the interpreter free for other threads; Ctrl-C
            /// stops it within a fraction of a second, the completed episodes kept.
            fn run(&mut self, py: Python<'_>, n: u64) -> PyResult<()> {
                let inner = &mut self.inner;
                run_in_pieces(py, n, |k| inner.run(k))
            }
        }

        algorithm_methods!($ty);
    };
}

/// Every-visit constant-alpha MC control with decaying epsilon, on a fastgym env core.
#[pyclass(module = "fastgym._core", name = "ConstantAlphaControl")]
pub struct PyControl {
    inner: Algorithm,
}

#[pymethods]
impl PyControl {
    #[new]
    #[pyo3(signature = (core, agent_rng, alpha, gamma, epsilon, epsilon_decay, epsilon_min, max_steps=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        core: &Bound<'_, PyAny>,
        agent_rng: RngState,
        alpha: f64,
        gamma: f64,
        epsilon: f64,
        epsilon_decay: f64,
        epsilon_min: f64,
        max_steps: Option<usize>,
    ) -> PyResult<Self> {
        struct Make {
            common: Common,
            alpha: f64,
            epsilon: (f64, f64, f64),
            agent: Generator,
        }
        impl OnTabular for Make {
            type Out = Algorithm;
            fn on<D: Discrete>(self, env: D, env_rng: Generator) -> PyResult<Algorithm> {
                let (e, decay, min) = self.epsilon;
                Ok(Box::new(ConstantAlphaControl::new(
                    env,
                    self.common,
                    self.alpha,
                    e,
                    decay,
                    min,
                    env_rng,
                    self.agent,
                )))
            }
        }
        let make = Make {
            common: common(gamma, max_steps)?,
            alpha,
            epsilon: (epsilon, epsilon_decay, epsilon_min),
            agent: from_state(agent_rng),
        };
        Ok(PyControl { inner: on_tabular(py, core, make)? })
    }

    #[getter]
    fn epsilon(&self) -> f64 {
        self.inner.epsilon()
    }
}

chapter_methods!(PyControl, tables);

/// First- or every-visit MC prediction of action values, on a fastgym env core.
#[pyclass(module = "fastgym._core", name = "McPrediction")]
pub struct PyPrediction {
    inner: Algorithm,
}

#[pymethods]
impl PyPrediction {
    /// `policy`: one action per observation index (int64 array of length n_obs), or None
    /// for the uniformly random policy.
    #[new]
    #[pyo3(signature = (core, agent_rng, policy, gamma, first_visit, max_steps=None))]
    fn new(
        py: Python<'_>,
        core: &Bound<'_, PyAny>,
        agent_rng: RngState,
        policy: Option<PyReadonlyArray1<'_, i64>>,
        gamma: f64,
        first_visit: bool,
        max_steps: Option<usize>,
    ) -> PyResult<Self> {
        struct Make<'a> {
            policy: Option<&'a [i64]>,
            common: Common,
            first_visit: bool,
            agent: Generator,
        }
        impl OnTabular for Make<'_> {
            type Out = Algorithm;
            fn on<D: Discrete>(self, env: D, env_rng: Generator) -> PyResult<Algorithm> {
                let (n_obs, n_actions) = (env.n_obs(), env.n_actions());
                let policy = match self.policy {
                    None => Policy::Uniform,
                    Some(arr) => {
                        if arr.len() != n_obs {
                            return Err(PyValueError::new_err(format!(
                                "a policy table needs {n_obs} entries, got {}",
                                arr.len()
                            )));
                        }
                        if let Some(bad) = arr.iter().find(|&&a| a < 0 || a as usize >= n_actions) {
                            return Err(PyValueError::new_err(format!("policy action {bad} is not in 0..{n_actions}")));
                        }
                        Policy::Table(arr.iter().map(|&a| a as usize).collect())
                    }
                };
                Ok(Box::new(McPrediction::new(env, policy, self.common, self.first_visit, env_rng, self.agent)))
            }
        }
        let policy = policy.as_ref().map(|p| p.as_slice()).transpose()?;
        let make = Make { policy, common: common(gamma, max_steps)?, first_visit, agent: from_state(agent_rng) };
        Ok(PyPrediction { inner: on_tabular(py, core, make)? })
    }
}

chapter_methods!(PyPrediction, tables);

// -- the book's chapter 5 --------------------------------------------------------------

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

/// The arguments of the chapter-5 algorithms with a step size (`ExploringStarts`,
/// `OnPolicyControl`) and their one more, `extra` (the starts, or epsilon).
struct StepSized<X> {
    common: Common,
    step: StepSize,
    first_visit: bool,
    initial_value: f64,
    extra: X,
    agent: Generator,
}

impl<X> StepSized<X> {
    fn new(
        gamma: f64,
        max_steps: Option<usize>,
        alpha: Option<f64>,
        first_visit: bool,
        initial_value: f64,
        extra: X,
        agent_rng: RngState,
    ) -> PyResult<Self> {
        let step = StepSize::new(alpha).map_err(mc_error)?;
        let common = Common { gamma, max_steps };
        Ok(StepSized { common, step, first_visit, initial_value, extra, agent: from_state(agent_rng) })
    }
}

/// `ExploringStarts` of the starts `extra`, built for the env.
impl OnStarts for StepSized<Vec<usize>> {
    type Out = Algorithm;
    fn on<D: Startable>(self, env: D, env_rng: Generator) -> PyResult<Algorithm> {
        let StepSized { common, step, first_visit, initial_value, extra: starts, agent } = self;
        let algo = ExploringStarts::new(env, common, step, first_visit, initial_value, starts, env_rng, agent);
        Ok(Box::new(algo.map_err(mc_error)?))
    }
}

/// `OnPolicyControl` of the epsilon `extra`, built for the env.
impl OnTabular for StepSized<f64> {
    type Out = Algorithm;
    fn on<D: Discrete>(self, env: D, env_rng: Generator) -> PyResult<Algorithm> {
        let StepSized { common, step, first_visit, initial_value, extra: epsilon, agent } = self;
        let algo = OnPolicyControl::new(env, common, step, first_visit, initial_value, epsilon, env_rng, agent);
        Ok(Box::new(algo.map_err(mc_error)?))
    }
}

/// Monte Carlo ES (the book's Figure 5.2) on a fastgym env core marked `starts`: episodes
/// start at `starts[agent_rng.integers(0, len(starts))]` (observation indices) with the
/// action `agent_rng.integers(0, n_actions)`, then act greedily in Q.
#[pyclass(module = "fastgym._core", name = "ExploringStarts")]
pub struct PyExploringStarts {
    inner: Algorithm,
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
        let make = StepSized::new(gamma, max_steps, alpha, first_visit, initial_value, starts, agent_rng)?;
        Ok(PyExploringStarts { inner: on_starts(py, core, make)? })
    }
}

chapter_methods!(PyExploringStarts, tables);

/// On-policy first-visit MC control with a fixed-epsilon epsilon-greedy policy (the book's
/// section 5.4) on a fastgym env core.
#[pyclass(module = "fastgym._core", name = "OnPolicyControl")]
pub struct PyOnPolicyControl {
    inner: Algorithm,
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
        let make = StepSized::new(gamma, max_steps, alpha, first_visit, initial_value, epsilon, agent_rng)?;
        Ok(PyOnPolicyControl { inner: on_tabular(py, core, make)? })
    }
}

chapter_methods!(PyOnPolicyControl, tables);

/// Off-policy MC prediction (`target` a `(n_obs, n_actions)` probability table) or control
/// (`target=None`: greedy in Q) by weighted or ordinary importance sampling (the book's
/// sections 5.6 and 5.7). The behaviour is uniform (`behavior=None`, no `behavior_epsilon`),
/// a probability table, or epsilon-greedy in Q (`behavior_epsilon`, control).
#[pyclass(module = "fastgym._core", name = "OffPolicyMc")]
pub struct PyOffPolicyMc {
    inner: Algorithm,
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
        struct Make<'py> {
            target: Option<PyReadonlyArray2<'py, f64>>,
            behavior: Option<PyReadonlyArray2<'py, f64>>,
            behavior_epsilon: Option<f64>,
            weighting: Weighting,
            common: Common,
            first_visit: bool,
            initial_value: f64,
            agent: Generator,
        }
        impl OnTabular for Make<'_> {
            type Out = Algorithm;
            fn on<D: Discrete>(self, env: D, env_rng: Generator) -> PyResult<Algorithm> {
                let (n_obs, n_actions) = (env.n_obs(), env.n_actions());
                let target = match &self.target {
                    Some(t) => Target::Probs(prob_table("target policy", t, n_obs, n_actions)?),
                    None => Target::Greedy,
                };
                let behavior = self::behavior(self.behavior, self.behavior_epsilon, n_obs, n_actions)?;
                let Make { weighting, common, first_visit, initial_value, agent, .. } = self;
                let algo = OffPolicyMc::new(
                    env,
                    common,
                    target,
                    behavior,
                    weighting,
                    first_visit,
                    initial_value,
                    env_rng,
                    agent,
                );
                Ok(Box::new(algo.map_err(mc_error)?))
            }
        }
        let make = Make {
            target,
            behavior,
            behavior_epsilon,
            weighting: weighting(weighted, alpha)?,
            common: Common { gamma, max_steps },
            first_visit,
            initial_value,
            agent: from_state(agent_rng),
        };
        Ok(PyOffPolicyMc { inner: on_tabular(py, core, make)? })
    }

    /// `C(s, a)`, the cumulative weights of weighted importance sampling.
    fn weights<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        table(py, self.inner.weights(), self.inner.n_actions())
    }
}

chapter_methods!(PyOffPolicyMc, tables);

/// The value of the state at observation index `start` under the `target` probability
/// table, estimated off-policy from episodes that all start there, recorded after every
/// episode or after each of `checkpoints` (increasing episode numbers, from 1).
#[pyclass(module = "fastgym._core", name = "OffPolicyStateValue")]
pub struct PyOffPolicyStateValue {
    inner: Algorithm,
}

impl PyOffPolicyStateValue {
    fn estimate(&self) -> PyResult<StateValue<'_>> {
        self.inner.state_value().ok_or_else(|| PyRuntimeError::new_err("not a state-value estimate (a bug in fastgym)"))
    }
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
        struct Make<'py> {
            start: usize,
            target: PyReadonlyArray2<'py, f64>,
            behavior: Option<PyReadonlyArray2<'py, f64>>,
            weighting: Weighting,
            common: Common,
            first_visit: bool,
            initial_value: f64,
            checkpoints: Option<Vec<u64>>,
            agent: Generator,
        }
        impl OnStarts for Make<'_> {
            type Out = Algorithm;
            fn on<D: Startable>(self, env: D, env_rng: Generator) -> PyResult<Algorithm> {
                let (n_obs, n_actions) = (env.n_obs(), env.n_actions());
                let target = prob_table("target policy", &self.target, n_obs, n_actions)?;
                let behavior = self::behavior(self.behavior, None, n_obs, n_actions)?;
                let Make { start, weighting, common, first_visit, initial_value, checkpoints, agent, .. } = self;
                let algo = OffPolicyStateValue::new(
                    env,
                    common,
                    start,
                    target,
                    behavior,
                    weighting,
                    first_visit,
                    initial_value,
                    checkpoints,
                    env_rng,
                    agent,
                );
                Ok(Box::new(algo.map_err(mc_error)?))
            }
        }
        let weighting = weighting(weighted, alpha)?;
        if let Some(at) = &checkpoints {
            if at.first() == Some(&0) || at.windows(2).any(|w| w[0] >= w[1]) {
                return Err(PyValueError::new_err("checkpoints must be increasing episode numbers from 1"));
            }
        }
        let make = Make {
            start,
            target,
            behavior,
            weighting,
            common: Common { gamma, max_steps },
            first_visit,
            initial_value,
            checkpoints,
            agent: from_state(agent_rng),
        };
        Ok(PyOffPolicyStateValue { inner: on_starts(py, core, make)? })
    }

    /// The estimates recorded so far, as a float64 array.
    fn trajectory<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(PyArray1::from_slice(py, self.estimate()?.trajectory))
    }

    /// The current estimate.
    #[getter]
    fn value(&self) -> PyResult<f64> {
        Ok(self.estimate()?.value)
    }

    /// `(cumulative weight, number of returns)` averaged in so far.
    #[getter]
    fn totals(&self) -> PyResult<(f64, f64)> {
        let e = self.estimate()?;
        Ok((e.weight, e.count))
    }
}

chapter_methods!(PyOffPolicyStateValue);

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyControl>()?;
    m.add_class::<PyPrediction>()?;
    m.add_class::<PyExploringStarts>()?;
    m.add_class::<PyOnPolicyControl>()?;
    m.add_class::<PyOffPolicyMc>()?;
    m.add_class::<PyOffPolicyStateValue>()?;
    Ok(())
}
