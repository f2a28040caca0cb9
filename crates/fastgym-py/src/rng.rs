//! Moving NumPy-identical generator state across the boundary, and a small `Generator`
//! class that the tests draw from side by side with NumPy.

use fastgym_core::rng::{words_from_le_bytes, Generator, Pcg64, SeedSequence};
use numpy::{IntoPyArray, PyArray1};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// `(state, inc, has_uint32, uinteger)`: the fields of `PCG64().state`.
pub type RngState = (u128, u128, bool, u32);

pub fn to_state(g: &Generator) -> RngState {
    let b = g.bit_generator;
    (b.state, b.inc, b.has_uint32, b.uinteger)
}

pub fn from_state(s: RngState) -> Generator {
    Generator::new(Pcg64 { state: s.0, inc: s.1, has_uint32: s.2, uinteger: s.3 })
}

/// `SeedSequence(seed, spawn_key)` from a seed given as little-endian bytes.
pub fn seed_sequence(seed: &[u8], spawn_key: &[u32]) -> SeedSequence {
    SeedSequence::new(words_from_le_bytes(seed), spawn_key.to_vec())
}

/// Writes `g` into a NumPy `Generator(PCG64)` object (`generator.bit_generator.state = ...`).
pub fn push_to_numpy(py: Python<'_>, g: &Generator, generator: &Bound<'_, PyAny>) -> PyResult<()> {
    let b = g.bit_generator;
    let inner = PyDict::new(py);
    inner.set_item("state", b.state)?;
    inner.set_item("inc", b.inc)?;
    let d = PyDict::new(py);
    d.set_item("bit_generator", "PCG64")?;
    d.set_item("state", inner)?;
    d.set_item("has_uint32", i32::from(b.has_uint32))?;
    d.set_item("uinteger", b.uinteger)?;
    generator.getattr("bit_generator")?.setattr("state", d)
}

/// Reads the state of a NumPy `Generator(PCG64)` object.
pub fn pull_from_numpy(generator: &Bound<'_, PyAny>) -> PyResult<Generator> {
    let bitgen = generator.getattr("bit_generator").map_err(|_| {
        PyTypeError::new_err(format!(
            "expected a numpy.random.Generator, got {}",
            generator.get_type().name().map(|n| n.to_string()).unwrap_or_default()
        ))
    })?;
    let state = bitgen.getattr("state")?;
    let kind: String = state.get_item("bit_generator")?.extract()?;
    if kind != "PCG64" {
        return Err(PyTypeError::new_err(format!(
            "fastgym envs draw from PCG64, as Gymnasium's do; got a Generator over {kind}"
        )));
    }
    let inner = state.get_item("state")?;
    let s: u128 = inner.get_item("state")?.extract()?;
    let inc: u128 = inner.get_item("inc")?.extract()?;
    let has: i64 = state.get_item("has_uint32")?.extract()?;
    let uint: u32 = state.get_item("uinteger")?.extract()?;
    Ok(from_state((s, inc, has != 0, uint)))
}

/// A NumPy-identical `Generator(PCG64(SeedSequence(seed, spawn_key)))` (for tests and tools).
#[pyclass(module = "fastgym._core", name = "Generator")]
pub struct PyGenerator {
    inner: Generator,
}

#[pymethods]
impl PyGenerator {
    #[new]
    #[pyo3(signature = (seed, spawn_key=Vec::new()))]
    fn new(seed: &[u8], spawn_key: Vec<u32>) -> Self {
        PyGenerator { inner: Generator::from_seed_sequence(&seed_sequence(seed, &spawn_key)) }
    }

    fn state(&self) -> RngState {
        to_state(&self.inner)
    }

    fn random<'py>(&mut self, py: Python<'py>, n: usize) -> Bound<'py, PyArray1<f64>> {
        (0..n).map(|_| self.inner.random()).collect::<Vec<_>>().into_pyarray(py)
    }

    fn uniform<'py>(&mut self, py: Python<'py>, low: f64, high: f64, n: usize) -> Bound<'py, PyArray1<f64>> {
        let mut out = vec![0.0; n];
        self.inner.uniform_fill(low, high, &mut out);
        out.into_pyarray(py)
    }

    fn integers<'py>(&mut self, py: Python<'py>, low: i64, high: i64, n: usize) -> PyResult<Bound<'py, PyArray1<i64>>> {
        if low >= high {
            return Err(PyValueError::new_err(format!("low >= high ({low} >= {high})")));
        }
        Ok((0..n).map(|_| self.inner.integers(low, high)).collect::<Vec<_>>().into_pyarray(py))
    }

    /// `choice(k, size=n)` or, with `p`, `choice(len(p), size=n, p=p)`.
    #[pyo3(signature = (k, n, p=None))]
    fn choice<'py>(
        &mut self,
        py: Python<'py>,
        k: usize,
        n: usize,
        p: Option<Vec<f64>>,
    ) -> PyResult<Bound<'py, PyArray1<i64>>> {
        if k == 0 {
            return Err(PyValueError::new_err("cannot choose from an empty population"));
        }
        let mut out = Vec::with_capacity(n);
        for _ in 0..n {
            let i = match &p {
                Some(p) => self.inner.choice_index_weighted(p).map_err(|e| PyValueError::new_err(e.to_string()))?,
                None => self.inner.choice_index(k),
            };
            out.push(i as i64);
        }
        Ok(out.into_pyarray(py))
    }
}

/// `SeedSequence(seed, spawn_key=...).generate_state(n_words, uint32)`.
#[pyfunction]
#[pyo3(signature = (seed, n_words, spawn_key=Vec::new()))]
fn seed_sequence_state(seed: &[u8], n_words: usize, spawn_key: Vec<u32>) -> Vec<u32> {
    seed_sequence(seed, &spawn_key).generate_state_u32(n_words)
}

/// 128 bits of OS entropy, as NumPy draws for `SeedSequence()`.
#[pyfunction]
fn os_entropy() -> PyResult<u128> {
    SeedSequence::from_os_entropy()
        .map(|(_, e)| e)
        .map_err(|e| pyo3::exceptions::PyOSError::new_err(format!("no OS entropy: {e}")))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyGenerator>()?;
    m.add_function(wrap_pyfunction!(seed_sequence_state, m)?)?;
    m.add_function(wrap_pyfunction!(os_entropy, m)?)?;
    Ok(())
}
