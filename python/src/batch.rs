//! Batch work units for `linedraw.batch` (filled in from the `linedraw-batch` crate).

use pyo3::prelude::*;

/// Registers the batch functions.
pub(crate) fn register(_m: &Bound<'_, PyModule>) -> PyResult<()> {
    Ok(())
}
