//! `VecCore`: N copies of an env core not yet on the generic bindings (`env.rs`) stepped in
//! one call (`fastgym.vector`'s engine for them).
//!
//! The batch (fastgym-core's `vector::Batch` over `vector::Legacy`) owns every buffer; a
//! step copies the caller's actions in, releases the interpreter lock for the stepping, and
//! hands back the observation, reward and flag buffers as NumPy arrays. Each sub-env's
//! parameters are a row of the batch (`set_attr("gravity", [...])`).
//!
//! A sub-env can be moved into a single env core (`CartPoleCore`, ...) and back
//! (`export`/`import_`), state, generator, parameters and the little the single env keeps
//! besides (MountainCar's step flag, Blackjack's end of game): `fastgym.vector` uses it to run any
//! attribute access or method on a real single env in the sub-env's state.

use crate::blackjack::PyBlackjack;
use crate::env::{autoreset_mode, obs_out, run, run_out, seed_rows, ObsLayout, StepArrays};
use crate::errors::{to_py as core_error, InvalidAction, ResetNeeded};
use crate::action;
use crate::rng::{from_state, to_state, RngState};
use fastgym_core::envs::{blackjack, Env};
use fastgym_core::rng::Generator;
use fastgym_core::vector::{AutoresetMode, Batch, Legacy, Slot, VecEnv};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use pyo3::BoundObject;

/// The batch of a legacy env.
type Rows<E> = Batch<Legacy<E>>;

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyVecCore>()?;
    m.add_function(wrap_pyfunction!(noop, m)?)?;
    Ok(())
}

/// Does nothing: the cheapest call into the extension, for measuring the call floor.
#[pyfunction]
fn noop() {}

// ---------------------------------------------------------------------------------------
// Moving a sub-env to and from a single env core

/// What a single env core holds besides its state, which the batch does not keep but
/// derives from its last step or reset (see [`Single::extra`]); only the fields the env
/// has are used.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Extra {
    /// Blackjack: the game is over (`done`).
    flag: bool,
}

/// An env whose sub-envs move to and from its single env core through the core's pickled
/// form (`__getstate__`/`__setstate__`: state, extras and generator at fixed places) and its
/// public parameter field.
trait Single: VecEnv + Clone + PartialEq + Send + 'static {
    /// The place of the generator state in the pickled form.
    const RNG: usize;
    /// The core's parameters (its env).
    fn params(core: &Bound<'_, PyAny>) -> PyResult<Self>;
    fn set_params(core: &Bound<'_, PyAny>, env: &Self) -> PyResult<()>;
    /// Writes the state (None: none yet) and extras into the pickled form.
    fn put<'py>(
        py: Python<'py>,
        saved: &mut [Bound<'py, PyAny>],
        state: Option<&Self::State>,
        extra: &Extra,
    ) -> PyResult<()>;
    /// Reads them from the pickled form.
    fn take(saved: &[Bound<'_, PyAny>]) -> PyResult<(Option<Self::State>, Extra)>;
    /// The extras of sub-env `j` of `b` as its last step or reset left them, `last_action`
    /// being the action of the batch's last step.
    fn extra(_b: &Rows<Self>, _j: usize, _last_action: Option<u8>) -> Extra {
        Extra::default()
    }
    /// Why the single env refuses to step with these extras, if it does (the batch never
    /// steps such a sub-env itself, but a method run on the single env can leave it so).
    fn refuses_step(_extra: &Extra) -> Option<&'static str> {
        None
    }
}

/// Item `i` of a pickled form.
fn item<'a, 'py>(saved: &'a [Bound<'py, PyAny>], i: usize) -> PyResult<&'a Bound<'py, PyAny>> {
    saved.get(i).ok_or_else(|| PyRuntimeError::new_err("the env core's pickled form is shorter than expected"))
}

/// Sets item `i` of a pickled form.
fn set_item<'py, T: IntoPyObject<'py>>(py: Python<'py>, saved: &mut [Bound<'py, PyAny>], i: usize, v: T) -> PyResult<()>
where
    PyErr: From<T::Error>,
{
    let obj = v.into_pyobject(py)?.into_any().into_bound();
    match saved.get_mut(i) {
        Some(slot) => {
            *slot = obj;
            Ok(())
        }
        None => Err(PyRuntimeError::new_err("the env core's pickled form is shorter than expected")),
    }
}

/// `params` and `set_params` for a core whose env is the public field `$field`.
macro_rules! params_in {
    ($core:ty, $field:ident) => {
        #[allow(clippy::clone_on_copy)]
        fn params(core: &Bound<'_, PyAny>) -> PyResult<Self> {
            Ok(core.cast::<$core>()?.try_borrow()?.$field.clone())
        }

        #[allow(clippy::clone_on_copy)]
        fn set_params(core: &Bound<'_, PyAny>, env: &Self) -> PyResult<()> {
            core.cast::<$core>()?.try_borrow_mut()?.$field = env.clone();
            Ok(())
        }
    };
}

/// Whether sub-env `j`'s last operation was a step (not a reset).
fn from_step<E: Env>(b: &Batch<E>, j: usize) -> bool {
    b.slots[j].started && !b.info_from_reset[j]
}

/// Blackjack: `(natural, sab, (player cards, dealer cards, suit, face), done, rng)`.
impl Single for blackjack::Blackjack {
    const RNG: usize = 4;
    params_in!(PyBlackjack, game);

    fn put<'py>(py: Python<'py>, saved: &mut [Bound<'py, PyAny>], s: Option<&Self::State>, e: &Extra) -> PyResult<()> {
        set_item(py, saved, 2, s.map(|s| (s.player.cards().to_vec(), s.dealer.cards().to_vec(), s.suit, s.face)))?;
        set_item(py, saved, 3, e.flag)
    }

    fn take(saved: &[Bound<'_, PyAny>]) -> PyResult<(Option<Self::State>, Extra)> {
        let s: Option<(Vec<u8>, Vec<u8>, u8, u8)> = item(saved, 2)?.extract()?;
        let done: bool = item(saved, 3)?.extract()?;
        let state = s.map(|(p, d, suit, face)| blackjack::State {
            player: blackjack::Hand::from_cards(&p),
            dealer: blackjack::Hand::from_cards(&d),
            suit,
            face,
        });
        Ok((state, Extra { flag: done }))
    }

    fn extra(b: &Rows<Self>, j: usize, _: Option<u8>) -> Extra {
        let done = from_step(b, j) && b.terminated[j];
        Extra { flag: done }
    }

    fn refuses_step(extra: &Extra) -> Option<&'static str> {
        extra.flag.then_some("the episode has ended (terminated is True); call reset() before step()")
    }
}

/// The pickled form of `core`, as a list of its items.
fn pickled<'py>(core: &Bound<'py, PyAny>) -> PyResult<Vec<Bound<'py, PyAny>>> {
    let saved = core.call_method0("__getstate__")?;
    Ok(saved.cast::<PyTuple>()?.iter().collect())
}

/// Puts sub-env `i` into `core`: state, extras, generator, parameters.
fn export_one<E: Single>(
    py: Python<'_>,
    b: &Rows<E>,
    i: usize,
    extra: &Extra,
    core: &Bound<'_, PyAny>,
) -> PyResult<(bool, u64)> {
    let slot = b.slots[i];
    let state = (slot.started || slot.has_state).then_some(&b.states[i]);
    let mut saved = pickled(core)?;
    E::put(py, &mut saved, state, extra)?;
    set_item(py, &mut saved, E::RNG, b.rngs[i].as_ref().map(to_state))?;
    core.call_method1("__setstate__", (PyTuple::new(py, saved)?,))?;
    E::set_params(core, b.params(i))?;
    Ok((slot.started, slot.elapsed))
}

/// What `import_` reads from a core: parameters, state, extras, generator.
type Imported<E> = (E, Option<<E as VecEnv>::State>, Extra, Option<Generator>);

fn read_core<E: Single>(core: &Bound<'_, PyAny>) -> PyResult<Imported<E>> {
    let saved = pickled(core)?;
    let (state, extra) = E::take(&saved)?;
    let rng: Option<RngState> = item(&saved, E::RNG)?.extract()?;
    Ok((E::params(core)?, state, extra, rng.map(from_state)))
}

// ---------------------------------------------------------------------------------------
// The batch of each env

enum Inner {
    Blackjack(Rows<blackjack::Blackjack>),
}

/// Runs `$body` with `$g` bound to the groups, whichever env it is.
macro_rules! each {
    ($inner:expr, $g:ident => $body:expr) => {
        match $inner {
            Inner::Blackjack($g) => $body,
        }
    };
}

/// [`each`] for the envs with discrete actions (`u8`); `$other` for any other.
macro_rules! each_discrete {
    ($inner:expr, $g:ident => $body:expr, $other:expr) => {
        match $inner {
            Inner::Blackjack($g) => $body,
        }
    };
}

/// N sub-envs of one env core, with Gymnasium's time limit and autoreset mode.
#[pyclass(module = "fastgym._core", name = "VecCore")]
pub struct PyVecCore {
    inner: Inner,
    n: usize,
    /// The size of the Discrete action space.
    n_actions: usize,
    obs_len: usize,
    layout: ObsLayout,
    /// The discrete actions of the last step.
    last_actions: Vec<u8>,
    /// Extras a single env core gave back on `import_` that differ from what the batch
    /// derives; dropped for a sub-env when it is next stepped or reset.
    pinned: Vec<Option<Extra>>,
    any_pinned: bool,
}

impl PyVecCore {
    /// Reads the actions as `n` integers in `0..n_actions`, naming the first bad sub-env.
    fn discrete_actions(&self, actions: &Bound<'_, PyAny>) -> PyResult<Vec<u8>> {
        Ok(action::discrete_batch(actions, self.n, self.n_actions, false)?.0)
    }

    fn obs<'py>(&self, py: Python<'py>, final_: bool) -> PyResult<Bound<'py, PyAny>> {
        let (n, l, layout) = (self.n, self.obs_len, self.layout);
        each!(&self.inner, g => {
            if final_ && g.mode != AutoresetMode::SameStep {
                return Err(PyValueError::new_err("final observations are kept only with autoreset SameStep"));
            }
            let buf = if final_ { &g.final_obs } else { &g.obs };
            obs_out(py, buf, n, l, layout)
        })
    }

    /// The extras of every sub-env as the batch derives them, or those pinned by
    /// `import_` where there are some and `with_pinned`.
    fn extras(&self, with_pinned: bool) -> Vec<Extra> {
        fn derive<E: Single>(g: &Rows<E>, last: &[u8], pinned: Option<&[Option<Extra>]>) -> Vec<Extra> {
            (0..g.len())
                .map(|i| pinned.and_then(|p| p[i]).unwrap_or_else(|| E::extra(g, i, last.get(i).copied())))
                .collect()
        }
        each!(&self.inner, g => derive(g, &self.last_actions, with_pinned.then_some(&self.pinned[..])))
    }

    /// Checks the options of an explicit reset, changing nothing: `bounds` for the envs that
    /// take them (`(low, high)`), `start` for Blackjack.
    fn reset_options(&self, bounds: Option<(f64, f64)>, start: Option<(i64, i64, bool)>) -> PyResult<Options> {
        let mut options = Options { bounds, start: None };
        if let Inner::Blackjack(_) = &self.inner {
            if let Some((sum, dealer, usable)) = start {
                let refuse = |e: blackjack::StartError| {
                    let state = (sum, dealer, i64::from(usable));
                    PyValueError::new_err(format!("cannot start Blackjack at {state:?}: {e}"))
                };
                // A value beyond a byte is refused as the byte nearest it would be.
                let byte = |v: i64| u8::try_from(v).unwrap_or(if v < 0 { 0 } else { u8::MAX });
                let dealer = byte(dealer);
                if !(1..=10).contains(&dealer) {
                    return Err(refuse(blackjack::StartError::DealerCard(dealer)));
                }
                let hand = blackjack::start_hand(byte(sum), usable).map_err(refuse)?;
                options.start = Some((hand, dealer));
            }
        }
        Ok(options)
    }
}

/// The checked options of an explicit reset.
struct Options {
    bounds: Option<(f64, f64)>,
    start: Option<(blackjack::Hand, u8)>,
}

#[pymethods]
impl PyVecCore {
    /// A batch of `n` copies of the env core `template` (a `CartPoleCore`, ...: its
    /// parameters are copied), with autoreset `mode` ("next_step", "same_step" or
    /// "disabled") and each sub-env truncated after `max_episode_steps` steps.
    #[new]
    #[pyo3(signature = (template, n, mode, max_episode_steps=None))]
    fn new(template: &Bound<'_, PyAny>, n: usize, mode: &str, max_episode_steps: Option<u64>) -> PyResult<Self> {
        let mode = autoreset_mode(mode)?;
        if n == 0 {
            return Err(PyValueError::new_err("num_envs must be at least 1"));
        }
        let limit = max_episode_steps;
        use ObsLayout::Columns;
        let (inner, n_actions, obs_len, layout) = if let Ok(c) = template.cast::<PyBlackjack>() {
            (Inner::Blackjack(Batch::new(c.try_borrow()?.game, n, mode, limit)), blackjack::N_ACTIONS, 3, Columns)
        } else {
            return Err(PyTypeError::new_err(format!("VecCore has no batch for {}", template.get_type().name()?)));
        };
        let pinned = vec![None; n];
        Ok(PyVecCore { inner, n, n_actions, obs_len, layout, last_actions: vec![], pinned, any_pinned: false })
    }

    #[getter]
    fn num_envs(&self) -> usize {
        self.n
    }

    /// Seeds the sub-envs: `seeds[i]` is a seed's little-endian bytes, or None to keep the
    /// sub-env's generator (seeding it from OS entropy if it has none). Returns, for each
    /// sub-env, the OS entropy it was seeded from, if it was.
    #[pyo3(signature = (seeds, mask=None))]
    fn seed(&mut self, seeds: Vec<Option<Vec<u8>>>, mask: Option<Vec<bool>>) -> PyResult<Vec<Option<u128>>> {
        each!(&mut self.inner, g => seed_rows(&mut g.rngs, &seeds, mask.as_deref()))
    }

    /// Checks the options of an explicit reset as `reset` would, changing nothing.
    #[pyo3(signature = (bounds=None, start=None))]
    fn check_reset(&self, bounds: Option<(f64, f64)>, start: Option<(i64, i64, bool)>) -> PyResult<()> {
        self.reset_options(bounds, start).map(|_| ())
    }

    /// Resets the sub-envs where `mask` is true (all if None) and returns the observations.
    /// `bounds` are the start bounds `(low, high)` of the envs that take them; `start` is
    /// Blackjack's `(player_sum, dealer_card, usable_ace)` to start at.
    #[pyo3(signature = (mask=None, bounds=None, start=None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        mask: Option<Vec<bool>>,
        bounds: Option<(f64, f64)>,
        start: Option<(i64, i64, bool)>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let options = self.reset_options(bounds, start)?;
        let m = mask.as_deref();
        let r = match &mut self.inner {
            Inner::Blackjack(g) => g.reset(m, &options.start),
        };
        r.map_err(core_error)?;
        if self.any_pinned {
            for (i, p) in self.pinned.iter_mut().enumerate() {
                if m.is_none_or(|m| m[i]) {
                    *p = None;
                }
            }
            self.any_pinned = self.pinned.iter().any(Option::is_some);
        }
        self.obs(py, false)
    }

    /// For benchmarks/profile_vector.py: steps a discrete env `k` times with the same
    /// `actions` in the core alone (no arrays in or out, the interpreter lock released) and
    /// returns the seconds it took.
    fn _time_core_steps(&mut self, py: Python<'_>, actions: &Bound<'_, PyAny>, k: usize) -> PyResult<f64> {
        let a = self.discrete_actions(actions)?;
        let start = std::time::Instant::now();
        for _ in 0..k {
            each_discrete!(&mut self.inner, g => run(py, g, &a)?, {
                return Err(PyTypeError::new_err("_time_core_steps is for the envs with discrete actions"));
            });
        }
        Ok(start.elapsed().as_secs_f64())
    }

    /// Steps every sub-env; returns `(obs, rewards, terminated, truncated)`: `actions` are
    /// `n` integers.
    fn step<'py>(&mut self, py: Python<'py>, actions: &Bound<'py, PyAny>) -> PyResult<StepArrays<'py>> {
        if self.any_pinned {
            fn check<E: Single>(g: &Rows<E>, pinned: &[Option<Extra>]) -> PyResult<()> {
                for (i, extra) in pinned.iter().enumerate() {
                    let slot = g.slots[i];
                    let stepped = slot.started && !(g.mode == AutoresetMode::NextStep && slot.ended);
                    if let (true, Some(why)) = (stepped, extra.as_ref().and_then(E::refuses_step)) {
                        return Err(ResetNeeded::new_err(format!("sub-env {i}: {why}")));
                    }
                }
                Ok(())
            }
            each!(&self.inner, g => check(g, &self.pinned))?;
        }
        let layout = self.layout;
        let a = self.discrete_actions(actions)?;
        let fresh = each_discrete!(&mut self.inner, g => run_out(py, g, &a, layout)?, None);
        self.last_actions = a;
        if self.any_pinned {
            self.pinned.fill(None);
            self.any_pinned = false;
        }
        if let Some(arrays) = fresh {
            return Ok(arrays);
        }
        let obs = self.obs(py, false)?;
        let (rw, te, tr) = each!(&self.inner, g => (
            PyArray1::from_slice(py, &g.rewards),
            PyArray1::from_slice(py, &g.terminated),
            PyArray1::from_slice(py, &g.truncated),
        ));
        Ok((obs, rw, te, tr))
    }

    /// The final observations of the last step (SameStep; rows where an episode ended).
    fn final_obs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.obs(py, true)
    }

    /// Whether each sub-env's info came from a reset rather than a step.
    fn info_from_reset<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        each!(&self.inner, g => PyArray1::from_slice(py, &g.info_from_reset))
    }

    /// Whether each sub-env ended on its last step (and, NextStep, resets on the next;
    /// Disabled, must be reset before it is stepped).
    fn ended<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        each!(&self.inner, g => PyArray1::from_iter(py, g.slots.iter().map(|s| s.ended)))
    }

    /// The generator state of sub-env `i`, as `CoreEnv.rng_state` gives it.
    fn rng_state(&self, i: usize) -> PyResult<Option<RngState>> {
        if i >= self.n {
            return Err(PyValueError::new_err(format!("sub-env {i} of {}", self.n)));
        }
        Ok(each!(&self.inner, g => g.rngs[i].as_ref().map(to_state)))
    }

    /// How many distinct sets of parameters the sub-envs have (each is stepped as one
    /// batch).
    #[getter]
    fn num_groups(&self) -> usize {
        each!(&self.inner, g => g.distinct_params())
    }

    /// Puts each sub-env `i` into the single env core `cores[i]` (of the batch's kind, as
    /// `fastgym.make` builds it): its state, generator, parameters and what the single env
    /// keeps besides. Returns each sub-env's `(started, elapsed steps)`.
    fn export(&self, py: Python<'_>, cores: Vec<Bound<'_, PyAny>>) -> PyResult<Vec<(bool, u64)>> {
        if cores.len() != self.n {
            return Err(PyValueError::new_err(format!("{} cores for {} sub-envs", cores.len(), self.n)));
        }
        let extras = self.extras(true);
        each!(&self.inner, g => (0..self.n).map(|i| export_one(py, g, i, &extras[i], &cores[i])).collect())
    }

    /// Takes each sub-env `i` back from the core `cores[i]` (see `export`): its state,
    /// generator, parameters (a sub-env whose parameters changed moves to the group that
    /// has them) and extras, `started[i]` saying whether it has been reset (its
    /// `OrderEnforcing`) and `elapsed[i]` its steps since (its `TimeLimit`). Nothing
    /// changes if a core cannot be read.
    fn import_(&mut self, cores: Vec<Bound<'_, PyAny>>, started: Vec<bool>, elapsed: Vec<u64>) -> PyResult<()> {
        let n = self.n;
        if cores.len() != n || started.len() != n || elapsed.len() != n {
            return Err(PyValueError::new_err(format!(
                "{} cores, {} started flags and {} step counts for {n} sub-envs",
                cores.len(),
                started.len(),
                elapsed.len()
            )));
        }
        let derived = self.extras(false);
        fn import<E: Single>(
            g: &mut Rows<E>,
            pinned: &mut [Option<Extra>],
            derived: &[Extra],
            cores: &[Bound<'_, PyAny>],
            started: &[bool],
            elapsed: &[u64],
        ) -> PyResult<()> {
            let read: Vec<Imported<E>> = cores.iter().map(read_core::<E>).collect::<PyResult<_>>()?;
            for (i, (params, state, extra, rng)) in read.into_iter().enumerate() {
                let old = g.slots[i];
                let now = started[i] && state.is_some() && rng.is_some();
                let slot =
                    Slot { started: now, ended: old.ended && now, elapsed: elapsed[i], has_state: state.is_some() };
                if *g.params(i) != params {
                    g.set_params(i, params);
                }
                g.put(i, slot, rng, state);
                pinned[i] = (extra != derived[i]).then_some(extra);
            }
            Ok(())
        }
        let pinned = &mut self.pinned;
        each!(&mut self.inner, g => import(g, pinned, &derived, &cores, &started, &elapsed))?;
        self.any_pinned = self.pinned.iter().any(Option::is_some);
        Ok(())
    }
}
