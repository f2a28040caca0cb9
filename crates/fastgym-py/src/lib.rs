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
    Ok(())
}
