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
//! besides (the last action of the toy-text envs, ...): `fastgym.vector` uses it to run any
//! attribute access or method on a real single env in the sub-env's state.

use crate::acrobot::PyAcrobot;
use crate::action::{self, BoxDtype};
use crate::cliff_walking::PyCliffWalking;
use crate::env::{autoreset_mode, obs_out, run, run_out, seed_rows, ObsLayout, StepArrays};
use crate::errors::{to_py as core_error, InvalidAction, ResetNeeded};
use crate::frozen_lake::PyFrozenLake;
use crate::mountain_car::{self as mc, PyContinuousMountainCar, PyMountainCar};
use crate::pendulum::{torque_from, torque_tuple, PyPendulum};
use crate::rng::{from_state, to_state, RngState};
use crate::taxi::PyTaxi;
use fastgym_core::envs::continuous_mountain_car::{self as cmc, Num};
use fastgym_core::envs::pendulum::{self, UniformError};
use fastgym_core::envs::{acrobot, cliff_walking, frozen_lake, mountain_car, taxi, Env};
use fastgym_core::render::taxi::Heading;
use fastgym_core::rng::Generator;
use fastgym_core::vector::{AutoresetMode, Batch, Legacy, Slot, VecEnv, MOUNTAIN_CAR_UNSIGNED_ZERO};
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyUntypedArray};
use pyo3::exceptions::{PyOverflowError, PyRuntimeError, PyTypeError, PyValueError};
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
#[derive(Clone, Copy, Debug, PartialEq)]
struct Extra {
    /// FrozenLake, CliffWalking: `lastaction`.
    last_action: Option<u8>,
    /// MountainCar: the state came from a step.
    flag: bool,
    /// Taxi: the taxi's heading in the picture (changed only by drawing one).
    heading: usize,
}

impl Default for Extra {
    fn default() -> Self {
        Extra { last_action: None, flag: false, heading: Heading::default().index() }
    }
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

/// The last action of a toy-text env: the batch's last action if its last operation was
/// a step, None after a reset.
fn stepped_action<E: Env>(b: &Batch<E>, j: usize, last_action: Option<u8>) -> Option<u8> {
    last_action.filter(|_| from_step(b, j))
}

/// MountainCar: `(goal_velocity, (position, velocity), from_step, rng)`.
impl Single for mountain_car::MountainCar {
    const RNG: usize = 3;
    params_in!(PyMountainCar, env);

    fn put<'py>(py: Python<'py>, saved: &mut [Bound<'py, PyAny>], s: Option<&Self::State>, e: &Extra) -> PyResult<()> {
        set_item(py, saved, 1, s.map(|s| (s.position, s.velocity)))?;
        set_item(py, saved, 2, e.flag)
    }

    fn take(saved: &[Bound<'_, PyAny>]) -> PyResult<(Option<Self::State>, Extra)> {
        let s: Option<(f64, f64)> = item(saved, 1)?.extract()?;
        let from_step: bool = item(saved, 2)?.extract()?;
        let state = s.map(|(position, velocity)| mountain_car::State { position, velocity });
        Ok((state, Extra { flag: from_step, ..Extra::default() }))
    }

    fn extra(b: &Rows<Self>, j: usize, _: Option<u8>) -> Extra {
        Extra { flag: from_step(b, j), ..Extra::default() }
    }
}

/// MountainCarContinuous: `(goal_velocity, (position, velocity), rng)`, each number with its
/// type code.
impl Single for cmc::ContinuousMountainCar {
    const RNG: usize = 2;
    params_in!(PyContinuousMountainCar, env);

    fn put<'py>(py: Python<'py>, saved: &mut [Bound<'py, PyAny>], s: Option<&Self::State>, _: &Extra) -> PyResult<()> {
        set_item(py, saved, 1, s.map(|s| (mc::saved(s.position), mc::saved(s.velocity))))
    }

    fn take(saved: &[Bound<'_, PyAny>]) -> PyResult<(Option<Self::State>, Extra)> {
        let s: Option<((f64, u8), (f64, u8))> = item(saved, 1)?.extract()?;
        let state = match s {
            Some((p, v)) => Some(cmc::State { position: mc::restored(p)?, velocity: mc::restored(v)? }),
            None => None,
        };
        Ok((state, Extra::default()))
    }
}

/// Acrobot: `(params, (values, float32), rng)`.
impl Single for acrobot::Acrobot {
    const RNG: usize = 2;
    params_in!(PyAcrobot, game);

    fn put<'py>(py: Python<'py>, saved: &mut [Bound<'py, PyAny>], s: Option<&Self::State>, _: &Extra) -> PyResult<()> {
        set_item(py, saved, 1, s.map(|s| (s.values, s.float32)))
    }

    fn take(saved: &[Bound<'_, PyAny>]) -> PyResult<(Option<Self::State>, Extra)> {
        let s: Option<([f64; 4], bool)> = item(saved, 1)?.extract()?;
        Ok((s.map(|(values, float32)| acrobot::State { values, float32 }), Extra::default()))
    }
}

/// Pendulum: `(params, (th, thdot), last_u as (value, float32), rng)`.
impl Single for pendulum::Pendulum {
    const RNG: usize = 3;
    params_in!(PyPendulum, game);

    fn put<'py>(py: Python<'py>, saved: &mut [Bound<'py, PyAny>], s: Option<&Self::State>, _: &Extra) -> PyResult<()> {
        set_item(py, saved, 1, s.map(|s| (s.0.th, s.0.thdot)))?;
        let last_u = s.and_then(|s| s.1).map(torque_tuple);
        set_item(py, saved, 2, last_u)
    }

    fn take(saved: &[Bound<'_, PyAny>]) -> PyResult<(Option<Self::State>, Extra)> {
        let s: Option<(f64, f64)> = item(saved, 1)?.extract()?;
        let last_u: Option<(f64, bool)> = item(saved, 2)?.extract()?;
        let torque = last_u.map(torque_from);
        Ok((s.map(|(th, thdot)| (pendulum::State { th, thdot }, torque)), Extra::default()))
    }
}

/// FrozenLake and CliffWalking: `(s, lastaction, rng)`.
macro_rules! toy_text_single {
    ($env:ty, $core:ty) => {
        impl Single for $env {
            const RNG: usize = 2;
            params_in!($core, env);

            fn put<'py>(py: Python<'py>, saved: &mut [Bound<'py, PyAny>], s: Option<&u32>, e: &Extra) -> PyResult<()> {
                set_item(py, saved, 0, s.copied())?;
                set_item(py, saved, 1, e.last_action)
            }

            fn take(saved: &[Bound<'_, PyAny>]) -> PyResult<(Option<u32>, Extra)> {
                let s: Option<u32> = item(saved, 0)?.extract()?;
                let last_action: Option<u8> = item(saved, 1)?.extract()?;
                Ok((s, Extra { last_action, ..Extra::default() }))
            }

            fn extra(b: &Rows<Self>, j: usize, last_action: Option<u8>) -> Extra {
                Extra { last_action: stepped_action(b, j, last_action), ..Extra::default() }
            }
        }
    };
}

toy_text_single!(frozen_lake::FrozenLake, PyFrozenLake);
toy_text_single!(cliff_walking::CliffWalking, PyCliffWalking);

/// Taxi: `(args, (s, fickle_step, lastaction), heading, rng)`.
impl Single for taxi::Taxi {
    const RNG: usize = 3;
    params_in!(PyTaxi, env);

    fn put<'py>(py: Python<'py>, saved: &mut [Bound<'py, PyAny>], s: Option<&Self::State>, e: &Extra) -> PyResult<()> {
        set_item(py, saved, 1, s.map(|s| (s.s, s.fickle_step, s.lastaction)))?;
        set_item(py, saved, 2, e.heading)
    }

    fn take(saved: &[Bound<'_, PyAny>]) -> PyResult<(Option<Self::State>, Extra)> {
        let s: Option<(u16, bool, Option<u8>)> = item(saved, 1)?.extract()?;
        let heading: usize = item(saved, 2)?.extract()?;
        let state = s.map(|(s, fickle_step, lastaction)| taxi::State { s, fickle_step, lastaction });
        Ok((state, Extra { heading, ..Extra::default() }))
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
    MountainCar(Rows<mountain_car::MountainCar>),
    ContinuousMountainCar(Rows<cmc::ContinuousMountainCar>),
    Acrobot(Rows<acrobot::Acrobot>),
    Pendulum(Rows<pendulum::Pendulum>),
    FrozenLake(Rows<frozen_lake::FrozenLake>),
    CliffWalking(Rows<cliff_walking::CliffWalking>),
    Taxi(Rows<taxi::Taxi>),
}

/// Runs `$body` with `$g` bound to the groups, whichever env it is.
macro_rules! each {
    ($inner:expr, $g:ident => $body:expr) => {
        match $inner {
            Inner::MountainCar($g) => $body,
            Inner::ContinuousMountainCar($g) => $body,
            Inner::Acrobot($g) => $body,
            Inner::Pendulum($g) => $body,
            Inner::FrozenLake($g) => $body,
            Inner::CliffWalking($g) => $body,
            Inner::Taxi($g) => $body,
        }
    };
}

/// [`each`] for the envs with discrete actions (`u8`); `$other` for the box ones.
macro_rules! each_discrete {
    ($inner:expr, $g:ident => $body:expr, $other:expr) => {
        match $inner {
            Inner::MountainCar($g) => $body,
            Inner::Acrobot($g) => $body,
            Inner::FrozenLake($g) => $body,
            Inner::CliffWalking($g) => $body,
            Inner::Taxi($g) => $body,
            Inner::ContinuousMountainCar(_) | Inner::Pendulum(_) => $other,
        }
    };
}

/// N sub-envs of one env core, with Gymnasium's time limit and autoreset mode.
#[pyclass(module = "fastgym._core", name = "VecCore")]
pub struct PyVecCore {
    inner: Inner,
    n: usize,
    /// The size of the Discrete action space (0 for a Box).
    n_actions: usize,
    obs_len: usize,
    layout: ObsLayout,
    /// The discrete actions of the last step (what the toy-text envs keep as `lastaction`).
    last_actions: Vec<u8>,
    /// Extras a single env core gave back on `import_` that differ from what the batch
    /// derives; dropped for a sub-env when it is next stepped or reset.
    pinned: Vec<Option<Extra>>,
    any_pinned: bool,
}

impl PyVecCore {
    /// Reads the actions as `n` integers in `0..n_actions`, naming the first bad sub-env.
    fn discrete_actions(&self, actions: &Bound<'_, PyAny>) -> PyResult<Vec<u8>> {
        let car = matches!(self.inner, Inner::MountainCar(_));
        let (values, unsigned) = action::discrete_batch(actions, self.n, self.n_actions, car)?;
        match unsigned {
            Some((itemsize, a)) if car && values.contains(&0) => self.mountain_car_unsigned(&a, itemsize, &values),
            _ => Ok(values),
        }
    }

    /// MountainCar's actions from an unsigned array `a` of `itemsize` bytes holding a zero:
    /// Gymnasium computes `action - 1` in the action's type, so a zero wraps round (the
    /// codes of `MOUNTAIN_CAR_UNSIGNED_ZERO`), with NumPy's overflow warning for each, which
    /// the same subtraction in NumPy raises here.
    fn mountain_car_unsigned(&self, a: &Bound<'_, PyAny>, itemsize: usize, values: &[u8]) -> PyResult<Vec<u8>> {
        let code = match itemsize {
            1 => MOUNTAIN_CAR_UNSIGNED_ZERO[0],
            2 => MOUNTAIN_CAR_UNSIGNED_ZERO[1],
            4 => MOUNTAIN_CAR_UNSIGNED_ZERO[2],
            _ => MOUNTAIN_CAR_UNSIGNED_ZERO[3],
        };
        // Sub-envs that reset instead of stepping (NextStep) compute nothing.
        let resets: Vec<bool> =
            each!(&self.inner, g => g.slots.iter().map(|s| g.mode == AutoresetMode::NextStep && s.ended).collect());
        for (i, _) in values.iter().enumerate().filter(|&(i, &v)| v == 0 && !resets[i]) {
            a.get_item(i)?.call_method1("__sub__", (1,))?;
        }
        Ok(values.iter().map(|&v| if v == 0 { code } else { v }).collect())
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
    /// take them (Pendulum's `(x_init, y_init)`, else `(low, high)`).
    fn reset_options(&self, bounds: Option<(f64, f64)>) -> PyResult<Options> {
        let options = Options { bounds };
        match &self.inner {
            Inner::Pendulum(g) => {
                if let Some((x, y)) = bounds {
                    // Pendulum's own reset, on a scratch generator: NumPy's refusals.
                    let mut scratch = Generator::from_seed(0);
                    g.params(0).reset(&mut scratch, x, y).map_err(|e| match e {
                        UniformError::NotFinite { .. } => PyOverflowError::new_err(e.to_string()),
                        UniformError::Negative { .. } => PyValueError::new_err(e.to_string()),
                    })?;
                }
            }
            Inner::ContinuousMountainCar(g) => {
                if let Some((low, high)) = bounds {
                    let mut scratch = Generator::from_seed(0);
                    g.params(0).reset(&mut scratch, low, high).map_err(core_error)?;
                }
            }
            _ => {}
        }
        Ok(options)
    }
}

/// The checked options of an explicit reset.
struct Options {
    bounds: Option<(f64, f64)>,
}

/// A Box action of one value, as a sub-env's single env reads the row it is given:
/// `(value, dtype)` of a float32, float64 or integer array of shape `(1,)`.
fn box_row(obj: &Bound<'_, PyAny>) -> PyResult<(f64, BoxDtype)> {
    let a = action::box_action(obj, 1)?;
    Ok((a.values[0], a.dtype))
}

/// A row as `ContinuousMountainCarCore.step` reads it: a list or tuple holding one Python
/// float or int keeps that Python type (Gymnasium's arithmetic treats it as one), anything
/// else is read as an array.
fn cmc_row(obj: &Bound<'_, PyAny>) -> PyResult<Num> {
    if let Some(n) = mc::python_number_item(obj)? {
        return Ok(n);
    }
    let (value, dtype) = box_row(obj)?;
    Ok(Num::new(value, mc::ty_of(dtype)))
}

/// Reads the actions of a batch of `Box(shape=(1,))` sub-envs: sub-env `i` gets row `i`
/// as `SyncVectorEnv` gives it to its single env, with the array's dtype (`convert` makes
/// the batch's action of a value and dtype); anything but an array goes row by row through
/// `row`, as the single env reads it. Errors name the first bad sub-env.
fn box_actions<T>(
    actions: &Bound<'_, PyAny>,
    n: usize,
    convert: impl Fn(f64, BoxDtype) -> T,
    row: impl Fn(&Bound<'_, PyAny>) -> PyResult<T>,
) -> PyResult<Vec<T>> {
    let expected = format!("expected an array of shape ({n}, 1) (one row of one value per sub-env)");
    let checked = |i: usize, v: f64, dtype: BoxDtype| -> PyResult<T> {
        if !v.is_finite() {
            return Err(InvalidAction::new_err(format!("invalid action for sub-env {i}: {v} is not a finite number")));
        }
        Ok(convert(v, dtype))
    };
    // The common case: a float32 or float64 array of shape (n, 1).
    if let Ok(a) = actions.cast::<PyArray2<f32>>() {
        if let Ok(r) = a.try_readonly() {
            let v = r.as_array();
            if v.shape() == [n, 1] {
                return v.iter().enumerate().map(|(i, &x)| checked(i, f64::from(x), BoxDtype::F32)).collect();
            }
        }
    } else if let Ok(a) = actions.cast::<PyArray2<f64>>() {
        if let Ok(r) = a.try_readonly() {
            let v = r.as_array();
            if v.shape() == [n, 1] {
                return v.iter().enumerate().map(|(i, &x)| checked(i, x, BoxDtype::F64)).collect();
            }
        }
    }
    if actions.cast::<PyUntypedArray>().is_ok() {
        let dtype = actions.getattr("dtype")?;
        let kind: String = dtype.getattr("kind")?.extract()?;
        let itemsize: usize = dtype.getattr("itemsize")?.extract()?;
        let Some(tag) = BoxDtype::of(&kind, itemsize) else {
            return Err(InvalidAction::new_err(format!(
                "invalid actions: dtype {} is not supported; {expected} of float32, float64 or an integer dtype",
                dtype.str()?
            )));
        };
        let shape: Vec<usize> = actions.getattr("shape")?.extract()?;
        if shape != [n, 1] {
            return Err(InvalidAction::new_err(format!("invalid actions: shape {shape:?}; {expected}")));
        }
        let rows: Vec<Vec<f64>> = actions.call_method0("tolist")?.extract()?;
        return rows.iter().enumerate().map(|(i, r)| checked(i, r[0], tag)).collect();
    }
    // Anything else (a list of rows, say) row by row, as SyncVectorEnv hands it over.
    let describe = || actions.repr().map(|r| r.to_string()).unwrap_or_else(|_| "?".into());
    let items: Vec<Bound<'_, PyAny>> = match actions.try_iter() {
        Ok(it) => it.collect::<PyResult<_>>()?,
        Err(_) => return Err(InvalidAction::new_err(format!("invalid actions {}: {expected}", describe()))),
    };
    if items.len() != n {
        return Err(InvalidAction::new_err(format!(
            "invalid actions: {} rows but the batch has {n} sub-envs; {expected}",
            items.len()
        )));
    }
    items
        .iter()
        .enumerate()
        .map(|(i, x)| {
            row(x).map_err(|e| {
                let msg = e.value(actions.py()).to_string();
                InvalidAction::new_err(format!("sub-env {i}: {msg}"))
            })
        })
        .collect()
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
        use ObsLayout::{Flat, Rows};
        let (inner, n_actions, obs_len, layout) = if let Ok(c) = template.cast::<PyMountainCar>() {
            (Inner::MountainCar(Batch::new(c.try_borrow()?.env, n, mode, limit)), 3, 2, Rows)
        } else if let Ok(c) = template.cast::<PyContinuousMountainCar>() {
            (Inner::ContinuousMountainCar(Batch::new(c.try_borrow()?.env, n, mode, limit)), 0, 2, Rows)
        } else if let Ok(c) = template.cast::<PyAcrobot>() {
            (Inner::Acrobot(Batch::new(c.try_borrow()?.game, n, mode, limit)), 3, acrobot::OBS_DIM, Rows)
        } else if let Ok(c) = template.cast::<PyPendulum>() {
            (Inner::Pendulum(Batch::new(c.try_borrow()?.game, n, mode, limit)), 0, pendulum::OBS_DIM, Rows)
        } else if let Ok(c) = template.cast::<PyFrozenLake>() {
            (Inner::FrozenLake(Batch::new(c.try_borrow()?.env.clone(), n, mode, limit)), 4, 1, Flat)
        } else if let Ok(c) = template.cast::<PyCliffWalking>() {
            (Inner::CliffWalking(Batch::new(c.try_borrow()?.env.clone(), n, mode, limit)), 4, 1, Flat)
        } else if let Ok(c) = template.cast::<PyTaxi>() {
            (Inner::Taxi(Batch::new(c.try_borrow()?.env.clone(), n, mode, limit)), taxi::N_ACTIONS, 1, Flat)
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
    #[pyo3(signature = (bounds=None))]
    fn check_reset(&self, bounds: Option<(f64, f64)>) -> PyResult<()> {
        self.reset_options(bounds).map(|_| ())
    }

    /// Resets the sub-envs where `mask` is true (all if None) and returns the observations.
    /// `bounds` are the start bounds of the envs that take them (Pendulum's `(x_init,
    /// y_init)`, else `(low, high)`).
    #[pyo3(signature = (mask=None, bounds=None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        mask: Option<Vec<bool>>,
        bounds: Option<(f64, f64)>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let options = self.reset_options(bounds)?;
        let m = mask.as_deref();
        let b = options.bounds;
        let r = match &mut self.inner {
            Inner::MountainCar(g) => g.reset(m, &b),
            Inner::ContinuousMountainCar(g) => g.reset(m, &b),
            Inner::Acrobot(g) => g.reset(m, &b),
            Inner::Pendulum(g) => g.reset(m, &b),
            Inner::FrozenLake(g) => g.reset(m, &()),
            Inner::CliffWalking(g) => g.reset(m, &()),
            Inner::Taxi(g) => g.reset(m, &()),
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

    /// Steps every sub-env; returns `(obs, rewards, terminated, truncated)`. Discrete envs
    /// take `n` integers; MountainCarContinuous and Pendulum an array of shape `(n, 1)`,
    /// row `i` going to sub-env `i` with the array's dtype (which decides the precision).
    fn step<'py>(&mut self, py: Python<'py>, actions: &Bound<'py, PyAny>) -> PyResult<StepArrays<'py>> {
        let n = self.n;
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
        let fresh = match &mut self.inner {
            Inner::Pendulum(g) => {
                let convert = |v: f64, dtype: BoxDtype| torque_from((v, dtype == BoxDtype::F32));
                let a = box_actions(actions, n, convert, |row| box_row(row).map(|(v, d)| convert(v, d)))?;
                run_out(py, g, &a, layout)?
            }
            Inner::ContinuousMountainCar(g) => {
                let a = box_actions(actions, n, |v, dtype| Num::new(v, mc::ty_of(dtype)), cmc_row)?;
                // What the single env refuses: a non-finite value, and one whose cost
                // overflows.
                for (i, &u) in a.iter().enumerate() {
                    if !u.value.is_finite() {
                        return Err(InvalidAction::new_err(format!(
                            "invalid action for sub-env {i}: {} is not a finite number",
                            u.value
                        )));
                    }
                    if let Err(e) = cmc::ContinuousMountainCar::action_cost(u) {
                        return Err(InvalidAction::new_err(format!("invalid action for sub-env {i}: {e}")));
                    }
                }
                run_out(py, g, &a, layout)?
            }
            _ => {
                let a = self.discrete_actions(actions)?;
                let fresh = each_discrete!(&mut self.inner, g => run_out(py, g, &a, layout)?, None);
                self.last_actions = a;
                fresh
            }
        };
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

    /// The `prob` of each sub-env's info (toy-text envs; `final_` for the final infos).
    #[pyo3(signature = (final_=false))]
    fn info_prob<'py>(&self, py: Python<'py>, final_: bool) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let v: Vec<f64> = match &self.inner {
            Inner::FrozenLake(g) => {
                if final_ {
                    g.final_infos.clone()
                } else {
                    g.infos.clone()
                }
            }
            Inner::CliffWalking(g) => {
                if final_ {
                    g.final_infos.clone()
                } else {
                    g.infos.clone()
                }
            }
            Inner::Taxi(g) => (if final_ { &g.final_infos } else { &g.infos }).iter().map(|i| i.0).collect(),
            _ => return Err(PyTypeError::new_err("this env's infos have no prob")),
        };
        Ok(PyArray1::from_vec(py, v))
    }

    /// Taxi's `action_mask` of each sub-env's info, `(n, 6)` int8.
    #[pyo3(signature = (final_=false))]
    fn info_action_mask<'py>(&self, py: Python<'py>, final_: bool) -> PyResult<Bound<'py, PyAny>> {
        let Inner::Taxi(g) = &self.inner else {
            return Err(PyTypeError::new_err("only Taxi's infos have an action_mask"));
        };
        let infos = if final_ { &g.final_infos } else { &g.infos };
        let v: Vec<i8> = infos.iter().flat_map(|i| i.1).collect();
        Ok(PyArray1::from_vec(py, v).reshape([self.n, taxi::N_ACTIONS])?.into_any())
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
