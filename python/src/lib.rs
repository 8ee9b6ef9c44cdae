//! `linedraw._linedraw`: the Python extension module of linedraw (pyo3 and the numpy crate).
//!
//! The Python package `linedraw` (`python/linedraw/`) re-exports what is here: `Mesh`
//! (`mesh.rs`: from numpy arrays or a file), `Surface` (`surface.rs`: a prepared surface's
//! lines, drawings and curvature), the view-set cameras (`cameras.rs`), the batch work units
//! (`batch.rs`, on the `linedraw-batch` crate), keyword options (`options.rs`, read by
//! `linedraw_batch::Settings::set`) and the exceptions (`errors.rs`). Every heavy call
//! releases the GIL.

#![warn(missing_docs)]

mod arrays;
mod batch;
mod cameras;
mod errors;
mod mesh;
mod options;
mod surface;

use pyo3::prelude::*;

/// Large blocks on transparent huge pages: fewer page faults and TLB misses in the
/// preparation of big meshes (see `linedraw_core::alloc`). The module leaves the host
/// process's `malloc` settings alone (no `alloc::tune_heap`: Python owns them).
#[global_allocator]
static ALLOC: linedraw_core::alloc::HugePages = linedraw_core::alloc::HugePages;

/// The extension module.
#[pymodule]
fn _linedraw(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<mesh::PyMesh>()?;
    m.add_class::<surface::PySurface>()?;
    m.add_function(wrap_pyfunction!(mesh::load, m)?)?;
    m.add_function(wrap_pyfunction!(surface::line_type_names, m)?)?;
    cameras::register(m)?;
    batch::register(m)?;
    Ok(())
}
