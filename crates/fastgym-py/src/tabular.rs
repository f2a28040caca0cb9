//! How the native tabular algorithms (mc.rs, td.rs) reach an env: through the registry.
//! A line of `registry.rs` marked `tabular` lets the algorithms run on that env's core as
//! `envs::Task<E>`; one marked `starts` too lets the algorithms that start episodes at a
//! chosen observation (exploring starts, the value of one state) run on it. An algorithm's
//! constructor is a visitor ([`OnTabular`], [`OnStarts`]): the registry hands it the
//! env, monomorphised, and it returns the algorithm behind a trait object, so each step of
//! a run is the env's own code with no dispatch.

use crate::slot::RngSlot;
use fastgym_core::envs::DiscreteEnv;
use fastgym_core::rng::Generator;
use fastgym_core::tabular::mc::StartFrom;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2};
use pyo3::exceptions::{PyRuntimeError, PyTypeError};
use pyo3::prelude::*;

/// An env the algorithms run on: a [`DiscreteEnv`] that can go to another thread.
pub trait Discrete: DiscreteEnv<State: Send + Sync> + Send + Sync + 'static {}
impl<D: DiscreteEnv<State: Send + Sync> + Send + Sync + 'static> Discrete for D {}

/// An env the algorithms that start at a chosen observation run on.
pub trait Startable: Discrete + StartFrom<Start: Send + Sync> {}
impl<D: Discrete + StartFrom<Start: Send + Sync>> Startable for D {}

/// What an algorithm's constructor does with the env of a core marked `tabular`.
pub trait OnTabular {
    type Out;
    fn on<D: Discrete>(self, env: D, env_rng: Generator) -> PyResult<Self::Out>;
}

/// What an algorithm's constructor does with the env of a core marked `starts`.
pub trait OnStarts {
    type Out;
    fn on<D: Startable>(self, env: D, env_rng: Generator) -> PyResult<Self::Out>;
}

/// The current generator of a core, which must have been seeded.
pub fn seeded(py: Python<'_>, slot: &mut RngSlot) -> PyResult<Generator> {
    slot.current(py)?.ok_or_else(|| PyRuntimeError::new_err("the env has not been seeded"))
}

/// The error for a core none of whose registry lines has the mark.
pub fn not_marked(core: &Bound<'_, PyAny>, mark: &str, known: &[&str]) -> PyErr {
    let name = core.get_type().name().map(|n| n.to_string()).unwrap_or_default();
    PyTypeError::new_err(format!(
        "this native algorithm runs on the cores of fastgym's envs marked {mark} in the registry ({}), got {name}",
        known.join(", ")
    ))
}

/// How long a piece of a run goes between two looks at Ctrl-C (well under the 0.2 s in
/// which an interrupted run must stop).
const PIECE: std::time::Duration = std::time::Duration::from_millis(20);

/// Plays `n` episodes with `run(k)` (which plays `k` more, resumably: pieces give the
/// result of one call), the interpreter free meanwhile, in pieces of about [`PIECE`]
/// (their size learnt as it goes), looking at signals between pieces: Ctrl-C raises
/// `KeyboardInterrupt` with the completed episodes kept, and a later run carries on.
pub fn run_in_pieces(py: Python<'_>, n: u64, mut run: impl FnMut(u64) + Send) -> PyResult<()> {
    let mut done = 0;
    let mut piece: u64 = 256;
    while done < n {
        let k = piece.min(n - done);
        let took = py.detach(|| {
            let start = std::time::Instant::now();
            run(k);
            start.elapsed()
        });
        done += k;
        py.check_signals()?;
        if took < PIECE / 4 {
            piece = piece.saturating_mul(2);
        } else if took > PIECE && piece > 1 {
            piece /= 2;
        }
    }
    Ok(())
}

/// What every native algorithm (mc.rs, td.rs) shows Python besides its own tables: the
/// episodes played, the two generators and the number of actions (the width of its tables).
pub trait NativeAlgorithm: Send + Sync {
    fn episodes(&self) -> u64;
    fn env_rng(&self) -> &Generator;
    fn agent_rng(&self) -> &Generator;
    fn n_actions(&self) -> usize;
}

/// [`NativeAlgorithm`] for the core's algorithm `$ty` over the env `$d` (a struct with the fields
/// `episodes`, `env_rng`, `agent_rng` and `env`).
macro_rules! algorithm {
    ($ty:ident<$d:ident: $bound:path>) => {
        impl<$d: $bound> $crate::tabular::NativeAlgorithm for $ty<$d> {
            fn episodes(&self) -> u64 {
                self.episodes
            }
            fn env_rng(&self) -> &Generator {
                &self.env_rng
            }
            fn agent_rng(&self) -> &Generator {
                &self.agent_rng
            }
            fn n_actions(&self) -> usize {
                self.env.n_actions()
            }
        }
    };
}
pub(crate) use algorithm;

/// The Python methods every algorithm class `$ty` has (its field `inner` an [`NativeAlgorithm`]):
/// `episodes` and the states of the two generators.
macro_rules! algorithm_methods {
    ($ty:ty) => {
        #[pymethods]
        impl $ty {
            /// The episodes played.
            #[getter]
            fn episodes(&self) -> u64 {
                self.inner.episodes()
            }

            /// The state of the env's generator.
            fn env_rng_state(&self) -> $crate::rng::RngState {
                $crate::rng::to_state(self.inner.env_rng())
            }

            /// The state of the agent's generator.
            fn agent_rng_state(&self) -> $crate::rng::RngState {
                $crate::rng::to_state(self.inner.agent_rng())
            }
        }
    };
}
pub(crate) use algorithm_methods;

/// A flat table of `n_actions` columns (`Q[obs * n_actions + action]`) as a float64
/// `(n_obs, n_actions)` array.
pub fn table<'py>(py: Python<'py>, v: &[f64], n_actions: usize) -> PyResult<Bound<'py, PyArray2<f64>>> {
    Array2::from_shape_vec((v.len() / n_actions, n_actions), v.to_vec())
        .map(|a| a.into_pyarray(py))
        .map_err(|e| PyRuntimeError::new_err(format!("a table of {} values is not rows of {n_actions}: {e}", v.len())))
}

/// The stop check of a long native run that goes with the interpreter released and cannot
/// be cut into resumable pieces (a DP solve, a batch step over very many sub-envs): the run
/// calls [`Watch::tick`] often (every sweep, every few thousand states or sub-envs); about
/// every [`PIECE`] of time a tick takes the interpreter back and looks at signals. The ticks
/// between are a countdown, its length learnt as the run goes, so they cost a decrement.
pub struct Watch {
    left: u64,
    stride: u64,
    since_expiry: std::time::Instant,
    since_check: std::time::Instant,
    error: Option<PyErr>,
}

impl Default for Watch {
    fn default() -> Self {
        let now = std::time::Instant::now();
        Watch { left: 1, stride: 1, since_expiry: now, since_check: now, error: None }
    }
}

impl Watch {
    /// True once a signal handler raised (Ctrl-C): the run is to stop.
    pub fn tick(&mut self) -> bool {
        self.left -= 1;
        if self.left > 0 {
            return false;
        }
        let now = std::time::Instant::now();
        let gap = now - self.since_expiry;
        self.since_expiry = now;
        if gap < PIECE / 40 {
            self.stride = self.stride.saturating_mul(2);
        } else if gap > PIECE / 4 && self.stride > 1 {
            self.stride /= 2;
        }
        self.left = self.stride;
        if now - self.since_check < PIECE {
            return false;
        }
        self.since_check = now;
        match Python::attach(|py| py.check_signals()) {
            Ok(()) => false,
            Err(e) => {
                self.error = Some(e);
                true
            }
        }
    }

    /// The exception a handler raised, if any (`KeyboardInterrupt` for Ctrl-C).
    pub fn take_error(&mut self) -> Option<PyErr> {
        self.error.take()
    }
}
