//! Loading and preparing the model a command names (a mesh file or `builtin:NAME`), with a
//! progress bar of the stages for big meshes.

use anyhow::Result;
use linedraw_core::prepare::PrepareStage;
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

/// Meshes above this many faces show the progress bar (on a terminal).
pub(crate) const PROGRESS_FACES: usize = 1_000_000;

/// Files at least this big show the bar from the start of loading: a binary PLY of a million
/// faces is about 20 MB.
const PROGRESS_FILE_BYTES: u64 = 16 << 20;

/// Loads a mesh file or a built-in shape ([`io::load_spec`], shared with the viewer).
pub(crate) fn load_mesh(spec: &str) -> Result<(String, Mesh)> {
    Ok(io::load_spec(spec)?)
}

/// The stage bar: one step for loading, then one per [`PrepareStage`]; drawn on standard
/// error only when it is a terminal.
struct StageBar(Option<indicatif::ProgressBar>);

impl StageBar {
    fn new(spec: &str) -> StageBar {
        let pb = indicatif::ProgressBar::new(1 + PrepareStage::ALL.len() as u64);
        pb.set_style(
            indicatif::ProgressStyle::with_template(
                "{spinner} [{elapsed_precise}] {bar:24} {pos}/{len} {prefix}: {msg}",
            )
            .expect("a valid template"),
        );
        // The file name, not the whole path: the bar stays on one line.
        let short = std::path::Path::new(spec)
            .file_name()
            .map_or_else(|| spec.into(), |n| n.to_string_lossy());
        pb.set_prefix(short.into_owned());
        pb.enable_steady_tick(Duration::from_millis(100));
        StageBar(Some(pb))
    }

    /// A bar if standard error is a terminal and `big`, else none (nothing is drawn).
    fn when(big: bool, spec: &str) -> StageBar {
        if big && std::io::IsTerminal::is_terminal(&std::io::stderr()) {
            StageBar::new(spec)
        } else {
            StageBar(None)
        }
    }

    fn stage(&self, pos: usize, name: &str) {
        if let Some(pb) = &self.0 {
            pb.set_position(pos as u64);
            pb.set_message(name.to_string());
        }
    }
}

impl Drop for StageBar {
    fn drop(&mut self) {
        if let Some(pb) = &self.0 {
            pb.finish_and_clear();
        }
    }
}

/// Loads and prepares; on a terminal, a mesh above [`PROGRESS_FACES`] faces (or a file above
/// 16 MiB) shows a bar of the stages (loading, then [`PrepareStage::ALL`]). The loader's notes
/// go to standard error.
pub(crate) fn load_model(spec: &str) -> Result<Model> {
    let t0 = Instant::now();
    let big_file = !spec.starts_with(io::BUILTIN_PREFIX)
        && std::fs::metadata(spec).is_ok_and(|m| m.len() >= PROGRESS_FILE_BYTES);
    let mut bar = StageBar::when(big_file, spec);
    bar.stage(0, "loading");
    let (name, mesh, report) = io::load_spec_with_report(spec)?;
    for note in &report.notes {
        eprintln!("note: {spec}: {note}");
    }
    let load_time = t0.elapsed();
    if bar.0.is_none() {
        bar = StageBar::when(mesh.face_count() > PROGRESS_FACES, spec);
    }
    let faces = mesh.face_count();
    let t1 = Instant::now();
    let surf = Surface::prepare_with_progress(mesh, |s| {
        bar.stage(
            1 + s.index(),
            &format!("preparing {faces} faces: {}", s.name()),
        );
    });
    let prepare_time = t1.elapsed();
    drop(bar);
    Ok(Model {
        name,
        surf,
        load_time,
        prepare_time,
        report,
    })
}
