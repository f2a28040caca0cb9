//! The Python exceptions the bindings raise, defined once in `fastgym.error`.

pyo3::import_exception!(fastgym.error, InvalidAction);
pyo3::import_exception!(fastgym.error, ResetNeeded);
