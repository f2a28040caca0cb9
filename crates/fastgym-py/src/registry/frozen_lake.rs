//! FrozenLake's module functions (its registry line's `#[functions]` mark):
//! `frozen_lake_random_map`, Gymnasium's `generate_random_map`, and `frozen_lake_maps`, its
//! predefined maps (the env itself is on the generic classes of `env.rs`).

use crate::rng::seed_sequence;
use fastgym_core::envs::frozen_lake::{generate_random_map_with, MAP_4X4, MAP_8X8, MAP_NAMES};
use fastgym_core::rng::{Generator, SeedSequence};
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;

impl super::FrozenLakeCore {
    pub(super) fn add_functions(m: &Bound<'_, PyModule>) -> PyResult<()> {
        m.add_function(wrap_pyfunction!(frozen_lake_random_map, m)?)?;
        m.add_function(wrap_pyfunction!(frozen_lake_maps, m)?)?;
        Ok(())
    }
}

/// Gymnasium's predefined maps by name.
#[pyfunction]
fn frozen_lake_maps() -> Vec<(&'static str, Vec<&'static str>)> {
    vec![(MAP_NAMES[0], MAP_4X4.to_vec()), (MAP_NAMES[1], MAP_8X8.to_vec())]
}

/// Gymnasium's ``generate_random_map(size, p, seed)``: the same map for the same seed (the
/// seed given as little-endian bytes, or None for OS entropy), ``p`` already passed
/// through Gymnasium's ``min(1, p)``. Returns the rows. Ctrl-C stops a long search.
#[pyfunction]
#[pyo3(signature = (size, p, seed=None))]
fn frozen_lake_random_map(py: Python<'_>, size: usize, p: f64, seed: Option<&[u8]>) -> PyResult<Vec<String>> {
    let mut rng = match seed {
        Some(bytes) => Generator::from_seed_sequence(&seed_sequence(bytes, &[])),
        None => {
            let (seq, _) =
                SeedSequence::from_os_entropy().map_err(|e| PyOSError::new_err(format!("no OS entropy: {e}")))?;
            Generator::from_seed_sequence(&seq)
        }
    };
    let mut interrupted = None;
    let found = generate_random_map_with(size, p, &mut rng, |attempts| {
        if attempts % 1024 == 0 {
            if let Err(e) = py.check_signals() {
                interrupted = Some(e);
                return false;
            }
        }
        true
    })
    .map_err(|e| PyValueError::new_err(e.to_string()))?;
    match (found, interrupted) {
        (Some(map), _) => Ok(map.rows()),
        (None, Some(e)) => Err(e),
        (None, None) => Err(PyRuntimeError::new_err("the random map search stopped without a map")),
    }
}
