//! The generic env classes: one single env ([`Single`]) and one batch ([`Many`]) over any
//! env the core [`Described`]. Each env gets its pair of Python classes from one line of
//! [`crate::register_env!`] (in `registry.rs`): everything else — seeding and the link with
//! NumPy's generator, pickling as a named, versioned dict, parameters and state fields by
//! name, the batch's autoreset and time limit, moving a sub-env into a single env and back —
//! is written here once.

use crate::action;
use crate::errors::{to_py as core_error, InvalidAction, ResetNeeded};
use crate::rng::{from_state, seed_sequence, to_state, RngState};
use crate::slot::RngSlot;
use crate::tabular::Watch;
use crate::value;
use fastgym_core::envs::num::Ty;
use fastgym_core::envs::{ActionSpace, Described, Env, ObsSpace, RawAction, Value};
use fastgym_core::render::Canvas;
use fastgym_core::rng::{Generator, SeedSequence};
use fastgym_core::vector::{AutoresetMode, Batch, Outputs, Pool, Slot, Stop};
use fastgym_core::Error;
use numpy::ndarray::Array3;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3, PyArrayMethods};
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use std::mem::MaybeUninit;

/// The longest observation of any env (the single env's scratch buffer).
const MAX_OBS: usize = 24;

/// An observation element as Python gets it.
pub trait PyObs: numpy::Element + Copy + Default {
    fn to_object<'py>(self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>>;
}

impl PyObs for f32 {
    fn to_object<'py>(self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        Ok(self.into_pyobject(py)?.into_any())
    }
}

impl PyObs for i64 {
    fn to_object<'py>(self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        Ok(self.into_pyobject(py)?.into_any())
    }
}

/// The element of image observations ([`ObsSpace::Image`]).
impl PyObs for u8 {
    fn to_object<'py>(self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        Ok(self.into_pyobject(py)?.into_any())
    }
}

/// A canvas as a `(height, width, 3)` uint8 array, handing its buffer over without a copy.
pub fn frame_array<'py>(py: Python<'py>, canvas: Canvas) -> PyResult<Bound<'py, PyArray3<u8>>> {
    let shape = (canvas.height, canvas.width, 3);
    let array = Array3::from_shape_vec(shape, canvas.pixels)
        .map_err(|e| PyRuntimeError::new_err(format!("canvas buffer does not match its size {shape:?}: {e}")))?;
    Ok(array.into_pyarray(py))
}

/// An action of `E` read from Python as its action space takes it.
#[inline(always)]
fn read_action<E: Described>(obj: &Bound<'_, PyAny>) -> PyResult<E::Action> {
    let raw = match E::ACTIONS {
        ActionSpace::Discrete { n, .. } if E::NEGATIVE_ACTIONS => {
            RawAction::Discrete { value: action::discrete_index(obj, n)?, unsigned_bytes: None, numpy: false }
        }
        ActionSpace::Discrete { n, strict } => {
            // A toy-text env (neither strict nor indexing) looks the action up in `P[s]`.
            let (value, unsigned_bytes) =
                if strict { action::discrete_unsigned(obj, n, true)? } else { action::discrete_key(obj, n)? };
            if let (Some(_), Some(k)) = (unsigned_bytes, E::ACTION_MINUS) {
                if value < k {
                    // NumPy's wrap-round, with its warning, as Gymnasium's step computes it.
                    obj.call_method1("__sub__", (k,))?;
                }
            }
            RawAction::Discrete { value, unsigned_bytes, numpy: !obj.is_instance_of::<pyo3::types::PyInt>() }
        }
        ActionSpace::Box => RawAction::Box { value: action::box_value(obj)? },
        ActionSpace::Floats { len } => action::floats_raw(action::floats_typed(obj, len)?, len, E::FLOAT32_ACTIONS)?,
    };
    E::action(raw).map_err(core_error)
}

/// The observation of `state` as Python gets it: a float32 (or int64) array for a Box, an
/// int for a Discrete, a tuple of ints for a Tuple, a `(height, width, 3)` array for an Image.
fn obs_object<'py, E: Described>(py: Python<'py>, p: &E::Params, state: &E::State) -> PyResult<Bound<'py, PyAny>>
where
    E::Obs: PyObs,
{
    if let ObsSpace::Image { height, width } = E::OBS {
        // Written straight into a fresh array (an image is too long for the scratch buffer).
        let a = PyArray1::<E::Obs>::zeros(py, [E::OBS_LEN], false);
        // SAFETY: the array is fresh and contiguous, and no Python code has seen it yet.
        E::write_obs(p, state, unsafe { a.as_slice_mut()? });
        return Ok(a.reshape([height, width, 3])?.into_any());
    }
    let mut buf = [E::Obs::default(); MAX_OBS];
    let buf = &mut buf[..E::OBS_LEN];
    E::write_obs(p, state, buf);
    match E::OBS {
        ObsSpace::Box | ObsSpace::Image { .. } => Ok(PyArray1::from_slice(py, buf).into_any()),
        ObsSpace::Discrete => buf[0].to_object(py),
        ObsSpace::Tuple => {
            let items: Vec<Bound<'py, PyAny>> = buf.iter().map(|v| v.to_object(py)).collect::<PyResult<_>>()?;
            Ok(PyTuple::new(py, items)?.into_any())
        }
    }
}

/// The info dict of `info`, from the env's info fields: a field whose value is None is left
/// out (a key Gymnasium's env adds only on some steps, CarRacing's `lap_finished`).
fn info_dict<'py, E: Described>(py: Python<'py>, info: &E::Info) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for f in E::INFO {
        let v = (f.get)(info);
        if v != Value::None {
            d.set_item(f.name, value::to_py(py, &v)?)?;
        }
    }
    Ok(d)
}

/// The fields of `fields` over `x` as a dict.
fn fields_dict<'py, T>(
    py: Python<'py>,
    fields: &[fastgym_core::envs::Field<T>],
    x: &T,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for f in fields {
        d.set_item(f.name, value::to_py(py, &(f.get)(x))?)?;
    }
    Ok(d)
}

/// Reads the fields of `fields` named in `d` into `x`; every field must be there (`typed`:
/// numbers keep their NumPy types, see [`value::read`]).
fn read_fields<T>(
    env: &str,
    what: &str,
    fields: &[fastgym_core::envs::Field<T>],
    d: &Bound<'_, PyDict>,
    x: &mut T,
    typed: bool,
) -> PyResult<()> {
    for f in fields {
        let Some(v) = d.get_item(f.name)? else {
            return Err(PyValueError::new_err(format!("the pickled {env} has no {what} {:?}", f.name)));
        };
        (f.set)(x, &value::read(&v, typed)?).map_err(core_error)?;
    }
    Ok(())
}

/// The state field that keeps the last action (the toy-text envs'), which Gymnasium's envs
/// hand back as the object they were given.
const LAST_ACTION: &str = "lastaction";

/// Whether `E` has the state field [`LAST_ACTION`].
fn keeps_last_action<E: Described>() -> bool {
    E::STATE.iter().any(|f| f.name == LAST_ACTION)
}

/// One env: its parameters, its state (None before the first reset) and its generator.
pub struct Single<E: Described> {
    pub params: E::Params,
    pub state: Option<E::State>,
    pub slot: RngSlot,
    /// The type of the last action when it was not a Python int (`np.int64`, `float`,
    /// `np.bool_`, ...), for envs that keep it ([`LAST_ACTION`]): `lastaction` is read back
    /// in it, as Gymnasium's env keeps the object it was given.
    pub action_type: Option<Py<pyo3::types::PyType>>,
    /// What a step that draws nothing is given as its generator.
    scratch: Generator,
}

impl<E: Described> Single<E>
where
    E::Obs: PyObs,
{
    /// The env with its default parameters, then those of `params` (by name). Positional
    /// arguments are those of a pickle of version 0, whose state `__setstate__` refuses.
    pub fn new(args: &Bound<'_, PyTuple>, params: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let mut p = E::default_params();
        if let Some(kw) = params {
            for (name, v) in kw.iter() {
                let name: String = name.extract()?;
                E::set_param(&mut p, &name, &value::read(&v, E::TYPED)?).map_err(core_error)?;
            }
        }
        let _ = args;
        Ok(Single {
            params: p,
            state: None,
            slot: RngSlot::default(),
            action_type: None,
            scratch: Generator::from_seed(0),
        })
    }

    /// The pickled form: `{"version", "env", "params", "state", "rng"}`, each part a dict of
    /// named fields (the state None before the first reset, the generator None if never seeded).
    pub fn getstate<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("version", E::PICKLE_VERSION)?;
        d.set_item("env", E::NAME)?;
        d.set_item("params", fields_dict(py, E::PARAMS, &self.params)?)?;
        let state = match &self.state {
            Some(s) => fields_dict(py, E::STATE, s)?.into_any(),
            None => py.None().into_bound(py),
        };
        d.set_item("state", state)?;
        d.set_item("rng", self.slot.current(py)?.as_ref().map(to_state))?;
        if let Some(t) = &self.action_type {
            d.set_item("action_type", t.bind(py))?;
        }
        Ok(d)
    }

    /// Loads a pickled form of [`Single::getstate`]; an older one fails naming its version.
    pub fn setstate(&mut self, saved: &Bound<'_, PyAny>) -> PyResult<()> {
        let Ok(d) = saved.cast::<PyDict>() else {
            return Err(PyValueError::new_err(format!(
                "this {} was pickled by fastgym 0.1.0 or earlier (pickle format version 0, a tuple read by \
                 position), which this fastgym ({}) cannot read: it reads format version {}. \
                 Make the env again instead of loading it",
                E::NAME,
                env!("CARGO_PKG_VERSION"),
                E::PICKLE_VERSION
            )));
        };
        let version: i64 = match d.get_item("version")? {
            Some(v) => v.extract()?,
            None => return Err(PyValueError::new_err(format!("the pickled {} has no format version", E::NAME))),
        };
        if version != E::PICKLE_VERSION {
            return Err(PyValueError::new_err(format!(
                "this {} was pickled in format version {version}; this fastgym ({}) reads version {}",
                E::NAME,
                env!("CARGO_PKG_VERSION"),
                E::PICKLE_VERSION
            )));
        }
        let part = |name: &str| -> PyResult<Bound<'_, PyAny>> {
            d.get_item(name)?.ok_or_else(|| PyValueError::new_err(format!("the pickled {} has no {name:?}", E::NAME)))
        };
        let mut params = E::default_params();
        read_fields(E::NAME, "parameter", E::PARAMS, part("params")?.cast::<PyDict>()?, &mut params, E::TYPED)?;
        let state = part("state")?;
        let state = if state.is_none() {
            None
        } else {
            let mut s = E::State::default();
            read_fields(E::NAME, "state field", E::STATE, state.cast::<PyDict>()?, &mut s, E::TYPED)?;
            E::check_state(&params, &s).map_err(core_error)?;
            Some(s)
        };
        let rng: Option<RngState> = part("rng")?.extract()?;
        self.params = params;
        self.state = state;
        self.slot = RngSlot { rng: rng.map(from_state), linked: None };
        self.action_type = match d.get_item("action_type")? {
            Some(t) if !t.is_none() => Some(t.cast_into::<pyo3::types::PyType>()?.unbind()),
            _ => None,
        };
        Ok(())
    }

    pub fn param<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        value::to_py(py, &E::param(&self.params, name).map_err(core_error)?)
    }

    /// Sets parameter `name`, refused if the current state is not a state under the new
    /// parameters.
    pub fn set_param(&mut self, name: &str, v: &Bound<'_, PyAny>) -> PyResult<()> {
        let mut p = self.params.clone();
        E::set_param(&mut p, name, &value::read(v, E::TYPED)?).map_err(core_error)?;
        if let Some(s) = &self.state {
            E::check_state(&p, s).map_err(core_error)?;
        }
        self.params = p;
        Ok(())
    }

    /// Every parameter, by name.
    pub fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        fields_dict(py, E::PARAMS, &self.params)
    }

    /// The state field `name`, or None before the first reset.
    pub fn get<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        let f = fastgym_core::envs::describe::field(E::NAME, "state field", E::STATE, name).map_err(core_error)?;
        let Some(s) = &self.state else { return Ok(py.None().into_bound(py)) };
        let v = value::to_py(py, &(f.get)(s))?;
        match &self.action_type {
            // The last action in the type it was given in (`np.int64(2)`, `2.0`, `np.True_`).
            Some(t) if name == LAST_ACTION && !v.is_none() => Ok(t.bind(py).call1((v.clone(),)).unwrap_or(v)),
            _ => Ok(v),
        }
    }

    /// Sets the state field `name`. Before the first reset only the first field (the
    /// state itself) can be given, the others keeping their defaults.
    pub fn set(&mut self, name: &str, v: &Bound<'_, PyAny>) -> PyResult<()> {
        let f = fastgym_core::envs::describe::field(E::NAME, "state field", E::STATE, name).map_err(core_error)?;
        let v = value::read(v, E::TYPED)?;
        let s = match &mut self.state {
            Some(s) => s,
            None if v == Value::None => return Ok(()),
            None if E::STATE.first().is_some_and(|first| first.name == name) => self.state.insert(E::State::default()),
            None => return Err(ResetNeeded::new_err("there is no episode yet: call reset() first")),
        };
        let mut next = s.clone();
        (f.set)(&mut next, &v).map_err(core_error)?;
        E::check_state(&self.params, &next).map_err(core_error)?;
        *s = next;
        if name == LAST_ACTION {
            self.action_type = None;
        }
        Ok(())
    }

    /// Starts an episode with the reset `options` (None: the defaults) and returns
    /// `(obs, info)`. Seeds from OS entropy if never seeded.
    pub fn reset<'py>(&mut self, py: Python<'py>, options: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyTuple>> {
        let options = E::options(&value::from_py(options)?).map_err(core_error)?;
        E::check_options(&self.params, &options).map_err(core_error)?;
        if self.slot.rng.is_none() {
            self.slot.seed_from_entropy()?;
        }
        let p = &self.params;
        let previous = self.state.as_ref();
        let (s, info) = self.slot.draw(py, |rng| E::reset_after(p, previous, rng, &options))?.map_err(core_error)?;
        let obs = obs_object::<E>(py, &self.params, &s)?;
        self.state = Some(s);
        (obs, info_dict::<E>(py, &info)?).into_pyobject(py)
    }

    /// `(obs, reward, terminated, truncated, info)` after `action`.
    #[inline(always)]
    pub fn step<'py>(&mut self, py: Python<'py>, action: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyTuple>> {
        let a = read_action::<E>(action)?;
        let p = &self.params;
        let Some(s) = self.state.as_mut() else {
            return Err(ResetNeeded::new_err("cannot call step() before reset()"));
        };
        // The state steps in place; a copy of it before the step is kept only where the env
        // may warn about that step.
        let before = E::may_warn(p, s).then(|| s.clone());
        let (out, info) = if E::step_draws(p) {
            self.slot.draw(py, |rng| E::step(p, s, a, rng))?
        } else {
            E::step(p, s, a, &mut self.scratch)
        };
        if let Some(before) = before {
            let after = s.clone();
            if let Some((message, during)) = E::step_warning(p, &before, &after, out.terminated) {
                self.state = Some(during);
                py.import("gymnasium.logger")?.call_method1("warn", (message,))?;
                self.state = Some(after);
            }
        }
        let Some(s) = self.state.as_ref() else {
            return Err(ResetNeeded::new_err("cannot call step() before reset()"));
        };
        if !action.is_exact_instance_of::<pyo3::types::PyInt>() {
            if keeps_last_action::<E>() {
                self.action_type = Some(action.get_type().unbind());
            }
        } else if self.action_type.is_some() {
            self.action_type = None;
        }
        let obs = obs_object::<E>(py, &self.params, s)?;
        let reward = value::to_py(py, &E::reward_value(&self.params, &info, out.reward))?;
        (obs, reward, out.terminated, out.truncated, info_dict::<E>(py, &info)?).into_pyobject(py)
    }

    /// The current observation, or None before the first reset.
    pub fn obs<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.state.as_ref().map(|s| obs_object::<E>(py, &self.params, s)).transpose()
    }

    /// The `rgb_array` frame of the current state (None before the first reset).
    pub fn render<'py>(&mut self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyArray3<u8>>>> {
        let Some(s) = self.state.as_mut() else { return Ok(None) };
        E::rendered(&self.params, s);
        let (p, s) = (self.params.clone(), s.clone());
        let canvas = py.detach(|| E::render(&p, &s));
        frame_array(py, canvas).map(Some)
    }

    /// The frame of the render mode `mode` besides `rgb_array` (None before the first reset).
    pub fn render_mode<'py>(&self, py: Python<'py>, mode: &str) -> PyResult<Option<Bound<'py, PyArray3<u8>>>> {
        let Some(s) = self.state.as_ref() else { return Ok(None) };
        let (p, s) = (self.params.clone(), s.clone());
        let canvas = py.detach(|| E::render_mode(&p, &s, mode));
        let canvas = canvas.ok_or_else(|| PyValueError::new_err(format!("{} has no render mode {mode:?}", E::NAME)))?;
        frame_array(py, canvas).map(Some)
    }

    /// The `ansi` text of the current state.
    pub fn ansi(&self) -> PyResult<String> {
        let Some(s) = &self.state else {
            return Err(ResetNeeded::new_err("cannot render before reset()"));
        };
        E::ansi(&self.params, s).ok_or_else(|| PyValueError::new_err(format!("{} has no ansi rendering", E::NAME)))
    }

    /// The transition model (Gymnasium's `P`) as nested tuples: `P[s][a]` is a tuple of
    /// `(prob, next_state, reward, terminated)`.
    pub fn transition_model<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let model = E::model(&self.params)
            .ok_or_else(|| PyValueError::new_err(format!("{} has no transition model", E::NAME)))?;
        value::to_py(py, &model)
    }
}

// ---------------------------------------------------------------------------------------
// The batch

/// What a batch step returns: `(obs, rewards, terminated, truncated)`.
pub type StepArrays<'py> =
    (Bound<'py, PyAny>, Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<bool>>, Bound<'py, PyArray1<bool>>);

/// Gymnasium's autoreset mode of its name.
pub fn autoreset_mode(mode: &str) -> PyResult<AutoresetMode> {
    match mode {
        "next_step" => Ok(AutoresetMode::NextStep),
        "same_step" => Ok(AutoresetMode::SameStep),
        "disabled" => Ok(AutoresetMode::Disabled),
        _ => Err(PyValueError::new_err(format!(
            "unknown autoreset mode {mode:?}: expected 'next_step', 'same_step' or 'disabled'"
        ))),
    }
}

/// Runs `f` (a batch step or reset) with the interpreter lock released and a [`Watch`] as
/// its stop check, so that Ctrl-C stops a step or reset over very many sub-envs within a
/// fraction of a second with `KeyboardInterrupt` (each sub-env then stepped or untouched,
/// see [`Batch::step_until`]); a panic is turned into an exception.
pub fn watched<T: Send>(
    py: Python<'_>,
    what: &str,
    f: impl FnOnce(Stop<'_>) -> Result<T, Error> + Send,
) -> PyResult<T> {
    let watch = std::sync::Mutex::new(Watch::default());
    let stop = || watch.lock().map(|mut w| w.tick()).unwrap_or(false);
    let r = py.detach(|| std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| f(&stop))));
    match r {
        Ok(Err(Error::Interrupted)) => Err(watch
            .into_inner()
            .ok()
            .and_then(|mut w| w.take_error())
            .unwrap_or_else(|| pyo3::exceptions::PyKeyboardInterrupt::new_err("interrupted"))),
        Ok(r) => r.map_err(core_error),
        Err(_) => Err(PyRuntimeError::new_err(format!("the batch {what} panicked (a bug in fastgym)"))),
    }
}

/// Steps `b` with the interpreter lock released ([`watched`]).
pub fn run<E: Env>(py: Python<'_>, b: &mut Batch<E>, actions: &[E::Action]) -> PyResult<()>
where
    E::Params: Send,
{
    watched(py, "step", |stop| b.step_until(actions, Pool::global(), None, stop))
}

/// [`run`] into fresh arrays that the step fills itself, each part of a parallel step its
/// own rows (so no result crosses from a helper's core to be copied here); None where the
/// observation is a tuple, whose arrays are built afterwards.
pub fn run_out<'py, E: Env>(
    py: Python<'py>,
    b: &mut Batch<E>,
    actions: &[E::Action],
    layout: ObsLayout,
) -> PyResult<Option<StepArrays<'py>>>
where
    E::Obs: numpy::Element,
{
    if layout == ObsLayout::Columns {
        run(py, b, actions)?;
        return Ok(None);
    }
    let (n, l) = (b.len(), E::OBS_LEN);
    // SAFETY: the arrays are fresh, contiguous and not yet seen by Python code; the step
    // writes every element (through `MaybeUninit`) before they are returned, and a failed
    // step drops them unread.
    let (obs, rw, te, tr) = unsafe {
        (
            PyArray1::<E::Obs>::new(py, [n * l], false),
            PyArray1::<f64>::new(py, [n], false),
            PyArray1::<bool>::new(py, [n], false),
            PyArray1::<bool>::new(py, [n], false),
        )
    };
    {
        /// The uninitialised elements of a fresh array of `len` elements.
        unsafe fn uninit<'a, T: numpy::Element>(a: &Bound<'_, PyArray1<T>>, len: usize) -> &'a mut [MaybeUninit<T>] {
            std::slice::from_raw_parts_mut(a.data() as *mut MaybeUninit<T>, len)
        }
        let out = unsafe {
            Outputs {
                obs: uninit(&obs, n * l),
                rewards: uninit(&rw, n),
                terminated: uninit(&te, n),
                truncated: uninit(&tr, n),
            }
        };
        watched(py, "step", |stop| b.step_until(actions, Pool::global(), Some(out), stop))?;
    }
    let obs = match layout {
        ObsLayout::Rows => obs.reshape([n, l])?.into_any(),
        ObsLayout::Images { height, width } => obs.reshape([n, height, width, 3])?.into_any(),
        _ => obs.into_any(),
    };
    Ok(Some((obs, rw, te, tr)))
}

/// How a batch's observations are laid out for Python.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum ObsLayout {
    /// A Box: an `(n, len)` array.
    Rows,
    /// A Discrete: an `(n,)` array.
    Flat,
    /// A Tuple of Discrete: a tuple of `len` arrays of shape `(n,)`.
    Columns,
    /// An Image: an `(n, height, width, 3)` array.
    Images { height: usize, width: usize },
}

impl ObsLayout {
    pub fn of(space: ObsSpace) -> ObsLayout {
        match space {
            ObsSpace::Box => ObsLayout::Rows,
            ObsSpace::Discrete => ObsLayout::Flat,
            ObsSpace::Tuple => ObsLayout::Columns,
            ObsSpace::Image { height, width } => ObsLayout::Images { height, width },
        }
    }
}

/// For discrete actions given as a list or tuple, whether each item is a NumPy scalar rather
/// than a Python int (or bool): Gymnasium's `SyncVectorEnv` hands each sub-env its item as
/// given, and a Python int is weak in NumPy 2's promotion (MountainCar's step from a float32
/// state stays float32 with it). `None` for an array, whose items are NumPy ints.
fn numpy_items(actions: &Bound<'_, PyAny>) -> Option<Vec<bool>> {
    let numpy = |item: Bound<'_, PyAny>| !item.is_instance_of::<pyo3::types::PyInt>();
    if let Ok(list) = actions.cast::<pyo3::types::PyList>() {
        Some(list.iter().map(numpy).collect())
    } else if let Ok(tuple) = actions.cast::<PyTuple>() {
        Some(tuple.iter().map(numpy).collect())
    } else {
        None
    }
}

pub fn obs_out<'py, T: numpy::Element + Copy>(
    py: Python<'py>,
    buf: &[T],
    n: usize,
    len: usize,
    layout: ObsLayout,
) -> PyResult<Bound<'py, PyAny>> {
    match layout {
        ObsLayout::Flat => Ok(PyArray1::from_slice(py, buf).into_any()),
        ObsLayout::Rows => Ok(PyArray1::from_slice(py, buf).reshape([n, len])?.into_any()),
        ObsLayout::Images { height, width } => {
            Ok(PyArray1::from_slice(py, buf).reshape([n, height, width, 3])?.into_any())
        }
        ObsLayout::Columns => {
            let columns: Vec<Bound<'py, PyArray1<T>>> =
                (0..len).map(|k| PyArray1::from_iter(py, buf.chunks_exact(len).map(|row| row[k]))).collect();
            Ok(PyTuple::new(py, columns)?.into_any())
        }
    }
}

/// Seeds the rows of `rngs` where `mask` is true: `seeds[i]` is a seed's little-endian
/// bytes, or None to keep the generator (seeding one that has none from OS entropy).
/// Returns, for each row, the OS entropy it was seeded from, if it was.
pub fn seed_rows(
    rngs: &mut [Option<Generator>],
    seeds: &[Option<Vec<u8>>],
    mask: Option<&[bool]>,
) -> PyResult<Vec<Option<u128>>> {
    let n = rngs.len();
    if seeds.len() != n || mask.is_some_and(|m| m.len() != n) {
        let got = seeds.len();
        return Err(PyValueError::new_err(format!("{got} seeds (and a mask of the same length) for {n} sub-envs")));
    }
    let mut entropy = vec![None; n];
    for (i, seed) in seeds.iter().enumerate() {
        if mask.is_some_and(|m| !m[i]) {
            continue;
        }
        let slot = &mut rngs[i];
        match seed {
            Some(bytes) => *slot = Some(Generator::from_seed_sequence(&seed_sequence(bytes, &[]))),
            None if slot.is_none() => {
                let (seq, e) =
                    SeedSequence::from_os_entropy().map_err(|e| PyOSError::new_err(format!("no OS entropy: {e}")))?;
                *slot = Some(Generator::from_seed_sequence(&seq));
                entropy[i] = Some(e);
            }
            None => {}
        }
    }
    Ok(entropy)
}

/// N sub-envs of one env, with Gymnasium's time limit and autoreset mode.
pub struct Many<E: Described> {
    pub batch: Batch<E>,
    /// The actions of the last step, for envs that keep the last action: a sub-env moved
    /// into a single env gets its `lastaction` in the type `SyncVectorEnv` would have given
    /// it (the type of `actions[i]`, `np.int64` for an int64 array).
    last_actions: Option<Py<PyAny>>,
    /// The last action's type of the sub-envs taken back from single envs since the last
    /// step (one stepped through `call("step", a)` keeps the type of its `a`).
    action_types: std::collections::HashMap<usize, Option<Py<pyo3::types::PyType>>>,
}

impl<E: Described> Many<E>
where
    E::Obs: PyObs,
{
    /// `n` copies of `template`'s parameters.
    pub fn new(template: &Single<E>, n: usize, mode: &str, max_episode_steps: Option<u64>) -> PyResult<Self> {
        if n == 0 {
            return Err(PyValueError::new_err("num_envs must be at least 1"));
        }
        let batch = Batch::new(template.params.clone(), n, autoreset_mode(mode)?, max_episode_steps);
        Ok(Many { batch, last_actions: None, action_types: std::collections::HashMap::new() })
    }

    pub fn seed(&mut self, seeds: Vec<Option<Vec<u8>>>, mask: Option<Vec<bool>>) -> PyResult<Vec<Option<u128>>> {
        seed_rows(&mut self.batch.rngs, &seeds, mask.as_deref())
    }

    fn options(&self, options: &Bound<'_, PyAny>) -> PyResult<E::Options> {
        let o = E::options(&value::from_py(options)?).map_err(core_error)?;
        for p in self.batch.all_params() {
            E::check_options(p, &o).map_err(core_error)?;
        }
        Ok(o)
    }

    /// Checks the options of an explicit reset as `reset` would, changing nothing.
    pub fn check_reset(&self, options: &Bound<'_, PyAny>) -> PyResult<()> {
        self.options(options).map(|_| ())
    }

    pub fn reset<'py>(
        &mut self,
        py: Python<'py>,
        mask: Option<Vec<bool>>,
        options: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let o = self.options(options)?;
        let batch = &mut self.batch;
        watched(py, "reset", |stop| batch.reset_until(mask.as_deref(), &o, stop))?;
        self.obs(py, false)
    }

    pub fn step<'py>(&mut self, py: Python<'py>, actions: &Bound<'py, PyAny>) -> PyResult<StepArrays<'py>> {
        let n = self.batch.len();
        let a: Vec<E::Action> = match E::ACTIONS {
            ActionSpace::Discrete { n: k, strict } => {
                let (values, unsigned) = if E::NEGATIVE_ACTIONS {
                    action::index_batch(actions, n, k)?
                } else if strict {
                    action::discrete_batch(actions, n, k, true)?
                } else {
                    action::key_batch(actions, n, k)?
                };
                if let (Some((_, array)), Some(minus)) = (&unsigned, E::ACTION_MINUS) {
                    self.unsigned_arithmetic(array, &values, minus)?;
                }
                let unsigned_bytes = unsigned.map(|(size, _)| size as u8);
                let numpy = numpy_items(actions);
                values
                    .iter()
                    .enumerate()
                    .map(|(i, &value)| {
                        let numpy = numpy.as_ref().is_none_or(|items| items.get(i).copied().unwrap_or(true));
                        E::action(RawAction::Discrete { value: usize::from(value), unsigned_bytes, numpy })
                    })
                    .collect::<Result<_, Error>>()
                    .map_err(|e| InvalidAction::new_err(e.to_string()))?
            }
            // Every sub-env's action is read and checked before any sub-env is stepped.
            ActionSpace::Floats { len } => action::floats_batch(actions, n, len)?
                .into_iter()
                .enumerate()
                .map(|(i, typed)| {
                    let raw = action::floats_raw(typed, len, E::FLOAT32_ACTIONS)
                        .map_err(|e| InvalidAction::new_err(format!("sub-env {i}: {}", e.value(actions.py()))))?;
                    E::action(raw).map_err(|e| InvalidAction::new_err(format!("invalid action for sub-env {i}: {e}")))
                })
                .collect::<PyResult<_>>()?,
            ActionSpace::Box => action::box_batch(actions, n)?
                .into_iter()
                .enumerate()
                .map(|(i, value)| {
                    E::action(RawAction::Box { value })
                        .map_err(|e| InvalidAction::new_err(format!("invalid action for sub-env {i}: {e}")))
                })
                .collect::<PyResult<_>>()?,
        };
        let layout = ObsLayout::of(E::OBS);
        let stepped = run_out(py, &mut self.batch, &a, layout)?;
        if keeps_last_action::<E>() {
            self.last_actions = Some(actions.clone().unbind());
            self.action_types.clear();
        }
        if let Some(arrays) = stepped {
            return Ok(arrays);
        }
        let b = &self.batch;
        Ok((
            self.obs(py, false)?,
            PyArray1::from_slice(py, &b.rewards),
            PyArray1::from_slice(py, &b.terminated),
            PyArray1::from_slice(py, &b.truncated),
        ))
    }

    /// For an unsigned action array: `array[i] - minus` in NumPy for each sub-env that steps
    /// with an action below `minus` ([`Described::ACTION_MINUS`]), so that NumPy warns of
    /// the wrap-round as Gymnasium's sub-envs make it warn (those that reset instead of
    /// stepping, NextStep, compute nothing).
    fn unsigned_arithmetic(&self, array: &Bound<'_, PyAny>, values: &[u8], minus: usize) -> PyResult<()> {
        let b = &self.batch;
        for (i, &v) in values.iter().enumerate() {
            let resets = b.mode == AutoresetMode::NextStep && b.slots[i].ended;
            if usize::from(v) < minus && !resets {
                array.get_item(i)?.call_method1("__sub__", (minus,))?;
            }
        }
        Ok(())
    }

    pub fn obs<'py>(&self, py: Python<'py>, final_: bool) -> PyResult<Bound<'py, PyAny>> {
        let b = &self.batch;
        if final_ && b.mode != AutoresetMode::SameStep {
            return Err(PyValueError::new_err("final observations are kept only with autoreset SameStep"));
        }
        let buf = if final_ { &b.final_obs } else { &b.obs };
        obs_out(py, buf, b.len(), E::OBS_LEN, ObsLayout::of(E::OBS))
    }

    /// Whether each sub-env ended on its last step.
    pub fn ended<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        PyArray1::from_iter(py, self.batch.slots.iter().map(|s| s.ended))
    }

    /// The numeric state field `name` of every sub-env as one float64 array of shape
    /// `(field size, n)`, column `i` sub-env `i`'s (as Gymnasium's `CartPoleVectorEnv` holds
    /// its `state`); None if a sub-env has not been reset.
    pub fn field_columns<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Option<Bound<'py, PyArray2<f64>>>> {
        let f = fastgym_core::envs::describe::field(E::NAME, "state field", E::STATE, name).map_err(core_error)?;
        let b = &self.batch;
        let n = b.len();
        let mut columns: Vec<f64> = Vec::new();
        let mut size = 0;
        for i in 0..n {
            let Some(s) = b.state(i) else { return Ok(None) };
            let v = (f.get)(s);
            let items = match &v {
                Value::List(items) => items.as_slice(),
                one => std::slice::from_ref(one),
            };
            if i == 0 {
                size = items.len();
                columns = vec![0.0; size * n];
            } else if items.len() != size {
                return Err(PyValueError::new_err(format!("state field {name} has no fixed size")));
            }
            for (j, item) in items.iter().enumerate() {
                columns[j * n + i] = item.to_f64(name).map_err(core_error)?;
            }
        }
        let array = numpy::ndarray::Array2::from_shape_vec((size, n), columns)
            .map_err(|e| PyRuntimeError::new_err(format!("state field {name}: {e}")))?;
        Ok(Some(array.into_pyarray(py)))
    }

    /// The infos of the sub-envs where `sel` is true, as Gymnasium's `SyncVectorEnv` gathers
    /// them (`final_`: the final infos): for each info field an array whose type is that of
    /// the first such sub-env's value (an int, a float, a bool, an int8 array; an object
    /// array for others), zero where `sel` is false and each value cast to it as NumPy
    /// casts it, and the mask `_<name>`.
    pub fn sync_infos<'py>(&self, py: Python<'py>, final_: bool, sel: &[bool]) -> PyResult<Bound<'py, PyDict>> {
        let b = &self.batch;
        let infos = if final_ { &b.final_infos } else { &b.infos };
        let n = infos.len();
        if sel.len() != n {
            return Err(PyValueError::new_err(format!("a mask of {} for {n} sub-envs", sel.len())));
        }
        let d = PyDict::new(py);
        for f in E::INFO {
            // The sub-envs whose info has the key (a None value is a key left out).
            let on: Vec<usize> = (0..n).filter(|&k| sel[k] && (f.get)(&infos[k]) != Value::None).collect();
            let Some(&first) = on.first() else { continue };
            let array = match (f.get)(&infos[first]) {
                Value::Int(_) => {
                    let mut out = vec![0i64; n];
                    for &k in &on {
                        out[k] = match (f.get)(&infos[k]) {
                            Value::Int(v) => v,
                            Value::Float(v) => v as i64,
                            Value::Bool(v) => i64::from(v),
                            _ => 0,
                        };
                    }
                    PyArray1::from_vec(py, out).into_any()
                }
                Value::Float(_) => {
                    let mut out = vec![0f64; n];
                    for &k in &on {
                        out[k] = (f.get)(&infos[k]).to_f64(f.name).unwrap_or(0.0);
                    }
                    PyArray1::from_vec(py, out).into_any()
                }
                Value::Bool(_) => {
                    let mut out = vec![false; n];
                    for &k in &on {
                        out[k] = (f.get)(&infos[k]).to_bool(f.name).unwrap_or(true);
                    }
                    PyArray1::from_vec(py, out).into_any()
                }
                // A NumPy scalar (FrozenLake's float32 `prob`): an array of its dtype.
                Value::Typed(num) => {
                    let mut out = vec![0f64; n];
                    for &k in &on {
                        out[k] = (f.get)(&infos[k]).to_f64(f.name).unwrap_or(0.0);
                    }
                    let dtype = match num.ty {
                        Ty::F16 => "float16",
                        Ty::F32 => "float32",
                        Ty::Int | Ty::PyInt => "int64",
                        Ty::F64 | Ty::PyFloat => "float64",
                    };
                    PyArray1::from_vec(py, out).into_any().call_method1("astype", (dtype,))?
                }
                Value::Int8s { len, .. } => {
                    let len = usize::from(len);
                    let mut out = vec![0i8; n * len];
                    for &k in &on {
                        if let Value::Int8s { len: l, items } = (f.get)(&infos[k]) {
                            let l = usize::from(l).min(len);
                            out[k * len..k * len + l].copy_from_slice(&items[..l]);
                        }
                    }
                    PyArray1::from_vec(py, out).reshape([n, len])?.into_any()
                }
                _ => {
                    let out = py.import("numpy")?.call_method1("full", (n, py.None(), "object"))?;
                    for &k in &on {
                        out.set_item(k, value::to_py(py, &(f.get)(&infos[k]))?)?;
                    }
                    out
                }
            };
            d.set_item(f.name, array)?;
            let mut mask = vec![false; n];
            for &k in &on {
                mask[k] = true;
            }
            d.set_item(format!("_{}", f.name), PyArray1::from_vec(py, mask))?;
        }
        Ok(d)
    }

    /// Each info field's values, one per sub-env (`final_`: of the final infos), by name.
    pub fn infos<'py>(&self, py: Python<'py>, final_: bool) -> PyResult<Bound<'py, PyDict>> {
        let b = &self.batch;
        let infos = if final_ { &b.final_infos } else { &b.infos };
        let d = PyDict::new(py);
        for f in E::INFO {
            let column: Vec<Bound<'py, PyAny>> =
                infos.iter().map(|i| value::to_py(py, &(f.get)(i))).collect::<PyResult<_>>()?;
            d.set_item(f.name, column)?;
        }
        Ok(d)
    }

    pub fn rng_state(&self, i: usize) -> PyResult<Option<RngState>> {
        let n = self.batch.len();
        let rng = self.batch.rngs.get(i).ok_or_else(|| PyValueError::new_err(format!("sub-env {i} of {n}")))?;
        Ok(rng.as_ref().map(to_state))
    }

    /// The `rgb_array` frame of every sub-env, with its own parameters (None before its
    /// first reset).
    pub fn frames<'py>(&mut self, py: Python<'py>) -> PyResult<Vec<Option<Bound<'py, PyArray3<u8>>>>> {
        let b = &mut self.batch;
        (0..b.len())
            .map(|i| {
                if b.state(i).is_none() {
                    return Ok(None);
                }
                let p = b.params(i).clone();
                E::rendered(&p, &mut b.states[i]);
                let s = b.states[i].clone();
                let canvas = py.detach(|| E::render(&p, &s));
                frame_array(py, canvas).map(Some)
            })
            .collect()
    }

    /// Puts sub-env `i` into `single`: its parameters, state and generator. Returns its
    /// `(started, elapsed steps)`.
    pub fn export_one(&self, py: Python<'_>, i: usize, single: &mut Single<E>) -> (bool, u64) {
        let b = &self.batch;
        let slot = b.slots[i];
        single.params = b.params(i).clone();
        single.state = slot.has_state.then(|| b.states[i].clone());
        single.slot = RngSlot { rng: b.rngs[i], linked: None };
        single.action_type = match self.action_types.get(&i) {
            Some(t) => t.as_ref().map(|t| t.clone_ref(py)),
            None => self.last_type(py, i),
        };
        (slot.started, slot.elapsed)
    }

    /// The type `SyncVectorEnv` would have handed sub-env `i` in the last step (None for a
    /// Python int).
    fn last_type(&self, py: Python<'_>, i: usize) -> Option<Py<pyo3::types::PyType>> {
        self.last_actions.as_ref().and_then(|a| {
            let item = a.bind(py).get_item(i).ok()?;
            (!item.is_exact_instance_of::<pyo3::types::PyInt>()).then(|| item.get_type().unbind())
        })
    }

    /// Takes sub-env `i` back from `single` (see [`Many::export_one`]), `started` saying
    /// whether it has been reset (its `OrderEnforcing`) and `elapsed` its steps since (its
    /// `TimeLimit`).
    pub fn import_one(
        &mut self,
        py: Python<'_>,
        i: usize,
        single: &mut Single<E>,
        started: bool,
        elapsed: u64,
    ) -> PyResult<()> {
        let rng = single.slot.current(py)?;
        if keeps_last_action::<E>() {
            self.action_types.insert(i, single.action_type.as_ref().map(|t| t.clone_ref(py)));
        }
        let old = self.batch.slots[i];
        let now = started && single.state.is_some() && rng.is_some();
        let slot = Slot { started: now, ended: old.ended && now, elapsed, has_state: single.state.is_some() };
        if *self.batch.params(i) != single.params {
            self.batch.set_params(i, single.params.clone());
        }
        self.batch.put(i, slot, rng, single.state.clone());
        Ok(())
    }
}

/// A generic core's `step` as the chain of `fastgym.make`'s wrappers calls it without going
/// through Python: for an env whose `step` is its core's own bound method (as
/// `CoreEnv._bind_step` binds it), calling the core directly does exactly what the Python
/// call would, minus the method call and its argument parsing.
pub struct DirectStep {
    /// The core class (its type object's address).
    class: usize,
    /// The C function of the class's `step` (its address), as a bound method carries it.
    function: usize,
    step: for<'py> fn(&Bound<'py, PyAny>, &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>>,
}

static DIRECT_STEPS: pyo3::sync::PyOnceLock<Vec<DirectStep>> = pyo3::sync::PyOnceLock::new();

impl DirectStep {
    /// The entry of core class `T`: `make` builds a core to read its `step`'s C function.
    pub fn of<T: pyo3::PyClass + Into<pyo3::PyClassInitializer<T>>>(
        py: Python<'_>,
        make: impl FnOnce() -> PyResult<T>,
        step: for<'py> fn(&Bound<'py, PyAny>, &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>>,
    ) -> PyResult<DirectStep> {
        let core = Bound::new(py, make()?)?;
        let method = core.as_any().getattr(pyo3::intern!(py, "step"))?;
        // SAFETY: `method` is a live object; the two calls only read it (and check its type).
        let function = unsafe {
            if pyo3::ffi::PyCFunction_Check(method.as_ptr()) == 0 {
                return Err(PyRuntimeError::new_err("a core's step is not a built-in method"));
            }
            pyo3::ffi::PyCFunction_GetFunction(method.as_ptr()).map_or(0, |f| f as usize)
        };
        Ok(DirectStep { class: py.get_type::<T>().as_type_ptr() as usize, function, step })
    }

    /// Records the entries of every core class (once, when the module is made).
    pub fn register(py: Python<'_>, entries: Vec<DirectStep>) {
        let _ = DIRECT_STEPS.set(py, entries);
    }
}

/// `step(action)` called on the core directly if `step` is a generic core's own bound
/// `step` method; None for anything else (which the caller calls as Python would).
#[inline]
pub fn step_direct<'py>(step: &Bound<'py, PyAny>, action: &Bound<'py, PyAny>) -> Option<PyResult<Bound<'py, PyAny>>> {
    let py = step.py();
    let entries = DIRECT_STEPS.get(py)?;
    // SAFETY: `step` is a live object; the checks only read it, and `core` is its `__self__`
    // (a borrowed reference that `step` keeps alive while it is used here).
    unsafe {
        let f = step.as_ptr();
        if pyo3::ffi::PyCFunction_Check(f) == 0 {
            return None;
        }
        let function = pyo3::ffi::PyCFunction_GetFunction(f).map_or(0, |f| f as usize);
        let core = pyo3::ffi::PyCFunction_GetSelf(f);
        if core.is_null() {
            return None;
        }
        let class = pyo3::ffi::Py_TYPE(core) as usize;
        let entry = entries.iter().find(|e| e.class == class && e.function == function)?;
        let core = Bound::from_borrowed_ptr(py, core);
        Some((entry.step)(&core, action))
    }
}

/// Checks the lengths of the arguments of `export` and `import_`.
pub fn check_lengths(n: usize, cores: usize, started: Option<(usize, usize)>) -> PyResult<()> {
    match started {
        None if cores != n => Err(PyValueError::new_err(format!("{cores} cores for {n} sub-envs"))),
        Some((s, e)) if cores != n || s != n || e != n => {
            Err(PyValueError::new_err(format!("{cores} cores, {s} started flags and {e} step counts for {n} sub-envs")))
        }
        _ => Ok(()),
    }
}

/// The Python classes of one env: `$single` (named `$name` in Python) over [`Single`] and
/// `$many` (named `$batch_name`) over [`Many`]. One line per env in `registry.rs`.
#[macro_export]
macro_rules! register_env {
    ($env:ty, $single:ident, $name:literal, $many:ident, $batch_name:literal) => {
        #[pyo3::pyclass(module = "fastgym._core", name = $name)]
        pub struct $single(pub $crate::env::Single<$env>);

        #[pyo3::pymethods]
        impl $single {
            #[new]
            #[pyo3(signature = (*args, **params))]
            fn new(
                args: &pyo3::Bound<'_, pyo3::types::PyTuple>,
                params: Option<&pyo3::Bound<'_, pyo3::types::PyDict>>,
            ) -> pyo3::PyResult<Self> {
                $crate::env::Single::new(args, params).map(Self)
            }

            fn __getnewargs__<'py>(&self, py: pyo3::Python<'py>) -> pyo3::Bound<'py, pyo3::types::PyTuple> {
                pyo3::types::PyTuple::empty(py)
            }

            fn __getstate__<'py>(
                &mut self,
                py: pyo3::Python<'py>,
            ) -> pyo3::PyResult<pyo3::Bound<'py, pyo3::types::PyDict>> {
                self.0.getstate(py)
            }

            fn __setstate__(&mut self, state: &pyo3::Bound<'_, pyo3::PyAny>) -> pyo3::PyResult<()> {
                self.0.setstate(state)
            }

            /// The parameter `name` (one of Gymnasium's attribute names).
            fn param<'py>(&self, py: pyo3::Python<'py>, name: &str) -> pyo3::PyResult<pyo3::Bound<'py, pyo3::PyAny>> {
                self.0.param(py, name)
            }

            /// Sets the parameter `name`; derived ones are not recomputed, as in Gymnasium.
            fn set_param(&mut self, name: &str, value: &pyo3::Bound<'_, pyo3::PyAny>) -> pyo3::PyResult<()> {
                self.0.set_param(name, value)
            }

            /// Every parameter by name.
            fn params<'py>(&self, py: pyo3::Python<'py>) -> pyo3::PyResult<pyo3::Bound<'py, pyo3::types::PyDict>> {
                self.0.params(py)
            }

            /// The names of the state fields, of the parameters and of the info fields.
            #[classattr]
            fn state_fields() -> Vec<&'static str> {
                <$env as fastgym_core::envs::Described>::STATE.iter().map(|f| f.name).collect()
            }

            #[classattr]
            fn param_names() -> Vec<&'static str> {
                <$env as fastgym_core::envs::Described>::PARAMS.iter().map(|f| f.name).collect()
            }

            #[classattr]
            fn info_fields() -> Vec<&'static str> {
                <$env as fastgym_core::envs::Described>::INFO.iter().map(|f| f.name).collect()
            }

            /// Whether parameters and state keep the NumPy types of the numbers given.
            #[classattr]
            fn typed() -> bool {
                <$env as fastgym_core::envs::Described>::TYPED
            }

            /// The state field `name` (None before the first reset).
            fn get<'py>(&self, py: pyo3::Python<'py>, name: &str) -> pyo3::PyResult<pyo3::Bound<'py, pyo3::PyAny>> {
                self.0.get(py, name)
            }

            /// Sets the state field `name`.
            fn set(&mut self, name: &str, value: &pyo3::Bound<'_, pyo3::PyAny>) -> pyo3::PyResult<()> {
                self.0.set(name, value)
            }

            /// Starts an episode (`options` None: the defaults); returns `(obs, info)`.
            #[pyo3(signature = (options=None))]
            fn reset<'py>(
                &mut self,
                py: pyo3::Python<'py>,
                options: Option<&pyo3::Bound<'py, pyo3::PyAny>>,
            ) -> pyo3::PyResult<pyo3::Bound<'py, pyo3::types::PyTuple>> {
                let none = py.None().into_bound(py);
                self.0.reset(py, options.unwrap_or(&none))
            }

            /// `(obs, reward, terminated, truncated, info)` after `action`.
            pub(crate) fn step<'py>(
                &mut self,
                py: pyo3::Python<'py>,
                action: &pyo3::Bound<'py, pyo3::PyAny>,
            ) -> pyo3::PyResult<pyo3::Bound<'py, pyo3::types::PyTuple>> {
                self.0.step(py, action)
            }

            /// The current observation, or None before the first reset.
            fn obs<'py>(&self, py: pyo3::Python<'py>) -> pyo3::PyResult<Option<pyo3::Bound<'py, pyo3::PyAny>>> {
                self.0.obs(py)
            }

            /// The `rgb_array` frame of the current state (None before the first reset).
            fn render<'py>(
                &mut self,
                py: pyo3::Python<'py>,
            ) -> pyo3::PyResult<Option<pyo3::Bound<'py, numpy::PyArray3<u8>>>> {
                self.0.render(py)
            }

            /// The frame of the render mode `mode` besides `rgb_array` (CarRacing's
            /// `state_pixels`), None before the first reset.
            fn render_mode<'py>(
                &self,
                py: pyo3::Python<'py>,
                mode: &str,
            ) -> pyo3::PyResult<Option<pyo3::Bound<'py, numpy::PyArray3<u8>>>> {
                self.0.render_mode(py, mode)
            }

            /// The `ansi` text of the current state.
            fn ansi(&self) -> pyo3::PyResult<String> {
                self.0.ansi()
            }

            /// The transition model, Gymnasium's `P`, as nested tuples.
            fn transition_model<'py>(&self, py: pyo3::Python<'py>) -> pyo3::PyResult<pyo3::Bound<'py, pyo3::PyAny>> {
                self.0.transition_model(py)
            }

            /// A batch of `n` copies of this env's parameters (see the batch class).
            #[pyo3(signature = (n, mode, max_episode_steps=None))]
            fn batch(&self, n: usize, mode: &str, max_episode_steps: Option<u64>) -> pyo3::PyResult<$many> {
                $crate::env::Many::new(&self.0, n, mode, max_episode_steps).map($many)
            }
        }

        $crate::rng_slot_methods!($single, 0);

        impl $single {
            /// The entry of this class for [`crate::env::step_direct`].
            pub fn direct_step(py: pyo3::Python<'_>) -> pyo3::PyResult<$crate::env::DirectStep> {
                $crate::env::DirectStep::of::<$single>(
                    py,
                    || Ok($single($crate::env::Single::new(&pyo3::types::PyTuple::empty(py), None)?)),
                    |core, action| {
                        let core = core.cast::<$single>()?;
                        Ok(core.try_borrow_mut()?.0.step(core.py(), action)?.into_any())
                    },
                )
            }
        }

        #[pyo3::pyclass(module = "fastgym._core", name = $batch_name)]
        pub struct $many(pub $crate::env::Many<$env>);

        #[pyo3::pymethods]
        impl $many {
            #[getter]
            fn num_envs(&self) -> usize {
                self.0.batch.len()
            }

            #[classattr]
            fn info_fields() -> Vec<&'static str> {
                <$env as fastgym_core::envs::Described>::INFO.iter().map(|f| f.name).collect()
            }

            /// Seeds the sub-envs where `mask` is true: `seeds[i]` a seed's little-endian
            /// bytes, or None to keep the generator (seeding from OS entropy if there is
            /// none). Returns the OS entropy each sub-env was seeded from, if it was.
            #[pyo3(signature = (seeds, mask=None))]
            fn seed(
                &mut self,
                seeds: Vec<Option<Vec<u8>>>,
                mask: Option<Vec<bool>>,
            ) -> pyo3::PyResult<Vec<Option<u128>>> {
                self.0.seed(seeds, mask)
            }

            /// Checks the options of an explicit reset as `reset` would, changing nothing.
            #[pyo3(signature = (options=None))]
            fn check_reset(
                &self,
                py: pyo3::Python<'_>,
                options: Option<&pyo3::Bound<'_, pyo3::PyAny>>,
            ) -> pyo3::PyResult<()> {
                let none = py.None().into_bound(py);
                self.0.check_reset(options.unwrap_or(&none))
            }

            /// Resets the sub-envs where `mask` is true (all if None) with the reset
            /// `options` (None: the defaults) and returns the observations.
            #[pyo3(signature = (mask=None, options=None))]
            fn reset<'py>(
                &mut self,
                py: pyo3::Python<'py>,
                mask: Option<Vec<bool>>,
                options: Option<&pyo3::Bound<'py, pyo3::PyAny>>,
            ) -> pyo3::PyResult<pyo3::Bound<'py, pyo3::PyAny>> {
                let none = py.None().into_bound(py);
                self.0.reset(py, mask, options.unwrap_or(&none))
            }

            /// Steps every sub-env; returns `(obs, rewards, terminated, truncated)`.
            fn step<'py>(
                &mut self,
                py: pyo3::Python<'py>,
                actions: &pyo3::Bound<'py, pyo3::PyAny>,
            ) -> pyo3::PyResult<$crate::env::StepArrays<'py>> {
                self.0.step(py, actions)
            }

            /// The final observations of the last step (SameStep; rows where an episode ended).
            fn final_obs<'py>(&self, py: pyo3::Python<'py>) -> pyo3::PyResult<pyo3::Bound<'py, pyo3::PyAny>> {
                self.0.obs(py, true)
            }

            /// Whether each sub-env's info came from a reset rather than a step.
            fn info_from_reset<'py>(&self, py: pyo3::Python<'py>) -> pyo3::Bound<'py, numpy::PyArray1<bool>> {
                numpy::PyArray1::from_slice(py, &self.0.batch.info_from_reset)
            }

            /// Whether each sub-env ended on its last step (NextStep: it resets on the
            /// next; Disabled: it must be reset before it is stepped).
            fn ended<'py>(&self, py: pyo3::Python<'py>) -> pyo3::Bound<'py, numpy::PyArray1<bool>> {
                self.0.ended(py)
            }

            /// The numeric state field `name` of every sub-env, one column each (None
            /// before every sub-env has been reset).
            fn field_columns<'py>(
                &self,
                py: pyo3::Python<'py>,
                name: &str,
            ) -> pyo3::PyResult<Option<pyo3::Bound<'py, numpy::PyArray2<f64>>>> {
                self.0.field_columns(py, name)
            }

            /// Each info field's values, one per sub-env, by name (`final_`: the final infos).
            #[pyo3(signature = (final_=false))]
            fn infos<'py>(
                &self,
                py: pyo3::Python<'py>,
                final_: bool,
            ) -> pyo3::PyResult<pyo3::Bound<'py, pyo3::types::PyDict>> {
                self.0.infos(py, final_)
            }

            /// The infos of the sub-envs where `sel` is true as `SyncVectorEnv` gathers
            /// them: each field's array and its mask `_<name>` (`final_`: the final infos).
            #[pyo3(signature = (sel=None, final_=false))]
            fn sync_infos<'py>(
                &self,
                py: pyo3::Python<'py>,
                sel: Option<numpy::PyReadonlyArray1<'py, bool>>,
                final_: bool,
            ) -> pyo3::PyResult<pyo3::Bound<'py, pyo3::types::PyDict>> {
                match sel {
                    Some(sel) => self.0.sync_infos(py, final_, &sel.as_array().to_vec()),
                    None => self.0.sync_infos(py, final_, &vec![true; self.0.batch.len()]),
                }
            }

            /// The generator state of sub-env `i`.
            fn rng_state(&self, i: usize) -> pyo3::PyResult<Option<$crate::rng::RngState>> {
                self.0.rng_state(i)
            }

            /// How many distinct sets of parameters the sub-envs have.
            #[getter]
            fn num_groups(&self) -> usize {
                self.0.batch.distinct_params()
            }

            /// The `rgb_array` frame of every sub-env (None before its first reset).
            fn frames<'py>(
                &mut self,
                py: pyo3::Python<'py>,
            ) -> pyo3::PyResult<Vec<Option<pyo3::Bound<'py, numpy::PyArray3<u8>>>>> {
                self.0.frames(py)
            }

            /// Puts each sub-env `i` into the single env core `cores[i]`: its parameters,
            /// state and generator. Returns each sub-env's `(started, elapsed steps)`.
            fn export(
                &self,
                py: pyo3::Python<'_>,
                cores: Vec<pyo3::PyRefMut<'_, $single>>,
            ) -> pyo3::PyResult<Vec<(bool, u64)>> {
                $crate::env::check_lengths(self.0.batch.len(), cores.len(), None)?;
                Ok(cores.into_iter().enumerate().map(|(i, mut c)| self.0.export_one(py, i, &mut c.0)).collect())
            }

            /// Takes each sub-env `i` back from `cores[i]` (see `export`), `started[i]`
            /// saying whether it has been reset and `elapsed[i]` its steps since.
            fn import_(
                &mut self,
                py: pyo3::Python<'_>,
                cores: Vec<pyo3::PyRefMut<'_, $single>>,
                started: Vec<bool>,
                elapsed: Vec<u64>,
            ) -> pyo3::PyResult<()> {
                let n = self.0.batch.len();
                $crate::env::check_lengths(n, cores.len(), Some((started.len(), elapsed.len())))?;
                for (i, mut c) in cores.into_iter().enumerate() {
                    self.0.import_one(py, i, &mut c.0, started[i], elapsed[i])?;
                }
                Ok(())
            }
        }
    };
}
