//! `fastgym._core`: the pyo3 bindings of fastgym-core. Only conversions live here: types
//! in and out, and core errors mapped to the Python exceptions of `fastgym.error`.

use pyo3::prelude::*;

mod action;
mod dp;
mod env;
mod errors;
mod fused;
mod mc;
mod registry;
mod render;
mod rng;
mod slot;
mod tabular;
mod td;
mod value;

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    rng::register(m)?;
    mc::register(m)?;
    fused::register(m)?;
    dp::register(m)?;
    render::register(m)?;
    registry::register(m)?;
    td::register(m)?;
    m.add_function(wrap_pyfunction!(np_trig_f32, m)?)?;
    Ok(())
}

/// The core's `np.sin`/`np.cos` of float32 values (`cos=False`: sine), as the classic
/// control envs compute them on a float32 state; for testing against NumPy itself.
#[pyfunction]
#[pyo3(signature = (x, cos))]
fn np_trig_f32<'py>(
    py: Python<'py>,
    x: numpy::PyReadonlyArray1<'py, f32>,
    cos: bool,
) -> Bound<'py, numpy::PyArray1<f32>> {
    use fastgym_core::envs::libm::{np_trig_f32, Trig};
    let f = if cos { Trig::Cos } else { Trig::Sin };
    let out: Vec<f32> = x.as_array().iter().map(|&v| np_trig_f32(v, f)).collect();
    numpy::PyArray1::from_vec(py, out)
}
