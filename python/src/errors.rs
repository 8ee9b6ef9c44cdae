//! The exceptions of the Python package, and the conversion of the library's typed errors.
//!
//! `LinedrawError` is the base of all; `LoadError` (an `OSError` too: a file that cannot be
//! read or parsed, the message naming the file), `ParamError` and `ViewError` (both
//! `ValueError`s too: an option or a camera that is out of range, the message naming it).

use pyo3::prelude::*;

// Defined in Python (`linedraw/_errors.py`) so that each is both a `LinedrawError` and the
// built-in error it is a kind of (`OSError`, `ValueError`).
pyo3::import_exception!(linedraw._errors, LinedrawError);
pyo3::import_exception!(linedraw._errors, LoadError);
pyo3::import_exception!(linedraw._errors, ParamError);
pyo3::import_exception!(linedraw._errors, ViewError);

/// A core load error as `linedraw.LoadError`.
pub(crate) fn load_error(e: linedraw_core::LoadError) -> PyErr {
    LoadError::new_err(e.to_string())
}

/// A parameter error as `linedraw.ParamError`.
pub(crate) fn param_error(msg: impl Into<String>) -> PyErr {
    ParamError::new_err(msg.into())
}

/// A camera error as `linedraw.ViewError`.
pub(crate) fn view_error(msg: impl Into<String>) -> PyErr {
    ViewError::new_err(msg.into())
}

/// A message as `linedraw.LoadError` (inputs that give no model).
pub(crate) fn load_error_text(msg: impl Into<String>) -> PyErr {
    LoadError::new_err(msg.into())
}
