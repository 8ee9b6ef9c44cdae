//! The batch work of `linedraw.batch`, on the `linedraw-batch` crate (the command line's own
//! planner, drawing loop and index writer): settings from keywords, the plan, one model's
//! views (a Ray or Dask task), a local run, and the index.
//!
//! Items and rows cross process boundaries as the crate's JSON text, settings as the
//! `(key, value)` pairs of [`linedraw_batch::Settings::set`].

use crate::errors::{LinedrawError, load_error_text, param_error};
use crate::options::{option_pairs, settings_from as settings_of};
use linedraw_batch::plan::{self, Item};
use linedraw_batch::{index, run};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

fn items_of(items: &[String]) -> PyResult<Vec<Item>> {
    items
        .iter()
        .map(|t| Item::from_json(t).map_err(|e| param_error(format!("bad batch item: {e}"))))
        .collect()
}

/// The keyword options of a batch as validated `(key, value)` text pairs, for the tasks.
#[pyfunction]
fn batch_settings(options: &Bound<'_, PyDict>) -> PyResult<Vec<(String, String)>> {
    let pairs = option_pairs(Some(options))?;
    settings_of(&pairs)?;
    Ok(pairs)
}

/// The plan of `inputs` (files, `builtin:NAME`, folders, globs, manifests) as item JSON
/// texts, in the command line's order.
#[pyfunction]
fn batch_plan(py: Python<'_>, inputs: Vec<String>) -> PyResult<Vec<String>> {
    let items = py
        .detach(|| plan::expand(&inputs))
        .map_err(|e| load_error_text(e.to_string()))?;
    Ok(items.iter().map(Item::to_json).collect())
}

/// The `k`-th of `n` deterministic shares of a plan (`--shard K/N`).
#[pyfunction]
fn batch_shard(items: Vec<String>, k: u32, n: u32) -> PyResult<Vec<String>> {
    if n == 0 || k >= n {
        return Err(param_error(format!(
            "shard must be (k, n) with 0 <= k < n, got ({k}, {n})"
        )));
    }
    let items = items_of(&items)?;
    Ok(plan::shard(&items, k, n)
        .iter()
        .map(Item::to_json)
        .collect())
}

/// One model's views drawn into `out` (a Ray or Dask task), with `threads` threads (0: every
/// core); its index rows as JSON texts. The GIL is released meanwhile.
#[pyfunction]
#[pyo3(signature = (item, pairs, out, threads = 0))]
fn batch_item(
    py: Python<'_>,
    item: String,
    pairs: Vec<(String, String)>,
    out: PathBuf,
    threads: usize,
) -> PyResult<Vec<String>> {
    let item = Item::from_json(&item).map_err(|e| param_error(format!("bad batch item: {e}")))?;
    let settings = settings_of(&pairs)?;
    let rows = py.detach(|| -> Result<_, String> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| format!("cannot start the worker threads: {e}"))?;
        Ok(pool.install(|| run::run_item(&item, &settings, &out)))
    });
    let rows = rows.map_err(LinedrawError::new_err)?;
    Ok(rows.iter().map(index::Row::to_json).collect())
}

/// The whole plan drawn in this process as `linedraw batch` draws it (every core), the
/// index written; the rows as JSON texts.
#[pyfunction]
#[pyo3(signature = (items, pairs, out, shard = None))]
fn batch_local(
    py: Python<'_>,
    items: Vec<String>,
    pairs: Vec<(String, String)>,
    out: PathBuf,
    shard: Option<(u32, u32)>,
) -> PyResult<Vec<String>> {
    let items = items_of(&items)?;
    let settings = settings_of(&pairs)?;
    let report = py
        .detach(|| run::run_batch(&items, &settings, &out, shard, &|_, _| {}))
        .map_err(|e| LinedrawError::new_err(e.to_string()))?;
    Ok(report.rows.iter().map(index::Row::to_json).collect())
}

/// Writes `out/index.jsonl` (or the shard's index) from rows in plan order, atomically, with
/// the command line's writer; returns its path.
#[pyfunction]
#[pyo3(signature = (out, rows, shard = None))]
fn batch_index(out: PathBuf, rows: Vec<String>, shard: Option<(u32, u32)>) -> PyResult<String> {
    let rows: Vec<index::Row> = rows
        .iter()
        .map(|t| index::Row::from_json(t).map_err(|e| param_error(format!("bad row: {e}"))))
        .collect::<PyResult<_>>()?;
    let p = index::write(&out, &rows, shard).map_err(|e| LinedrawError::new_err(e.to_string()))?;
    Ok(p.display().to_string())
}

/// Removes from the folder `dir` the atomic writer's temporaries whose process has died (what
/// a killed worker left half written; a live writer's are kept): the core's one rule,
/// `linedraw_core::output::remove_stale_temporaries`. Returns how many were removed.
#[pyfunction]
fn remove_stale_temporaries(dir: PathBuf) -> PyResult<usize> {
    linedraw_core::output::remove_stale_temporaries(&dir)
        .map_err(|e| LinedrawError::new_err(format!("{}: {e}", dir.display())))
}

/// Registers the batch functions.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(batch_settings, m)?)?;
    m.add_function(wrap_pyfunction!(batch_plan, m)?)?;
    m.add_function(wrap_pyfunction!(batch_shard, m)?)?;
    m.add_function(wrap_pyfunction!(batch_item, m)?)?;
    m.add_function(wrap_pyfunction!(batch_local, m)?)?;
    m.add_function(wrap_pyfunction!(batch_index, m)?)?;
    m.add_function(wrap_pyfunction!(remove_stale_temporaries, m)?)?;
    Ok(())
}
