//! Loading and preparing the model a command names (a mesh file or `builtin:NAME`).

use anyhow::Result;
use linedraw_core::{Mesh, Surface, io};
use std::time::{Duration, Instant};

/// A loaded and prepared model.
pub(crate) struct Model {
    pub(crate) name: String,
    pub(crate) surf: Surface,
    pub(crate) load_time: Duration,
    pub(crate) prepare_time: Duration,
    /// What loading noticed ([`io::LoadReport`]: glTF counts, notes).
    pub(crate) report: io::LoadReport,
}

/// Loads a mesh file or a built-in shape ([`io::load_spec`], shared with the viewer).
pub(crate) fn load_mesh(spec: &str) -> Result<(String, Mesh)> {
    Ok(io::load_spec(spec)?)
}

/// Loads and prepares, with a spinner on a terminal for large models; the loader's notes go to
/// standard error.
pub(crate) fn load_model(spec: &str) -> Result<Model> {
    let t0 = Instant::now();
    let (name, mesh, report) = io::load_spec_with_report(spec)?;
    for note in &report.notes {
        eprintln!("note: {spec}: {note}");
    }
    let load_time = t0.elapsed();
    let spinner = (mesh.face_count() > 500_000
        && std::io::IsTerminal::is_terminal(&std::io::stderr()))
    .then(|| {
        let pb = indicatif::ProgressBar::new_spinner();
        pb.set_message(format!("preparing {} faces", mesh.face_count()));
        pb.enable_steady_tick(Duration::from_millis(100));
        pb
    });
    let t1 = Instant::now();
    let surf = Surface::prepare(mesh);
    let prepare_time = t1.elapsed();
    if let Some(pb) = spinner {
        pb.finish_and_clear();
    }
    Ok(Model {
        name,
        surf,
        load_time,
        prepare_time,
        report,
    })
}
