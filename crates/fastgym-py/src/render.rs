//! Pictures as NumPy arrays: `(height, width, 3)` uint8, as Gymnasium's `rgb_array` renders.
//!
//! The frames are drawn with Gymnasium's own sprite pictures, read from the installed
//! gymnasium package: when the module loads, [`register`] finds that package (without
//! importing it) and hands its directory to the core.

use fastgym_core::render::cartpole::cartpole_frame;
use fastgym_core::render::{set_asset_root, Canvas};
use numpy::ndarray::Array3;
use numpy::{IntoPyArray, PyArray3};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    if let Some(root) = gymnasium_dir(m.py()) {
        set_asset_root(root);
    }
    m.add_function(wrap_pyfunction!(render_cartpole, m)?)?;
    Ok(())
}

/// The directory of the gymnasium package, as `importlib.util.find_spec` locates it.
fn gymnasium_dir(py: Python<'_>) -> Option<String> {
    let spec = py.import("importlib.util").ok()?.call_method1("find_spec", ("gymnasium",)).ok()?;
    let locations = spec.getattr("submodule_search_locations").ok()?;
    locations.get_item(0).ok()?.extract::<String>().ok()
}

/// A canvas as a `(height, width, 3)` uint8 array, handing its buffer over without a copy.
fn to_array<'py>(py: Python<'py>, canvas: Canvas) -> PyResult<Bound<'py, PyArray3<u8>>> {
    let shape = (canvas.height, canvas.width, 3);
    let array = Array3::from_shape_vec(shape, canvas.pixels)
        .map_err(|e| PyRuntimeError::new_err(format!("canvas buffer does not match its size {shape:?}: {e}")))?;
    Ok(array.into_pyarray(py))
}

/// CartPole's ``rgb_array`` picture for cart position ``x`` and pole angle ``theta``
/// (radians), with Gymnasium's ``x_threshold`` (half the width shown, in metres) and
/// ``length`` (half the pole's length). Returns a ``numpy.uint8`` array of shape
/// ``(400, 600, 3)``.
#[pyfunction]
#[pyo3(signature = (x, theta, x_threshold=2.4, length=0.5))]
fn render_cartpole<'py>(
    py: Python<'py>,
    x: f64,
    theta: f64,
    x_threshold: f64,
    length: f64,
) -> PyResult<Bound<'py, PyArray3<u8>>> {
    let canvas = py.detach(|| cartpole_frame(x, theta, x_threshold, length));
    to_array(py, canvas)
}
