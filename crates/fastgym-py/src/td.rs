//! Native TD learning (`fastgym.td`) on any fastgym env core marked `tabular` in the
//! registry: each class holds its algorithm behind [`Learner`], built for the env (one
//! instance of the algorithm per env, so a step is the env's own code).

use crate::registry::on_tabular;
use crate::rng::{from_state, RngState};
use crate::tabular::{algorithm, algorithm_methods, table, Discrete, NativeAlgorithm, OnTabular};
use fastgym_core::rng::Generator;
use fastgym_core::tabular::td::{Curves, Method, Policy, Row, Settings, TdControl, TdError, TdPrediction};
use numpy::ndarray::Array1;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// Steps between two looks at Ctrl-C while a run holds no interpreter lock.
const STEPS_PER_SIGNAL_CHECK: u64 = 1 << 22;

/// A TD algorithm as Python reads it, whichever env it plays.
trait Learner: NativeAlgorithm {
    /// Plays at most `n` more episodes, stopping after the episode in which `max_steps`
    /// steps have been taken; returns the episodes played.
    fn run_for(&mut self, n: u64, max_steps: u64) -> u64;
    fn curves(&self) -> &Curves;
    fn steps(&self) -> u64;
    /// Control: `Q` flat; prediction: `V`.
    fn values(&self) -> &[f64];
    fn counts(&self) -> &[f64];
    /// The control method (None for prediction).
    fn method(&self) -> Option<Method>;
}

/// [`Learner`] for `$ty`, its values in the field `$values` and its method `$method`.
macro_rules! learner {
    ($ty:ident, $values:ident, $a:ident => $method:expr) => {
        algorithm!($ty<D: Discrete>);

        impl<D: Discrete> Learner for $ty<D> {
            fn run_for(&mut self, n: u64, max_steps: u64) -> u64 {
                $ty::run_for(self, n, max_steps)
            }
            fn curves(&self) -> &Curves {
                &self.curves
            }
            fn steps(&self) -> u64 {
                self.steps
            }
            fn values(&self) -> &[f64] {
                &self.$values
            }
            fn counts(&self) -> &[f64] {
                &self.counts
            }
            fn method(&self) -> Option<Method> {
                let $a = self;
                $method
            }
        }
    };
}

learner!(TdControl, q, a => Some(a.method));
learner!(TdPrediction, v, _a => None);

fn td_error(e: TdError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

fn settings(alpha: f64, gamma: f64, initial_value: f64, max_steps: Option<u64>) -> Settings {
    Settings { alpha, gamma, initial_value, max_steps }
}

fn curves<'py>(py: Python<'py>, c: &Curves) -> (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<i64>>) {
    let lengths: Array1<i64> = c.lengths.iter().map(|&l| l as i64).collect();
    (c.returns.clone().into_pyarray(py), lengths.into_pyarray(py))
}

/// Runs `n` episodes with `run_for`, the interpreter free meanwhile, looking at Ctrl-C
/// every [`STEPS_PER_SIGNAL_CHECK`] steps (an interrupted run can carry on later).
fn run_interruptibly(py: Python<'_>, n: u64, mut run_for: impl FnMut(u64, u64) -> u64 + Send) -> PyResult<()> {
    let mut ended = 0;
    while ended < n {
        ended += py.detach(|| run_for(n - ended, STEPS_PER_SIGNAL_CHECK));
        py.check_signals()?;
    }
    Ok(())
}

/// The methods both TD classes share: `run`, `curves`, the `steps` played, and
/// [`algorithm_methods`].
macro_rules! td_methods {
    ($ty:ty) => {
        #[pymethods]
        impl $ty {
            /// Plays `n` more episodes with the interpreter free for other threads.
            fn run(&mut self, py: Python<'_>, n: u64) -> PyResult<()> {
                let inner = &mut self.inner;
                run_interruptibly(py, n, |n, steps| inner.run_for(n, steps))
            }

            /// `(returns, lengths)` of the finished episodes: float64 sums of rewards, int64 steps.
            fn curves<'py>(&self, py: Python<'py>) -> (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<i64>>) {
                curves(py, self.inner.curves())
            }

            #[getter]
            fn steps(&self) -> u64 {
                self.inner.steps()
            }
        }

        algorithm_methods!($ty);
    };
}

/// SARSA, Q-learning or Expected SARSA (`method` "sarsa", "q_learning" or
/// "expected_sarsa") with a fixed-epsilon epsilon-greedy policy, on a fastgym env core.
#[pyclass(module = "fastgym._core", name = "TdControl")]
pub struct PyTdControl {
    inner: Box<dyn Learner>,
}

#[pymethods]
impl PyTdControl {
    #[new]
    #[pyo3(signature = (core, agent_rng, method, alpha, gamma, epsilon, initial_value=0.0, max_steps=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        core: &Bound<'_, PyAny>,
        agent_rng: RngState,
        method: &str,
        alpha: f64,
        gamma: f64,
        epsilon: f64,
        initial_value: f64,
        max_steps: Option<u64>,
    ) -> PyResult<Self> {
        let method = Method::from_name(method).ok_or_else(|| {
            let names: Vec<_> = Method::ALL.iter().map(|m| m.name()).collect();
            PyValueError::new_err(format!("unknown TD control method {method:?}: expected one of {names:?}"))
        })?;
        struct Make {
            method: Method,
            settings: Settings,
            epsilon: f64,
            agent: Generator,
        }
        impl OnTabular for Make {
            type Out = Box<dyn Learner>;
            fn on<D: Discrete>(self, env: D, env_rng: Generator) -> PyResult<Box<dyn Learner>> {
                let algo = TdControl::new(env, self.method, self.settings, self.epsilon, env_rng, self.agent);
                Ok(Box::new(algo.map_err(td_error)?))
            }
        }
        let settings = settings(alpha, gamma, initial_value, max_steps);
        let make = Make { method, settings, epsilon, agent: from_state(agent_rng) };
        Ok(PyTdControl { inner: on_tabular(py, core, make)? })
    }

    /// `Q[obs, action]`, float64.
    fn q<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        table(py, self.inner.values(), self.inner.n_actions())
    }

    /// How many updates each pair has had, float64 `(n_obs, n_actions)`.
    fn counts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        table(py, self.inner.counts(), self.inner.n_actions())
    }

    #[getter]
    fn method(&self) -> &'static str {
        self.inner.method().map_or("", |m| m.name())
    }
}

td_methods!(PyTdControl);

/// The policy of a prediction: `actions[obs]` an action, or -1 for the row `probs[obs]`
/// of probabilities; no actions and no probabilities for the uniformly random policy.
fn policy(
    actions: Option<Vec<i64>>,
    probs: Option<PyReadonlyArray2<'_, f64>>,
    n_obs: usize,
    n_actions: usize,
) -> PyResult<Policy> {
    let probs = match probs {
        None => None,
        Some(p) => {
            if p.shape() != [n_obs, n_actions] {
                return Err(PyValueError::new_err(format!(
                    "the policy's probabilities must have shape ({n_obs}, {n_actions}), got {:?}",
                    p.shape()
                )));
            }
            Some(p.as_array().to_owned())
        }
    };
    let actions = match (actions, &probs) {
        (None, None) => return Ok(Policy::Uniform),
        (Some(a), _) => a,
        (None, Some(_)) => vec![-1; n_obs],
    };
    if actions.len() != n_obs {
        return Err(PyValueError::new_err(format!(
            "the policy needs an action for each of the {n_obs} observations, got {}",
            actions.len()
        )));
    }
    let rows = actions
        .iter()
        .enumerate()
        .map(|(obs, &a)| match (a, &probs) {
            (-1, Some(p)) => Ok(Row::Probs(p.row(obs).to_vec())),
            (-1, None) => Err(PyValueError::new_err(format!("observation {obs} needs a row of probabilities"))),
            (a, _) if a >= 0 => Ok(Row::Action(a as usize)),
            (a, _) => Err(PyValueError::new_err(format!("{a} at observation {obs} is not an action"))),
        })
        .collect::<PyResult<Vec<_>>>()?;
    Ok(Policy::Rows(rows))
}

/// TD(0) prediction of the state values of a fixed policy on a fastgym env core.
#[pyclass(module = "fastgym._core", name = "TdPrediction")]
pub struct PyTdPrediction {
    inner: Box<dyn Learner>,
}

#[pymethods]
impl PyTdPrediction {
    #[new]
    #[pyo3(signature = (core, agent_rng, actions, probs, alpha, gamma, initial_value=0.0, max_steps=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        core: &Bound<'_, PyAny>,
        agent_rng: RngState,
        actions: Option<Vec<i64>>,
        probs: Option<PyReadonlyArray2<'_, f64>>,
        alpha: f64,
        gamma: f64,
        initial_value: f64,
        max_steps: Option<u64>,
    ) -> PyResult<Self> {
        struct Make<'py> {
            actions: Option<Vec<i64>>,
            probs: Option<PyReadonlyArray2<'py, f64>>,
            settings: Settings,
            agent: Generator,
        }
        impl OnTabular for Make<'_> {
            type Out = Box<dyn Learner>;
            fn on<D: Discrete>(self, env: D, env_rng: Generator) -> PyResult<Box<dyn Learner>> {
                let policy = policy(self.actions, self.probs, env.n_obs(), env.n_actions())?;
                let algo = TdPrediction::new(env, policy, self.settings, env_rng, self.agent);
                Ok(Box::new(algo.map_err(td_error)?))
            }
        }
        let settings = settings(alpha, gamma, initial_value, max_steps);
        let make = Make { actions, probs, settings, agent: from_state(agent_rng) };
        Ok(PyTdPrediction { inner: on_tabular(py, core, make)? })
    }

    /// `V[obs]`, float64.
    fn v<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.values())
    }

    /// How many updates each observation has had, float64.
    fn counts<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.counts())
    }
}

td_methods!(PyTdPrediction);

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyTdControl>()?;
    m.add_class::<PyTdPrediction>()?;
    Ok(())
}
