//! `TaxiCore`: one Taxi for `fastgym.envs.toy_text.taxi.TaxiEnv`, with its `P`, its text
//! map and its picture.

use crate::action;
use crate::errors::ResetNeeded;
use crate::rng::{from_state, to_state, RngState};
use crate::slot::RngSlot;
use fastgym_core::envs::taxi::{action_mask, Params, State, Taxi, N_ACTIONS, N_STATES};
use fastgym_core::render::taxi::{taxi_ansi, taxi_frame, Heading};
use numpy::ndarray::Array3;
use numpy::{IntoPyArray, PyArray1, PyArray3};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyTaxi>()?;
    Ok(())
}

#[pyclass(module = "fastgym._core", name = "TaxiCore")]
pub struct PyTaxi {
    pub env: Taxi,
    state: Option<State>,
    /// Gymnasium's `taxi_orientation`: set from the last move when a frame is drawn.
    heading: Heading,
    pub slot: RngSlot,
}

/// The keywords: `is_rainy`, `fickle_passenger`, `rainy_probability`, `fickle_probability`.
type Args = (bool, bool, f64, f64);
/// The pickled form: keywords, `(s, fickle_step, lastaction)`, heading, generator state.
type Saved = (Args, Option<(u16, bool, Option<u8>)>, usize, Option<RngState>);

fn build(args: Args) -> PyResult<Taxi> {
    let (is_rainy, fickle_passenger, rainy_probability, fickle_probability) = args;
    Taxi::new(Params { is_rainy, fickle_passenger, rainy_probability, fickle_probability })
        .map_err(|e| PyValueError::new_err(e.to_string()))
}

fn check_state(state: i64) -> PyResult<u16> {
    if state < 0 || state as u64 >= N_STATES as u64 {
        return Err(PyValueError::new_err(format!(
            "state {state} is not a Taxi state: expected 0 to {}",
            N_STATES - 1
        )));
    }
    Ok(state as u16)
}

/// `{"prob": prob, "action_mask": action_mask(s)}`, as Gymnasium's info.
fn info<'py>(py: Python<'py>, prob: f64, s: u16) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("prob", prob)?;
    d.set_item("action_mask", PyArray1::from_slice(py, &action_mask(s as usize)))?;
    Ok(d)
}

impl PyTaxi {
    fn args(&self) -> Args {
        let p = self.env.params;
        (p.is_rainy, p.fickle_passenger, p.rainy_probability, p.fickle_probability)
    }

    fn need_state(&self, what: &str) -> PyResult<State> {
        self.state.ok_or_else(|| ResetNeeded::new_err(format!("cannot {what} before reset()")))
    }
}

#[pymethods]
impl PyTaxi {
    #[new]
    #[pyo3(signature = (is_rainy=false, fickle_passenger=false, rainy_probability=0.8, fickle_probability=0.3))]
    fn new(is_rainy: bool, fickle_passenger: bool, rainy_probability: f64, fickle_probability: f64) -> PyResult<Self> {
        let env = build((is_rainy, fickle_passenger, rainy_probability, fickle_probability))?;
        Ok(PyTaxi { env, state: None, heading: Heading::default(), slot: RngSlot::default() })
    }

    fn __getnewargs__(&self) -> Args {
        self.args()
    }

    fn __getstate__(&mut self, py: Python<'_>) -> PyResult<Saved> {
        let state = self.state.map(|s| (s.s, s.fickle_step, s.lastaction));
        Ok((self.args(), state, self.heading.index(), self.slot.current(py)?.as_ref().map(to_state)))
    }

    fn __setstate__(&mut self, saved: Saved) -> PyResult<()> {
        let (args, state, heading, rng) = saved;
        self.env = build(args)?;
        self.state = match state {
            Some((s, fickle_step, lastaction)) => {
                check_state(i64::from(s))?;
                if lastaction.is_some_and(|a| a as usize >= N_ACTIONS) {
                    return Err(PyValueError::new_err("corrupt Taxi state: last action out of range"));
                }
                Some(State { s, fickle_step, lastaction })
            }
            None => None,
        };
        self.heading = Heading::from_action(heading).ok_or_else(|| PyValueError::new_err("corrupt Taxi heading"))?;
        self.slot = RngSlot { rng: rng.map(from_state), linked: None };
        Ok(())
    }

    #[getter]
    fn is_rainy(&self) -> bool {
        self.env.params.is_rainy
    }

    #[getter]
    fn fickle_passenger(&self) -> bool {
        self.env.params.fickle_passenger
    }

    #[getter]
    fn rainy_probability(&self) -> f64 {
        self.env.params.rainy_probability
    }

    #[getter]
    fn fickle_probability(&self) -> f64 {
        self.env.params.fickle_probability
    }

    /// Starts an episode: `(obs, {"prob": 1.0, "action_mask": ...})`. Seeds from OS
    /// entropy if never seeded.
    fn reset<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        if self.slot.rng.is_none() {
            self.slot.seed_from_entropy()?;
        }
        let s = self.slot.draw(py, |rng| self.env.reset(rng))?;
        self.state = Some(s);
        self.heading = Heading::default();
        (i64::from(s.s), info(py, 1.0, s.s)?).into_pyobject(py)
    }

    /// `(obs, reward, terminated, truncated, info)` after `action` (0 south, 1 north, 2 east,
    /// 3 west, 4 pickup, 5 drop off). As in Gymnasium, stepping on after the passenger is
    /// delivered follows `P` from there.
    pub(crate) fn step<'py>(&mut self, py: Python<'py>, action: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyTuple>> {
        let a = action::discrete(action, N_ACTIONS)?;
        let Some(mut s) = self.state else {
            return Err(ResetNeeded::new_err("cannot call step() before reset()"));
        };
        let t = self.slot.draw(py, |rng| self.env.step_taxi(&mut s, a, rng))?;
        self.state = Some(s);
        (i64::from(s.s), i64::from(t.reward), t.terminated, false, info(py, t.prob, s.s)?).into_pyobject(py)
    }

    /// The encoded state (Gymnasium's `s`), or None before the first reset.
    #[getter]
    fn get_s(&self) -> Option<u16> {
        self.state.map(|s| s.s)
    }

    /// Puts the taxi in state `s` (keeping the last action and the fickle flag); only once
    /// an episode has begun, so the generator is seeded.
    #[setter]
    fn set_s(&mut self, state: i64) -> PyResult<()> {
        let s = check_state(state)?;
        let old = self.need_state("set the state")?;
        self.state = Some(State { s, ..old });
        Ok(())
    }

    #[getter]
    fn get_lastaction(&self) -> Option<u8> {
        self.state.and_then(|s| s.lastaction)
    }

    #[setter]
    fn set_lastaction(&mut self, action: Option<i64>) -> PyResult<()> {
        let mut s = self.need_state("set lastaction")?;
        let a = match action {
            Some(a) if !(0..N_ACTIONS as i64).contains(&a) => {
                return Err(PyValueError::new_err(format!("lastaction {a} is not an action: expected 0 to 5 or None")))
            }
            a => a.map(|a| a as u8),
        };
        s.lastaction = a;
        self.state = Some(s);
        Ok(())
    }

    #[getter]
    fn get_fickle_step(&self) -> bool {
        self.state.is_some_and(|s| s.fickle_step)
    }

    #[setter]
    fn set_fickle_step(&mut self, value: bool) -> PyResult<()> {
        let mut s = self.need_state("set fickle_step")?;
        s.fickle_step = value;
        self.state = Some(s);
        Ok(())
    }

    /// Gymnasium's `taxi_orientation`: 0 south, 1 north, 2 east, 3 west.
    #[getter]
    fn taxi_orientation(&self) -> usize {
        self.heading.index()
    }

    /// Gymnasium's `initial_state_distrib`, float64.
    fn initial_state_distrib<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.env.initial_state_distrib())
    }

    /// Gymnasium's `P`: `{s: {a: [(prob, next_state, reward, terminated), ...]}}`, with
    /// Python floats, ints, ints and bools, in Gymnasium's order.
    fn transition_model<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let p = PyDict::new(py);
        for s in 0..N_STATES {
            let by_action = PyDict::new(py);
            for a in 0..N_ACTIONS {
                let list = PyList::empty(py);
                for b in self.env.transitions(s, a).as_slice() {
                    list.append((b.prob, i64::from(b.next), i64::from(b.reward), b.terminated))?;
                }
                by_action.set_item(a, list)?;
            }
            p.set_item(s, by_action)?;
        }
        Ok(p)
    }

    /// Gymnasium's `action_mask(state)`: int8, 1 for each action that changes the state.
    #[staticmethod]
    fn action_mask<'py>(py: Python<'py>, state: i64) -> PyResult<Bound<'py, PyArray1<i8>>> {
        Ok(PyArray1::from_slice(py, &action_mask(check_state(state)? as usize)))
    }

    /// The `ansi` text of the current state.
    fn ansi(&self) -> PyResult<String> {
        let s = self.need_state("render")?;
        Ok(taxi_ansi(s.s as usize, s.lastaction.map(usize::from)))
    }

    /// The `rgb_array` frame of the current state, `(456, 536, 3)` uint8. As Gymnasium's
    /// does, drawing turns the taxi to face the last action if that was a move.
    fn rgb<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let s = self.need_state("render")?;
        if let Some(h) = s.lastaction.and_then(|a| Heading::from_action(a as usize)) {
            self.heading = h;
        }
        let heading = self.heading;
        let canvas = py.detach(|| taxi_frame(s.s as usize, heading));
        let shape = (canvas.height, canvas.width, 3);
        let array = Array3::from_shape_vec(shape, canvas.pixels)
            .map_err(|e| PyRuntimeError::new_err(format!("canvas buffer does not match its size {shape:?}: {e}")))?;
        Ok(array.into_pyarray(py))
    }
}

crate::rng_slot_methods!(PyTaxi);
