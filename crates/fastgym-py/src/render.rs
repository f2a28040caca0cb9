//! The pictures' assets: the frames are drawn with Gymnasium's own sprite pictures, read from
//! the installed gymnasium package. When the module loads, [`register`] finds that package
//! (without importing it) and hands its directory to the core. (Each env's frame reaches
//! Python through its generic class's `render`, env.rs.)

use fastgym_core::render::set_asset_root;
use pyo3::prelude::*;

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    if let Some(root) = gymnasium_dir(m.py()) {
        set_asset_root(root);
    }
    Ok(())
}

/// The directory of the gymnasium package, as `importlib.util.find_spec` locates it.
fn gymnasium_dir(py: Python<'_>) -> Option<String> {
    let spec = py.import("importlib.util").ok()?.call_method1("find_spec", ("gymnasium",)).ok()?;
    let locations = spec.getattr("submodule_search_locations").ok()?;
    locations.get_item(0).ok()?.extract::<String>().ok()
}
