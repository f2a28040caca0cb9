//! `fastgym._core`: the pyo3 bindings of fastgym-core. Only conversions live here: types
//! in and out, and core errors mapped to the Python exceptions of `fastgym.error`.

use pyo3::prelude::*;

mod dp;
mod render;

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    dp::register(m)?;
    render::register(m)?;
    Ok(())
}
