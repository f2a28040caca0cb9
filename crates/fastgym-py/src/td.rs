//! Native TD learning (`fastgym.td`) on any fastgym env core with small-integer
//! observations: one env enum implementing `DiscreteEnv` by match, so each algorithm of
//! `fastgym_core::tabular::td` is instantiated once.

use crate::blackjack::PyBlackjack;
use crate::infinite_variance::PyInfiniteVariance;
use crate::registry::{CliffWalkingCore, FrozenLakeCore, TaxiCore};
use crate::rng::{from_state, to_state, RngState};
use crate::slot::RngSlot;
use fastgym_core::envs::blackjack::{self, Blackjack};
use fastgym_core::envs::cliff_walking::CliffWalkingEnv;
use fastgym_core::envs::frozen_lake::{FrozenLakeEnv, GridState};
use fastgym_core::envs::infinite_variance::InfiniteVariance;
use fastgym_core::envs::taxi::{self, TaxiEnv};
use fastgym_core::envs::{DiscreteEnv, Outcome, Task};
use fastgym_core::rng::Generator;
use fastgym_core::tabular::td::{Curves, Method, Policy, Row, Settings, TdControl, TdError, TdPrediction};
use numpy::ndarray::{Array1, Array2};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;

/// Steps between two looks at Ctrl-C while a run holds no interpreter lock.
const STEPS_PER_SIGNAL_CHECK: u64 = 1 << 22;

/// The env cores TD runs on natively.
#[derive(Clone)]
enum AnyEnv {
    FrozenLake(Task<FrozenLakeEnv>),
    CliffWalking(Task<CliffWalkingEnv>),
    Taxi(Task<TaxiEnv>),
    Blackjack(Blackjack),
    InfiniteVariance(InfiniteVariance),
}

/// The state of whichever env an [`AnyEnv`] is.
#[derive(Clone, Copy, Debug)]
enum AnyState {
    /// FrozenLake's and CliffWalking's tile.
    Cell(GridState),
    Taxi(taxi::State),
    Blackjack(blackjack::State),
    InfiniteVariance(usize),
}

impl DiscreteEnv for AnyEnv {
    type State = AnyState;

    fn n_obs(&self) -> usize {
        match self {
            AnyEnv::FrozenLake(e) => e.n_obs(),
            AnyEnv::CliffWalking(e) => e.n_obs(),
            AnyEnv::Taxi(e) => e.n_obs(),
            AnyEnv::Blackjack(e) => e.n_obs(),
            AnyEnv::InfiniteVariance(e) => e.n_obs(),
        }
    }

    fn n_actions(&self) -> usize {
        match self {
            AnyEnv::FrozenLake(e) => e.n_actions(),
            AnyEnv::CliffWalking(e) => e.n_actions(),
            AnyEnv::Taxi(e) => e.n_actions(),
            AnyEnv::Blackjack(e) => e.n_actions(),
            AnyEnv::InfiniteVariance(e) => e.n_actions(),
        }
    }

    #[inline(always)]
    fn reset(&self, rng: &mut Generator) -> AnyState {
        match self {
            AnyEnv::FrozenLake(e) => AnyState::Cell(DiscreteEnv::reset(e, rng)),
            AnyEnv::CliffWalking(e) => AnyState::Cell(DiscreteEnv::reset(e, rng)),
            AnyEnv::Taxi(e) => AnyState::Taxi(DiscreteEnv::reset(e, rng)),
            AnyEnv::Blackjack(e) => AnyState::Blackjack(DiscreteEnv::reset(e, rng)),
            AnyEnv::InfiniteVariance(e) => AnyState::InfiniteVariance(DiscreteEnv::reset(e, rng)),
        }
    }

    #[inline(always)]
    fn step_in_place(&self, state: &mut AnyState, action: usize, rng: &mut Generator) -> Outcome {
        match (self, state) {
            (AnyEnv::FrozenLake(e), AnyState::Cell(s)) => e.step_in_place(s, action, rng),
            (AnyEnv::CliffWalking(e), AnyState::Cell(s)) => e.step_in_place(s, action, rng),
            (AnyEnv::Taxi(e), AnyState::Taxi(s)) => e.step_in_place(s, action, rng),
            (AnyEnv::Blackjack(e), AnyState::Blackjack(s)) => e.step_in_place(s, action, rng),
            (AnyEnv::InfiniteVariance(e), AnyState::InfiniteVariance(s)) => e.step_in_place(s, action, rng),
            // Every state comes from its own env's reset, so this cannot happen; ending the
            // episode keeps a broken invariant from becoming a panic.
            _ => {
                debug_assert!(false, "a state of one env stepped in another");
                Outcome { reward: 0.0, terminated: true, truncated: false }
            }
        }
    }

    #[inline(always)]
    fn obs_index(&self, state: &AnyState) -> usize {
        match (self, state) {
            (AnyEnv::FrozenLake(e), AnyState::Cell(s)) => e.obs_index(s),
            (AnyEnv::CliffWalking(e), AnyState::Cell(s)) => e.obs_index(s),
            (AnyEnv::Taxi(e), AnyState::Taxi(s)) => e.obs_index(s),
            (AnyEnv::Blackjack(e), AnyState::Blackjack(s)) => e.obs_index(s),
            (AnyEnv::InfiniteVariance(e), AnyState::InfiniteVariance(s)) => e.obs_index(s),
            _ => {
                debug_assert!(false, "a state of one env read by another");
                0
            }
        }
    }
}

/// The current generator of a core, which must have been seeded.
fn seeded(py: Python<'_>, slot: &mut RngSlot) -> PyResult<Generator> {
    slot.current(py)?.ok_or_else(|| PyRuntimeError::new_err("the env has not been seeded"))
}

/// The env and the current generator of a fastgym env core.
fn env_core(py: Python<'_>, core: &Bound<'_, PyAny>) -> PyResult<(AnyEnv, Generator)> {
    if let Ok(c) = core.cast::<FrozenLakeCore>() {
        let c = &mut c.try_borrow_mut()?.0;
        return Ok((AnyEnv::FrozenLake(Task::new(c.params.clone())), seeded(py, &mut c.slot)?));
    }
    if let Ok(c) = core.cast::<CliffWalkingCore>() {
        let c = &mut c.try_borrow_mut()?.0;
        return Ok((AnyEnv::CliffWalking(Task::new(c.params.clone())), seeded(py, &mut c.slot)?));
    }
    if let Ok(c) = core.cast::<TaxiCore>() {
        let c = &mut c.try_borrow_mut()?.0;
        return Ok((AnyEnv::Taxi(Task::new(c.params.clone())), seeded(py, &mut c.slot)?));
    }
    if let Ok(c) = core.cast::<PyBlackjack>() {
        let mut c = c.try_borrow_mut()?;
        return Ok((AnyEnv::Blackjack(c.game), seeded(py, &mut c.slot)?));
    }
    if let Ok(c) = core.cast::<PyInfiniteVariance>() {
        let mut c = c.try_borrow_mut()?;
        return Ok((AnyEnv::InfiniteVariance(c.game), seeded(py, &mut c.slot)?));
    }
    Err(PyTypeError::new_err(format!(
        "native TD runs on the cores of fastgym's FrozenLake, CliffWalking, Taxi, Blackjack and \
         InfiniteVariance, got {}",
        core.get_type().name().map(|n| n.to_string()).unwrap_or_default()
    )))
}

fn td_error(e: TdError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

fn settings(alpha: f64, gamma: f64, initial_value: f64, max_steps: Option<u64>) -> Settings {
    Settings { alpha, gamma, initial_value, max_steps }
}

fn table<'py>(py: Python<'py>, v: &[f64], n_actions: usize) -> PyResult<Bound<'py, PyArray2<f64>>> {
    Array2::from_shape_vec((v.len() / n_actions, n_actions), v.to_vec())
        .map(|a| a.into_pyarray(py))
        .map_err(|e| PyRuntimeError::new_err(format!("a table of {} values is not rows of {n_actions}: {e}", v.len())))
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

/// The methods both TD classes share: `run`, `curves`, the `episodes` and `steps` played,
/// and the two generators' states.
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
                curves(py, &self.inner.curves)
            }

            #[getter]
            fn episodes(&self) -> u64 {
                self.inner.episodes
            }

            #[getter]
            fn steps(&self) -> u64 {
                self.inner.steps
            }

            fn env_rng_state(&self) -> RngState {
                to_state(&self.inner.env_rng)
            }

            fn agent_rng_state(&self) -> RngState {
                to_state(&self.inner.agent_rng)
            }
        }
    };
}

/// SARSA, Q-learning or Expected SARSA (`method` "sarsa", "q_learning" or
/// "expected_sarsa") with a fixed-epsilon epsilon-greedy policy, on a fastgym env core.
#[pyclass(module = "fastgym._core", name = "TdControl")]
pub struct PyTdControl {
    inner: TdControl<AnyEnv>,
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
        let (env, env_rng) = env_core(py, core)?;
        let s = settings(alpha, gamma, initial_value, max_steps);
        let inner = TdControl::new(env, method, s, epsilon, env_rng, from_state(agent_rng)).map_err(td_error)?;
        Ok(PyTdControl { inner })
    }

    /// `Q[obs, action]`, float64.
    fn q<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        table(py, &self.inner.q, self.inner.env.n_actions())
    }

    /// How many updates each pair has had, float64 `(n_obs, n_actions)`.
    fn counts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        table(py, &self.inner.counts, self.inner.env.n_actions())
    }

    #[getter]
    fn method(&self) -> &'static str {
        self.inner.method.name()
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
    inner: TdPrediction<AnyEnv>,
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
        let (env, env_rng) = env_core(py, core)?;
        let policy = policy(actions, probs, env.n_obs(), env.n_actions())?;
        let s = settings(alpha, gamma, initial_value, max_steps);
        let inner = TdPrediction::new(env, policy, s, env_rng, from_state(agent_rng)).map_err(td_error)?;
        Ok(PyTdPrediction { inner })
    }

    /// `V[obs]`, float64.
    fn v<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.inner.v.clone().into_pyarray(py)
    }

    /// How many updates each observation has had, float64.
    fn counts<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.inner.counts.clone().into_pyarray(py)
    }
}

td_methods!(PyTdPrediction);

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyTdControl>()?;
    m.add_class::<PyTdPrediction>()?;
    Ok(())
}
