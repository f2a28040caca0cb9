//! Exact dynamic programming: for Blackjack, `blackjack_optimal` and `blackjack_evaluate`;
//! for any finite MDP given as Gymnasium's `P`, `TabularModel` and `tabular_*`.
//!
//! Blackjack's tables cross as float64 arrays shaped `(32, 11, 2, 2)`, indexed
//! `[player_sum, dealer_card, usable_ace, action]`, which is the core's flat layout
//! `obs_index * 2 + action`. A tabular solution crosses as `v` (S,), `q` (S, A) and
//! `policy` (S,) arrays.

use fastgym_core::envs::blackjack::{Rules, N_ACTIONS, N_OBS, OBS_ACE, OBS_DEALER, OBS_SUMS};
use fastgym_core::tabular::blackjack_dp::{self, Solution as BlackjackSolution};
use fastgym_core::tabular::dp::{self, Entry, ModelError, Settings, Solution, SolveError, TabularModel};
use numpy::ndarray::{Array2, Array3, Array4};
use numpy::{
    dtype, IntoPyArray, PyArray1, PyArray2, PyArray3, PyArray4, PyArrayDescrMethods, PyArrayMethods, PyReadonlyArray2,
    PyUntypedArray, PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyString;

use crate::tabular::Watch;

/// The shape of a policy or action-value table.
const TABLE_SHAPE: [usize; 4] = [OBS_SUMS, OBS_DEALER, OBS_ACE, N_ACTIONS];

/// `(q, start_value, hand_q, natural_q, visits, natural_visits)`; see `blackjack_optimal`.
type Output<'py> = (
    Bound<'py, PyArray4<f64>>,
    f64,
    Bound<'py, PyArray4<f64>>,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray3<f64>>,
    Bound<'py, PyArray1<f64>>,
);

fn shaping_error(what: &str, e: impl std::fmt::Display) -> PyErr {
    PyRuntimeError::new_err(format!("internal error shaping {what}: {e}"))
}

fn output<'py>(py: Python<'py>, sol: BlackjackSolution) -> PyResult<Output<'py>> {
    let q = Array4::from_shape_vec(TABLE_SHAPE, sol.observed_q).map_err(|e| shaping_error("q", e))?;
    let hand_q = Array4::from_shape_vec(TABLE_SHAPE, sol.q).map_err(|e| shaping_error("hand_q", e))?;
    let natural_q = Array2::from_shape_vec((OBS_DEALER, N_ACTIONS), sol.natural_q.iter().flatten().copied().collect())
        .map_err(|e| shaping_error("natural_q", e))?;
    let visits =
        Array3::from_shape_vec((OBS_SUMS, OBS_DEALER, OBS_ACE), sol.visits).map_err(|e| shaping_error("visits", e))?;
    Ok((
        q.into_pyarray(py),
        sol.start_value,
        hand_q.into_pyarray(py),
        natural_q.into_pyarray(py),
        visits.into_pyarray(py),
        sol.natural_visits.to_vec().into_pyarray(py),
    ))
}

/// Copies a `(32, 11, 2, 2)` float64 array into the core's flat layout, or says what is wrong with it.
fn policy_table(py: Python<'_>, policy: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
    let Ok(untyped) = policy.cast::<PyUntypedArray>() else {
        let type_name = policy.get_type().name().map(|n| n.to_string()).unwrap_or_else(|_| "?".into());
        return Err(PyTypeError::new_err(format!(
            "policy must be a numpy.ndarray of float64 with shape (32, 11, 2, 2), got {type_name}"
        )));
    };
    let dt = untyped.dtype();
    if !dt.is_equiv_to(&dtype::<f64>(py)) {
        return Err(PyValueError::new_err(format!("policy must have dtype float64, got {}", dt.str()?)));
    }
    if untyped.shape() != TABLE_SHAPE {
        return Err(PyValueError::new_err(format!(
            "policy must have shape (32, 11, 2, 2) [player_sum, dealer_card, usable_ace, action], got {:?}",
            untyped.shape()
        )));
    }
    let array = policy.cast::<PyArray4<f64>>().map_err(|e| PyValueError::new_err(format!("policy: {e}")))?;
    let flat: Vec<f64> = array.to_owned_array().iter().copied().collect();
    debug_assert_eq!(flat.len(), N_OBS * N_ACTIONS);
    Ok(flat)
}

/// The optimal action values of Blackjack-v1 under Gymnasium's `natural`/`sab` rules
/// (`sab` overrides `natural`), solved exactly by a backward pass.
///
/// Returns `(q, start_value, hand_q, natural_q, visits, natural_visits)`:
/// - `q`, float64 `(32, 11, 2, 2)` indexed `[player_sum, dealer_card, usable_ace, action]`
///   (action 0 sticks, 1 hits), zero outside the decision observations (hard 4-21, soft
///   12-21, dealer 1-10): the action values every-visit Monte Carlo estimates under the
///   policy, which at `(21, d, 1)` weight a natural and a soft 21 reached by hitting by
///   their visits;
/// - `start_value`, the expected return of a whole game from the deal under the greedy
///   policy (ties to stick), a natural scored as one;
/// - `hand_q`, like `q`, the values of a non-natural hand (`q` and `hand_q` differ only at
///   `(21, d, 1)`);
/// - `natural_q`, `(11, 2)`, a natural's action values by dealer card (row 0 zero);
/// - `visits`, `(32, 11, 2)`, the expected visits per game to each observation under the
///   policy, naturals included; `natural_visits`, `(11,)`, the naturals among them by dealer card.
#[pyfunction]
fn blackjack_optimal(py: Python<'_>, natural: bool, sab: bool) -> PyResult<Output<'_>> {
    output(py, blackjack_dp::optimal(Rules { natural, sab }))
}

/// The exact action values of a policy of Blackjack-v1 under Gymnasium's `natural`/`sab` rules.
///
/// `policy` is a float64 array shaped `(32, 11, 2, 2)`: `policy[s, d, u, a]` is the
/// probability of action `a` at observation `(s, d, u)`. Only the decision observations
/// (hard 4-21, soft 12-21, dealer 1-10) are read; each of their rows must be finite numbers
/// in [0, 1] summing to 1 within 1e-9. The row at `(21, d, 1)` applies to a natural too.
///
/// Returns what `blackjack_optimal` does, for this policy. Raises `TypeError` if `policy` is
/// not an array and `ValueError` naming the problem if its dtype, shape or values are wrong.
#[pyfunction]
fn blackjack_evaluate<'py>(
    py: Python<'py>,
    natural: bool,
    sab: bool,
    policy: &Bound<'py, PyAny>,
) -> PyResult<Output<'py>> {
    let table = policy_table(py, policy)?;
    let sol =
        blackjack_dp::try_evaluate(Rules { natural, sab }, &table).map_err(|e| PyValueError::new_err(e.to_string()))?;
    output(py, sol)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(blackjack_optimal, m)?)?;
    m.add_function(wrap_pyfunction!(blackjack_evaluate, m)?)?;
    m.add_class::<PyTabularModel>()?;
    m.add_function(wrap_pyfunction!(tabular_value_iteration, m)?)?;
    m.add_function(wrap_pyfunction!(tabular_policy_iteration, m)?)?;
    m.add_function(wrap_pyfunction!(tabular_policy_evaluation, m)?)?;
    m.add_function(wrap_pyfunction!(tabular_never_ending_states, m)?)?;
    Ok(())
}

// ------------------------------------------------------------------ any finite MDP

/// A finite MDP read from Gymnasium's tabular model `P`, checked once and kept in Rust.
#[pyclass(module = "fastgym._core", name = "TabularModel", frozen)]
pub struct PyTabularModel {
    pub model: TabularModel,
}

fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type().name().map(|n| n.to_string()).unwrap_or_else(|_| "?".into())
}

/// `P[key]`, or a TypeError/ValueError saying how `P` should be laid out.
fn item<'py>(container: &Bound<'py, PyAny>, key: usize, what: &str, n: usize) -> PyResult<Bound<'py, PyAny>> {
    container.get_item(key).map_err(|_| {
        PyValueError::new_err(format!(
            "{what} has no entry {key}: it must be a dict or list indexed by 0 to {}",
            n.saturating_sub(1)
        ))
    })
}

fn length(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<usize> {
    obj.len().map_err(|_| {
        PyTypeError::new_err(format!(
            "{what} must be a dict or list (Gymnasium's P[s][a] = [(prob, next_state, reward, terminated), ...]), got {}",
            type_name(obj)
        ))
    })
}

/// One `(prob, next_state, reward, terminated)` entry.
fn entry(t: &Bound<'_, PyAny>, where_: &str) -> PyResult<Entry> {
    let bad_shape = || {
        PyTypeError::new_err(format!(
            "{where_} must be a (prob, next_state, reward, terminated) tuple, got {}",
            t.repr().map(|r| r.to_string()).unwrap_or_else(|_| "?".into())
        ))
    };
    if t.is_instance_of::<PyString>() || t.len().ok() != Some(4) {
        return Err(bad_shape());
    }
    let field = |k: usize| t.get_item(k).map_err(|_| bad_shape());
    let number = |k: usize, name: &str| -> PyResult<f64> {
        let x = field(k)?;
        if x.is_instance_of::<PyString>() {
            return Err(PyTypeError::new_err(format!("{where_}: {name} must be a number, got {}", x.repr()?)));
        }
        x.extract::<f64>()
            .map_err(|_| PyTypeError::new_err(format!("{where_}: {name} must be a number, got {}", type_name(&x))))
    };
    let prob = number(0, "the probability")?;
    let next_obj = field(1)?;
    let next: i64 = next_obj.extract().map_err(|_| {
        PyTypeError::new_err(format!(
            "{where_}: next_state must be an int, got {}",
            next_obj.repr().map(|r| r.to_string()).unwrap_or_default()
        ))
    })?;
    let reward = number(2, "the reward")?;
    let terminated = field(3)?.is_truthy()?;
    // A negative index is out of range too: report it as the core reports a large one.
    let next = if next < 0 { usize::MAX } else { next as usize };
    Ok(Entry { prob, next, reward, terminated })
}

fn model_error(e: ModelError, p_next: &dyn Fn(usize, usize, usize) -> i64) -> PyErr {
    match e {
        ModelError::NextState { state, action, index, n_states, .. } => PyValueError::new_err(format!(
            "P[{state}][{action}][{index}]: next state {} is not a state (expected 0 to {})",
            p_next(state, action, index),
            n_states - 1
        )),
        e => PyValueError::new_err(e.to_string()),
    }
}

#[pymethods]
impl PyTabularModel {
    /// Reads and checks `P`, Gymnasium's `P[s][a] = [(prob, next_state, reward, terminated), ...]`
    /// (dicts or lists indexed `0..S` and `0..A`, every state with the same actions).
    /// Raises `TypeError` when `P` is not laid out so, `ValueError` naming the entry when a
    /// probability is negative or not finite, a list's probabilities do not sum to 1, a next
    /// state is not a state or a reward is not finite.
    #[new]
    #[pyo3(signature = (p))]
    fn new(p: &Bound<'_, PyAny>) -> PyResult<Self> {
        let n_states = length(p, "P")?;
        if n_states == 0 {
            return Err(PyValueError::new_err("P has no states"));
        }
        let first = item(p, 0, "P", n_states)?;
        let n_actions = length(&first, "P[0]")?;
        let mut offsets = Vec::with_capacity(n_states * n_actions + 1);
        let mut entries = Vec::new();
        let mut raw_next: Vec<i64> = Vec::new();
        offsets.push(0);
        for s in 0..n_states {
            if s % 4096 == 4095 {
                // Reading a very large P takes a while: Ctrl-C stops it too.
                p.py().check_signals()?;
            }
            let row = item(p, s, "P", n_states)?;
            let na = length(&row, &format!("P[{s}]"))?;
            if na != n_actions {
                return Err(PyValueError::new_err(format!(
                    "P[{s}] has {na} actions but P[0] has {n_actions}: every state needs the same actions"
                )));
            }
            for a in 0..n_actions {
                let list = item(&row, a, &format!("P[{s}]"), n_actions)?;
                let what = format!("P[{s}][{a}]");
                length(&list, &what)?;
                for (i, t) in list.try_iter()?.enumerate() {
                    let t = t?;
                    let e = entry(&t, &format!("{what}[{i}]"))?;
                    raw_next.push(t.get_item(1)?.extract()?);
                    entries.push(e);
                }
                offsets.push(entries.len());
            }
        }
        let lookup = |s: usize, a: usize, i: usize| raw_next[offsets[s * n_actions + a] + i];
        let model =
            TabularModel::new(n_states, n_actions, offsets.clone(), entries).map_err(|e| model_error(e, &lookup))?;
        Ok(PyTabularModel { model })
    }

    #[getter]
    fn n_states(&self) -> usize {
        self.model.n_states()
    }

    #[getter]
    fn n_actions(&self) -> usize {
        self.model.n_actions()
    }

    fn __repr__(&self) -> String {
        format!("TabularModel(n_states={}, n_actions={})", self.model.n_states(), self.model.n_actions())
    }
}

/// `(v, q, policy, iterations, sweeps, converged, delta)`.
type TabularOutput<'py> =
    (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray2<f64>>, Bound<'py, PyArray1<i64>>, u64, u64, bool, f64);

fn tabular_output<'py>(py: Python<'py>, n_actions: usize, sol: Solution) -> PyResult<TabularOutput<'py>> {
    let n = sol.v.len();
    let q = Array2::from_shape_vec((n, n_actions), sol.q)
        .map_err(|e| PyRuntimeError::new_err(format!("internal error shaping q: {e}")))?;
    let policy: Vec<i64> = sol.policy.iter().map(|&a| a as i64).collect();
    Ok((
        sol.v.into_pyarray(py),
        q.into_pyarray(py),
        policy.into_pyarray(py),
        sol.iterations,
        sol.sweeps,
        sol.converged,
        sol.delta,
    ))
}

fn solve_error(e: SolveError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// Runs `solve` with the interpreter released and a [`Watch`] as its stop check, so that
/// Ctrl-C stops it within a fraction of a second with `KeyboardInterrupt` (nothing is kept:
/// a solve starts again from its first sweep).
fn solve_watched(
    py: Python<'_>,
    solve: impl FnOnce(dp::Stop<'_>) -> Result<Solution, SolveError> + Send,
) -> PyResult<Solution> {
    let mut watch = Watch::default();
    let r = py.detach(|| solve(&mut || watch.tick()));
    match r {
        Err(SolveError::Interrupted { .. }) => {
            Err(watch.take_error().unwrap_or_else(|| pyo3::exceptions::PyKeyboardInterrupt::new_err("interrupted")))
        }
        r => r.map_err(solve_error),
    }
}

/// A `(S, A)` float64 table of action probabilities, flat.
fn probability_table(model: &TabularModel, policy: PyReadonlyArray2<'_, f64>) -> PyResult<Vec<f64>> {
    let shape = policy.shape();
    let (n, na) = (model.n_states(), model.n_actions());
    if shape != [n, na] {
        return Err(PyValueError::new_err(format!(
            "the policy's action probabilities must have shape ({n}, {na}) (states, actions), got {shape:?}"
        )));
    }
    Ok(policy.as_array().iter().copied().collect())
}

/// Value iteration on `model` (Sutton & Barto, section 4.4): in-place sweeps from `V = 0`
/// until a sweep changes no value by `theta` or more, at most `max_sweeps`. Terminal
/// entries add no future value. Returns `(v, q, policy, iterations, sweeps, converged,
/// delta)`, `policy` greedy in `q` with ties to the lowest action. Releases the GIL; Ctrl-C
/// raises `KeyboardInterrupt` within a fraction of a second (as in the two below).
#[pyfunction]
fn tabular_value_iteration<'py>(
    py: Python<'py>,
    model: PyRef<'py, PyTabularModel>,
    gamma: f64,
    theta: f64,
    max_sweeps: u64,
) -> PyResult<TabularOutput<'py>> {
    let m = &model.model;
    let settings = Settings { gamma, theta, max_sweeps };
    let sol = solve_watched(py, |stop| dp::value_iteration_until(m, &settings, stop))?;
    tabular_output(py, m.n_actions(), sol)
}

/// Policy iteration on `model` (Sutton & Barto, section 4.3), at most `max_rounds`
/// evaluations, each of at most `max_sweeps` sweeps. Returns as `tabular_value_iteration`,
/// `iterations` counting evaluations.
#[pyfunction]
fn tabular_policy_iteration<'py>(
    py: Python<'py>,
    model: PyRef<'py, PyTabularModel>,
    gamma: f64,
    theta: f64,
    max_sweeps: u64,
    max_rounds: u64,
) -> PyResult<TabularOutput<'py>> {
    let m = &model.model;
    let settings = Settings { gamma, theta, max_sweeps };
    let sol = solve_watched(py, |stop| dp::policy_iteration_until(m, &settings, max_rounds, stop))?;
    tabular_output(py, m.n_actions(), sol)
}

/// Iterative policy evaluation (Sutton & Barto, section 4.1) of `policy`, a float64 array
/// `(S, A)` of action probabilities whose rows sum to 1. Returns as `tabular_value_iteration`.
#[pyfunction]
fn tabular_policy_evaluation<'py>(
    py: Python<'py>,
    model: PyRef<'py, PyTabularModel>,
    policy: PyReadonlyArray2<'py, f64>,
    gamma: f64,
    theta: f64,
    max_sweeps: u64,
) -> PyResult<TabularOutput<'py>> {
    let m = &model.model;
    let table = probability_table(m, policy)?;
    let settings = Settings { gamma, theta, max_sweeps };
    let sol = solve_watched(py, |stop| dp::policy_evaluation_until(m, &table, &settings, stop))?;
    tabular_output(py, m.n_actions(), sol)
}

/// The states from which `policy` (a `(S, A)` probability array) never reaches a terminal
/// entry of `model`.
#[pyfunction]
fn tabular_never_ending_states(
    model: PyRef<'_, PyTabularModel>,
    policy: PyReadonlyArray2<'_, f64>,
) -> PyResult<Vec<usize>> {
    let table = probability_table(&model.model, policy)?;
    Ok(dp::never_ending_states(&model.model, &table))
}
