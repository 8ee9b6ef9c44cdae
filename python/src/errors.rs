//! The exceptions of the Python package, and the conversion of the library's typed errors.
//!
//! `LinedrawError` is the base of all; `LoadError` (a file that cannot be
//! read or parsed, the message naming the file), `ParamError` and `ViewError` (both
//! `ValueError`s: an option or a camera that is out of range, the message naming it).

use pyo3::exceptions::{PyException, PyValueError};
use pyo3::prelude::*;

pyo3::create_exception!(
    linedraw,
    LinedrawError,
    PyException,
    "Base class of linedraw's exceptions."
);
pyo3::create_exception!(
    linedraw,
    LoadError,
    LinedrawError,
    "A mesh file could not be read or parsed; the message names the file and, for a parse \
     error, the line or element."
);
pyo3::create_exception!(
    linedraw,
    ParamError,
    PyValueError,
    "An option is unknown or out of range; the message names the option."
);
pyo3::create_exception!(
    linedraw,
    ViewError,
    PyValueError,
    "A camera or view set is invalid (eye at the target, up parallel to the view, ...)."
);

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
