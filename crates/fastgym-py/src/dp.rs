//! Exact dynamic programming for Blackjack: `blackjack_optimal` and `blackjack_evaluate`.
//! Tables cross as float64 arrays shaped `(32, 11, 2, 2)`, indexed
//! `[player_sum, dealer_card, usable_ace, action]`, which is the core's flat layout
//! `obs_index * 2 + action`.

use fastgym_core::envs::blackjack::{Rules, N_ACTIONS, N_OBS, OBS_ACE, OBS_DEALER, OBS_SUMS};
use fastgym_core::tabular::blackjack_dp::{self, Solution};
use numpy::ndarray::Array4;
use numpy::{dtype, IntoPyArray, PyArray4, PyArrayDescrMethods, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;

/// The shape of a policy or action-value table.
const TABLE_SHAPE: [usize; 4] = [OBS_SUMS, OBS_DEALER, OBS_ACE, N_ACTIONS];

type Output<'py> = (Bound<'py, PyArray4<f64>>, f64);

fn output<'py>(py: Python<'py>, sol: Solution) -> PyResult<Output<'py>> {
    let q = Array4::from_shape_vec(TABLE_SHAPE, sol.q)
        .map_err(|e| PyRuntimeError::new_err(format!("internal error shaping q: {e}")))?;
    Ok((q.into_pyarray(py), sol.start_value))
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
/// Returns `(q, start_value)`: `q` a float64 array shaped `(32, 11, 2, 2)` indexed
/// `[player_sum, dealer_card, usable_ace, action]` (action 0 sticks, 1 hits), zero outside
/// the decision observations (hard 4-21, soft 12-21, dealer 1-10); at `(21, d, 1)` it holds
/// the values of a soft 21 reached by hitting. `start_value` is the expected return of a
/// whole game from the deal under the greedy policy (ties to stick), a natural scored as one.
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
/// Returns `(q, start_value)` as `blackjack_optimal` does. Raises `TypeError` if `policy` is
/// not an array and `ValueError` naming the problem if its dtype, shape or values are wrong.
#[pyfunction]
fn blackjack_evaluate<'py>(
    py: Python<'py>,
    natural: bool,
    sab: bool,
    policy: &Bound<'py, PyAny>,
) -> PyResult<Output<'py>> {
    let table = policy_table(py, policy)?;
    let sol = blackjack_dp::try_evaluate(Rules { natural, sab }, &table)
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    output(py, sol)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(blackjack_optimal, m)?)?;
    m.add_function(wrap_pyfunction!(blackjack_evaluate, m)?)?;
    Ok(())
}
