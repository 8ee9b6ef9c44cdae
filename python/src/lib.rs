//! `linedraw._linedraw`: the Python extension module of linedraw (pyo3 and the numpy crate).
//!
//! The Python package `linedraw` (`python/linedraw/`) re-exports what is here: [`mesh::PyMesh`]
//! (`linedraw.Mesh`, from numpy arrays or a file), [`surface::PySurface`] (a prepared surface:
//! lines, render, curvature), the view sets of [`cameras`], the batch work units of
//! [`batch`], and the exceptions of [`errors`]. Every heavy call releases the GIL.

#![warn(missing_docs)]

mod arrays;
mod batch;
mod cameras;
mod errors;
mod mesh;
mod options;
mod surface;

use pyo3::prelude::*;

/// The extension module.
#[pymodule]
fn _linedraw(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("LinedrawError", py.get_type::<errors::LinedrawError>())?;
    m.add("LoadError", py.get_type::<errors::LoadError>())?;
    m.add("ParamError", py.get_type::<errors::ParamError>())?;
    m.add("ViewError", py.get_type::<errors::ViewError>())?;
    m.add_class::<mesh::PyMesh>()?;
    m.add_class::<surface::PySurface>()?;
    m.add_function(wrap_pyfunction!(mesh::load, m)?)?;
    m.add_function(wrap_pyfunction!(surface::line_type_names, m)?)?;
    cameras::register(m)?;
    batch::register(m)?;
    Ok(())
}
