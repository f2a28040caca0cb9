//! The step of the wrappers `fastgym.make` puts on an env, in one call for the whole chain.
//!
//! `gymnasium.make` wraps an env in `PassiveEnvChecker`, `OrderEnforcing` and `TimeLimit`,
//! each a Python method call per step, several times the cost of a fastgym env's own step.
//! `fastgym.wrappers` defines those three as classes built on the three bases here
//! (`class TimeLimit(_core.TimeLimitStep, gymnasium.wrappers.TimeLimit)`). Each base holds
//! the attributes its wrapper's step reads (`_elapsed_steps`/`_max_episode_steps`,
//! `_has_reset`, or `checked_step`/`checked_data_reuse`), which Gymnasium's own code reads
//! and writes as usual, and gives the class a `step` that does what Gymnasium's steps of
//! that wrapper and of the fastgym wrappers right below it would do, in Rust, and then
//! calls the `step` of whatever lies below them as Python would (`env.step(action)`: the
//! env's core, a Python step, one a user assigned).
//!
//! Nothing is cached between calls: each call walks the chain as it is then, following
//! each wrapper's `env` in its instance dict. A wrapper is stepped in Rust only if it is
//! one of the three, its class's `step` is the base's, its instance has no `step` of its
//! own, and its state is what the fast path covers (reset done, the env checker's first
//! two steps done); any other layer is called through Python, and a wrapper whose state
//! the fast path does not cover runs Gymnasium's own `step`. A `TimeLimit` counter that is
//! no int, or a step result that is no 5-tuple, is finished by
//! `fastgym.wrappers._after_time_limit`, which does in Python what `TimeLimit.step` does.

use std::sync::atomic::{AtomicI64, AtomicU8, Ordering::Relaxed};
use std::sync::{Mutex, MutexGuard};

use pyo3::exceptions::PyAttributeError;
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyBool, PyDict, PyInt, PyTuple, PyType};
use pyo3::{ffi, intern, PyClass, PyTraverseError, PyVisit};

const UNSET: u8 = 0;
const FALSE: u8 = 1;
const TRUE: u8 = 2;
const INT: u8 = 3;
const OBJECT: u8 = 4;

/// A Python attribute held in Rust, so that a step reads it without touching a Python
/// object: `True`, `False` and an int that fits 64 bits as a tag (and the number), any
/// other value as the object itself, under a lock that is never held while Python code
/// runs. Unset until assigned: reading it then raises `AttributeError`, as reading an
/// attribute never assigned does.
struct Held {
    tag: AtomicU8,
    int: AtomicI64,
    object: Mutex<Option<Py<PyAny>>>,
}

impl Held {
    fn new() -> Held {
        Held { tag: AtomicU8::new(UNSET), int: AtomicI64::new(0), object: Mutex::new(None) }
    }

    fn tag(&self) -> u8 {
        self.tag.load(Relaxed)
    }

    fn int(&self) -> Option<i64> {
        (self.tag() == INT).then(|| self.int.load(Relaxed))
    }

    fn lock(&self) -> MutexGuard<'_, Option<Py<PyAny>>> {
        self.object.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
    }

    fn get(&self, owner: &Bound<'_, PyAny>, name: &str) -> PyResult<Py<PyAny>> {
        let py = owner.py();
        let value = match self.tag() {
            FALSE => PyBool::new(py, false).to_owned().into_any().unbind(),
            TRUE => PyBool::new(py, true).to_owned().into_any().unbind(),
            INT => self.int.load(Relaxed).into_pyobject(py)?.into_any().unbind(),
            OBJECT => self.lock().as_ref().map(|o| o.clone_ref(py)).ok_or_else(|| missing(owner, name))?,
            _ => return Err(missing(owner, name)),
        };
        Ok(value)
    }

    /// Assigns `value` (None: deletes it).
    fn set(&self, value: Option<&Bound<'_, PyAny>>) {
        let mut object = None;
        let tag = match value {
            None => UNSET,
            Some(v) if v.is(PyBool::new(v.py(), true)) => TRUE,
            Some(v) if v.is(PyBool::new(v.py(), false)) => FALSE,
            Some(v) => match v.is_exact_instance_of::<PyInt>().then(|| v.extract::<i64>().ok()).flatten() {
                Some(n) => {
                    self.int.store(n, Relaxed);
                    INT
                }
                None => {
                    object = Some(v.clone().unbind());
                    OBJECT
                }
            },
        };
        let old = std::mem::replace(&mut *self.lock(), object);
        self.tag.store(tag, Relaxed);
        drop(old); // with the lock released: releasing an object can run Python code
    }

    fn visit(&self, visit: &PyVisit<'_>) -> Result<(), PyTraverseError> {
        // The lock is never held while Python (and so the collector) runs; were it held,
        // leaving the object unvisited only keeps it alive longer.
        if let Ok(object) = self.object.try_lock() {
            if let Some(o) = object.as_ref() {
                visit.call(o)?;
            }
        }
        Ok(())
    }
}

fn missing(owner: &Bound<'_, PyAny>, name: &str) -> PyErr {
    let class = owner.get_type().name().map(|n| n.to_string()).unwrap_or_else(|_| "object".into());
    PyAttributeError::new_err(format!("'{class}' object has no attribute '{name}'"))
}

/// The instance dict of `obj` (made if it has none yet).
fn instance_dict<'py>(obj: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
    // SAFETY: `obj` is a live object; PyObject_GenericGetDict returns a new reference to
    // its instance dict, or NULL with an exception set, which `from_owned_ptr_or_err` takes.
    let dict = unsafe {
        Bound::from_owned_ptr_or_err(obj.py(), ffi::PyObject_GenericGetDict(obj.as_ptr(), std::ptr::null_mut()))?
    };
    Ok(dict.cast_into::<PyDict>()?)
}

/// Whether `cls`'s `step` is the base `T`'s own (not one a subclass defines).
fn own_step<T: PyClass>(cls: &Bound<'_, PyType>) -> PyResult<bool> {
    let name = intern!(cls.py(), "step");
    Ok(cls.getattr(name)?.is(&cls.py().get_type::<T>().getattr(name)?))
}

/// What the three bases share: the attributes they hold, by name, for pickling.
trait Base: PyClass<Frozen = pyo3::pyclass::boolean_struct::True> + Sync {
    const NAMES: &'static [&'static str];
    fn held(&self) -> &[Held];
}

/// The state for pickling and copying: the instance dict and the attributes held in Rust.
fn held_state<'py, T: Base>(slf: &Bound<'py, T>) -> PyResult<Bound<'py, PyDict>> {
    let state = instance_dict(slf.as_any())?.copy()?;
    for (name, held) in T::NAMES.iter().zip(slf.get().held()) {
        if held.tag() != UNSET {
            state.set_item(name, held.get(slf.as_any(), name)?)?;
        }
    }
    Ok(state)
}

/// Restores `held_state`: the held attributes set by name, the rest into the instance dict.
fn restore_state<T: Base>(slf: &Bound<'_, T>, state: &Bound<'_, PyDict>) -> PyResult<()> {
    let rest = state.copy()?;
    for name in T::NAMES {
        if let Some(value) = rest.get_item(name)? {
            slf.as_any().setattr(*name, value)?;
            rest.del_item(name)?;
        }
    }
    instance_dict(slf.as_any())?.update(rest.as_mapping())
}

/// The base class of one of the three wrappers: its held attributes (with their getters,
/// setters and deleters), its `step`, pickling and the collector's hooks.
macro_rules! wrapper_base {
    (
        $(#[$doc:meta])*
        $ty:ident($layer:ident, $gymnasium:literal, $n:literal) { $($i:literal => $name:ident: $get:ident, $set:ident, $del:ident),+ $(,)? }
    ) => {
        $(#[$doc])*
        #[pyclass(module = "fastgym._core", subclass, frozen)]
        pub struct $ty {
            held: [Held; $n],
            own_step: bool,
        }

        impl Base for $ty {
            const NAMES: &'static [&'static str] = &[$(stringify!($name)),+];
            fn held(&self) -> &[Held] {
                &self.held
            }
        }

        impl $ty {
            /// Gymnasium's own `step` of this wrapper.
            fn gymnasium_step<'py>(slf: &Bound<'py, Self>, action: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
                static STEP: PyOnceLock<Py<PyAny>> = PyOnceLock::new();
                let py = slf.py();
                let step = STEP.get_or_try_init(py, || -> PyResult<Py<PyAny>> {
                    Ok(py.import("gymnasium.wrappers")?.getattr($gymnasium)?.getattr("step")?.unbind())
                })?;
                step.bind(py).call1((slf, action))
            }
        }

        #[pymethods]
        impl $ty {
            #[new]
            #[classmethod]
            #[pyo3(signature = (*_args, **_kwargs))]
            fn new(cls: &Bound<'_, PyType>, _args: &Bound<'_, PyTuple>, _kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
                Ok($ty { held: std::array::from_fn(|_| Held::new()), own_step: own_step::<Self>(cls)? })
            }

            #[doc = concat!("Gymnasium's `", $gymnasium, ".step`, with the fastgym wrappers below it, in one call.")]
            fn step<'py>(slf: &Bound<'py, Self>, action: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
                chain_step(Layer::$layer(slf.clone()), action)
            }

            $(
                #[getter($name)]
                fn $get(slf: &Bound<'_, Self>) -> PyResult<Py<PyAny>> {
                    slf.get().held[$i].get(slf.as_any(), stringify!($name))
                }

                #[setter($name)]
                fn $set(&self, value: &Bound<'_, PyAny>) {
                    self.held[$i].set(Some(value));
                }

                #[deleter($name)]
                fn $del(slf: &Bound<'_, Self>) -> PyResult<()> {
                    let held = &slf.get().held[$i];
                    if held.tag() == UNSET {
                        return Err(missing(slf.as_any(), stringify!($name)));
                    }
                    held.set(None);
                    Ok(())
                }
            )+

            fn __getstate__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyDict>> {
                held_state(slf)
            }

            fn __setstate__(slf: &Bound<'_, Self>, state: &Bound<'_, PyDict>) -> PyResult<()> {
                restore_state(slf, state)
            }

            fn __traverse__(&self, visit: PyVisit<'_>) -> Result<(), PyTraverseError> {
                self.held.iter().try_for_each(|held| held.visit(&visit))
            }

            fn __clear__(&self) {
                self.held.iter().for_each(|held| held.set(None));
            }
        }
    };
}

wrapper_base!(
    /// The base of `fastgym.wrappers.TimeLimit`: `_elapsed_steps` and `_max_episode_steps`,
    /// and the chain's step.
    TimeLimitStep(Limit, "TimeLimit", 2) {
        0 => _elapsed_steps: get_elapsed_steps, set_elapsed_steps, del_elapsed_steps,
        1 => _max_episode_steps: get_max_episode_steps, set_max_episode_steps, del_max_episode_steps,
    }
);

wrapper_base!(
    /// The base of `fastgym.wrappers.OrderEnforcing`: `_has_reset`, and the chain's step.
    OrderEnforcingStep(Order, "OrderEnforcing", 1) {
        0 => _has_reset: get_has_reset, set_has_reset, del_has_reset,
    }
);

wrapper_base!(
    /// The base of `fastgym.wrappers.PassiveEnvChecker`: `checked_step` and
    /// `checked_data_reuse`, and the chain's step.
    PassiveEnvCheckerStep(Checker, "PassiveEnvChecker", 2) {
        0 => checked_step: get_checked_step, set_checked_step, del_checked_step,
        1 => checked_data_reuse: get_checked_data_reuse, set_checked_data_reuse, del_checked_data_reuse,
    }
);

/// One of the three wrappers, as the walk down the chain meets it.
enum Layer<'py> {
    Limit(Bound<'py, TimeLimitStep>),
    Order(Bound<'py, OrderEnforcingStep>),
    Checker(Bound<'py, PassiveEnvCheckerStep>),
}

impl<'py> Layer<'py> {
    /// `obj` as a layer the walk steps in Rust, with its instance dict: one of the three,
    /// with its class's own step and no step assigned to it. None for anything else.
    fn of(obj: &Bound<'py, PyAny>) -> PyResult<Option<(Layer<'py>, Bound<'py, PyDict>)>> {
        let (layer, own) = if let Ok(o) = obj.cast::<OrderEnforcingStep>() {
            (Layer::Order(o.clone()), o.get().own_step)
        } else if let Ok(c) = obj.cast::<PassiveEnvCheckerStep>() {
            (Layer::Checker(c.clone()), c.get().own_step)
        } else if let Ok(l) = obj.cast::<TimeLimitStep>() {
            (Layer::Limit(l.clone()), l.get().own_step)
        } else {
            return Ok(None);
        };
        if !own {
            return Ok(None);
        }
        let dict = instance_dict(obj)?;
        if dict.contains(intern!(obj.py(), "step"))? {
            return Ok(None);
        }
        Ok(Some((layer, dict)))
    }

    fn as_any(&self) -> &Bound<'py, PyAny> {
        match self {
            Layer::Limit(l) => l.as_any(),
            Layer::Order(o) => o.as_any(),
            Layer::Checker(c) => c.as_any(),
        }
    }

    /// Whether this layer's state lets the fast path through; if not, its Gymnasium step
    /// must run (before a reset, the env checker's first two steps).
    fn passes(&self) -> bool {
        match self {
            Layer::Limit(_) => true, // its counting comes after the env's step
            // `if not self._has_reset: raise ResetNeeded(...)`; the truth of a value that
            // is no bool is Gymnasium's code's to decide.
            Layer::Order(o) => o.get().held[0].tag() == TRUE,
            // `if self.checked_step is False:` the checker's first step, and
            // `if self.checked_data_reuse is False:` its data-reuse check on the second.
            Layer::Checker(c) => c.get().held.iter().all(|held| !matches!(held.tag(), FALSE | UNSET)),
        }
    }

    fn gymnasium_step(&self, action: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        match self {
            Layer::Limit(l) => TimeLimitStep::gymnasium_step(l, action),
            Layer::Order(o) => OrderEnforcingStep::gymnasium_step(o, action),
            Layer::Checker(c) => PassiveEnvCheckerStep::gymnasium_step(c, action),
        }
    }
}

/// The most `TimeLimit`s one call steps in Rust; a deeper chain steps the rest through
/// Python, which is as correct and only slower.
const MAX_LIMITS: usize = 4;

/// `first.step(action)`: the layers from `first` down stepped in Rust while they allow it,
/// then the first layer that does not called as Python calls it.
fn chain_step<'py>(first: Layer<'py>, action: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    let py = action.py();
    let mut limits: [Option<Bound<'py, TimeLimitStep>>; MAX_LIMITS] = Default::default();
    let mut n_limits = 0;
    let mut dict = instance_dict(first.as_any())?;
    let mut layer = first;
    let result = loop {
        // `self.env`: the wrapper's instance attribute, as Gymnasium's `Wrapper` keeps it.
        let env = match dict.get_item(intern!(py, "env"))? {
            Some(env) if layer.passes() => env,
            _ => break layer.gymnasium_step(action)?,
        };
        if let Layer::Limit(l) = &layer {
            if n_limits == MAX_LIMITS {
                break layer.gymnasium_step(action)?;
            }
            limits[n_limits] = Some(l.clone());
            n_limits += 1;
        }
        match Layer::of(&env)? {
            Some((below, below_dict)) => (layer, dict) = (below, below_dict),
            None => break env_step(&env, action)?,
        }
    };
    limits[..n_limits].iter().rev().flatten().try_fold(result, |result, limit| after_time_limit(limit, result))
}

/// `env.step(action)` as Python calls it; a generic core's own step (the env's instance
/// attribute `step`, bound by `CoreEnv._bind_step`) is called directly, which is the same.
#[inline]
fn env_step<'py>(env: &Bound<'py, PyAny>, action: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    let py = env.py();
    if let Ok(dict) = instance_dict(env) {
        if let Some(step) = dict.get_item(intern!(py, "step"))? {
            if let Some(result) = crate::env::step_direct(&step, action) {
                return result;
            }
        }
    }
    env.call_method1(intern!(py, "step"), (action,))
}

/// What `TimeLimit.step` does once its env has stepped: count the step, and truncate at
/// the limit. Ints and a 5-tuple here; anything else in Python, as Gymnasium's code does it.
fn after_time_limit<'py>(limit: &Bound<'py, TimeLimitStep>, result: Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    let py = limit.py();
    let [elapsed, max_steps] = &limit.get().held;
    if let (Some(count), Some(max), Ok(t)) = (elapsed.int(), max_steps.int(), result.cast_exact::<PyTuple>()) {
        if let (Some(count), 5) = (count.checked_add(1), t.len()) {
            elapsed.int.store(count, Relaxed);
            if count < max {
                return Ok(result);
            }
            let truncated = PyBool::new(py, true).to_owned().into_any();
            return Ok(PyTuple::new(py, [t.get_item(0)?, t.get_item(1)?, t.get_item(2)?, truncated, t.get_item(4)?])?
                .into_any());
        }
    }
    static AFTER: PyOnceLock<Py<PyAny>> = PyOnceLock::new();
    let after = AFTER.get_or_try_init(py, || -> PyResult<Py<PyAny>> {
        Ok(py.import("fastgym.wrappers")?.getattr("_after_time_limit")?.unbind())
    })?;
    after.bind(py).call1((limit, result))
}

/// The floor of a step with Gymnasium's return value: takes an action and returns
/// `(a fresh float32 array of 4 zeros, 1.0, False, False, {})` without stepping anything.
#[pyfunction]
fn step_floor<'py>(py: Python<'py>, action: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyTuple>> {
    let _ = action;
    (numpy::PyArray1::from_slice(py, &[0.0f32; 4]), 1.0, false, false, pyo3::types::PyDict::new(py)).into_pyobject(py)
}

/// The cheapest call into the extension: takes nothing, does nothing (a benchmark floor).
#[pyfunction]
fn noop() {}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(noop, m)?)?;
    m.add_function(wrap_pyfunction!(step_floor, m)?)?;
    m.add_class::<TimeLimitStep>()?;
    m.add_class::<OrderEnforcingStep>()?;
    m.add_class::<PassiveEnvCheckerStep>()
}
