//! The record of each drawing ([`Row`]) and the batch's index: `OUTDIR/index.jsonl` (or
//! `index.shard-K-of-N.jsonl`), one row a line in plan order ([`write()`]).
//!
//! A row is also written beside its drawing as `OUTDIR/MODEL/VIEW.json`, last and atomically,
//! so that its presence marks the drawing finished. Numbers are written in their shortest
//! exact form and read back exactly (serde_json with `float_roundtrip`).

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// How a drawing went.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    /// Drawn and written.
    Ok,
    /// Not drawn: [`Row::error`] says why.
    Error,
    /// Drawn by an earlier run with the same settings; its files were kept.
    Skipped,
}

/// The camera of a drawing: where it looks from, and its OpenGL-style matrices
/// ([`crate::views::view_matrix`], [`crate::views::projection_matrix`]) as rows.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CameraRow {
    /// Eye position, object space.
    pub eye: [f32; 3],
    /// Point looked at, object space.
    pub target: [f32; 3],
    /// Up direction as given (the image's up is its part orthogonal to the view axis).
    pub up: [f32; 3],
    /// Vertical field of view, degrees.
    pub fov_y_deg: f32,
    /// True for an orthographic projection.
    pub ortho: bool,
    /// Object-space height the image spans (orthographic cameras only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ortho_height: Option<f32>,
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// Near clip distance along the view axis, object units (holds the bounding sphere).
    pub near: f32,
    /// Far clip distance, object units.
    pub far: f32,
    /// Object space → eye space, 4 rows of 4.
    pub view_matrix: [[f32; 4]; 4],
    /// Eye space → clip space (OpenGL, depth in [-1, 1]), 4 rows of 4.
    pub projection_matrix: [[f32; 4]; 4],
}

/// Milliseconds spent on a drawing's stages.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Timings {
    /// Reading the model (shared by its views).
    pub load_ms: f64,
    /// Preparing the surface (shared by its views).
    pub prepare_ms: f64,
    /// Per-view fields and extraction.
    pub extract_ms: f64,
    /// Visibility and drawing of every format.
    pub draw_ms: f64,
    /// Writing the files.
    pub write_ms: f64,
}

/// One drawing: a model seen from one view.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// The model's input spec (path or `builtin:NAME`).
    pub model: String,
    /// The model's folder under OUTDIR.
    pub name: String,
    /// The view's index among the model's views (the file stem `v000`, ...).
    pub view: usize,
    /// How it went.
    pub status: Status,
    /// Why it failed, naming the model (and manifest line) and what is wrong.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// True when an earlier run's drawing was kept.
    #[serde(default)]
    pub resumed: bool,
    /// The settings' fingerprint ([`crate::options::Settings::fingerprint`]).
    pub settings: String,
    /// The input file's size and modification time (`BYTES:SECONDS.NANOS`) when drawn, so
    /// that a rerun redraws a model whose file changed; `None` for a built-in shape.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub input: Option<String>,
    /// The manifest line the model came from.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub source: Option<String>,
    /// The camera, when the view gave one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub camera: Option<CameraRow>,
    /// Azimuth of the view, degrees, for views given as directions.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub azimuth_deg: Option<f32>,
    /// Elevation of the view, degrees, for views given as directions.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub elevation_deg: Option<f32>,
    /// Eye distance from the bounding-sphere centre, bounding radii.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub distance_radii: Option<f32>,
    /// Segments extracted per line type (short names), for every type asked for.
    #[serde(default)]
    pub counts: BTreeMap<String, u64>,
    /// Segments extracted in all.
    #[serde(default)]
    pub segments: u64,
    /// The files written, relative to OUTDIR (`MODEL/v000.png`, ...), the row's own `.json`
    /// not included.
    #[serde(default)]
    pub files: Vec<String>,
    /// Time spent.
    #[serde(default)]
    pub timings: Timings,
    /// What the loader noted about the model (skipped elements, repairs).
    #[serde(default)]
    pub notes: Vec<String>,
}

impl Row {
    /// The row as one line of JSON (no newline).
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("a row serialises")
    }

    /// The row of [`Self::to_json`]'s text.
    pub fn from_json(text: &str) -> Result<Row, serde_json::Error> {
        serde_json::from_str(text)
    }

    /// True if the drawing failed.
    pub fn failed(&self) -> bool {
        self.status == Status::Error
    }
}

/// The index file's path: `out/index.jsonl`, or `out/index.shard-K-of-N.jsonl` for a shard.
pub fn path(out: &Path, shard: Option<(u32, u32)>) -> PathBuf {
    match shard {
        Some((k, n)) => out.join(format!("index.shard-{k}-of-{n}.jsonl")),
        None => out.join("index.jsonl"),
    }
}

/// The index's text: each row's JSON and a newline, in the order given.
pub fn text(rows: &[Row]) -> String {
    let mut s = String::new();
    for r in rows {
        s.push_str(&r.to_json());
        s.push('\n');
    }
    s
}

/// Writes the index of `rows` (in their order) to [`path()`]`(out, shard)`, atomically.
pub fn write(
    out: &Path,
    rows: &[Row],
    shard: Option<(u32, u32)>,
) -> Result<PathBuf, linedraw_core::WriteError> {
    let p = path(out, shard);
    linedraw_core::output::write_atomic(&p, text(rows).as_bytes())?;
    Ok(p)
}

/// Reads an index file back (one row a non-empty line).
pub fn read(path: &Path) -> Result<Vec<Row>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    text.lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(i, l)| {
            Row::from_json(l).map_err(|e| format!("{} line {}: {e}", path.display(), i + 1))
        })
        .collect()
}
