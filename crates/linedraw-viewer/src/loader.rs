//! Loading and preparing a model on a background thread, with its stage reported to the
//! window, so that the window stays responsive while a big mesh is prepared.

use linedraw_core::prepare::PrepareStage;
use linedraw_core::{LoadError, Surface, io};
use linedraw_gpu::{GpuContext, GpuError, GpuExtractor, GpuSurface};
use std::sync::Arc;
use std::sync::mpsc::{self, Receiver, TryRecvError};
use std::time::{Duration, Instant};

/// Why a model could not be opened.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    /// The file could not be read or parsed.
    #[error(transparent)]
    Load(#[from] LoadError),
    /// The loader thread stopped without an answer.
    #[error("the loader thread stopped: {0}")]
    Thread(String),
}

/// A prepared model, and its GPU pipeline when the GPU path is in use.
pub struct Model {
    /// What was opened (path or `builtin:NAME`).
    pub spec: String,
    /// Short name (file stem or shape name), for export file names.
    pub name: String,
    /// The prepared surface.
    pub surf: Arc<Surface>,
    /// The per-view GPU pipeline, uploaded once.
    pub gpu: Option<GpuExtractor>,
    /// Why the GPU path is not used for this model although it was asked for.
    pub gpu_error: Option<GpuError>,
    /// Reading the file.
    pub load_time: Duration,
    /// Preparation (normals, curvatures, ...), plus the GPU upload.
    pub prepare_time: Duration,
}

/// What the loader thread reports.
enum Msg {
    /// A new stage began.
    Stage(String),
    /// Finished.
    Done(Box<Result<Model, ModelError>>),
}

/// A model being loaded in the background.
pub struct Loading {
    /// What is being opened.
    pub spec: String,
    /// When it started.
    pub started: Instant,
    /// The current stage, for the progress display.
    pub stage: String,
    rx: Receiver<Msg>,
}

/// Loads the mesh of a path or `builtin:NAME` ([`io::load_spec`], shared with the command
/// line); returns its short name too.
pub fn load_mesh(spec: &str) -> Result<(String, linedraw_core::Mesh), ModelError> {
    Ok(io::load_spec(spec)?)
}

impl Loading {
    /// Starts loading `spec` on a new thread; `gpu`, when given, also uploads the surface and
    /// builds its pipeline there. `wake` is called after each message (to repaint the window).
    pub fn start(
        spec: String,
        gpu: Option<GpuContext>,
        wake: impl Fn() + Send + 'static,
    ) -> Loading {
        let (tx, rx) = mpsc::channel();
        let s = spec.clone();
        let spawned = std::thread::Builder::new()
            .name("linedraw-load".into())
            .spawn(move || {
                let send = |m| {
                    let _ = tx.send(m);
                    wake();
                };
                send(Msg::Stage(format!("reading {s}")));
                let t0 = Instant::now();
                let result = load_mesh(&s).map(|(name, mesh)| {
                    let load_time = t0.elapsed();
                    let (nv, nf) = (mesh.positions.len(), mesh.faces.len());
                    let t1 = Instant::now();
                    // The command line's stages, with the same names.
                    let surf = Surface::prepare_with_progress(mesh, |stage| {
                        send(Msg::Stage(format!(
                            "preparing {nv} vertices, {nf} faces: {} ({}/{})",
                            stage.name(),
                            stage.index() + 1,
                            PrepareStage::ALL.len()
                        )))
                    });
                    let (gpu, gpu_error) = match gpu {
                        Some(ctx) => {
                            send(Msg::Stage("uploading to the GPU".into()));
                            match GpuSurface::upload(&ctx, &surf)
                                .and_then(|g| GpuExtractor::new(&ctx, g))
                            {
                                Ok(g) => (Some(g), None),
                                Err(e) => (None, Some(e)),
                            }
                        }
                        None => (None, None),
                    };
                    Model {
                        spec: s.clone(),
                        name,
                        surf: Arc::new(surf),
                        gpu,
                        gpu_error,
                        load_time,
                        prepare_time: t1.elapsed(),
                    }
                });
                send(Msg::Done(Box::new(result)));
            });
        let (tx2, rx2);
        let rx = match spawned {
            Ok(_) => rx,
            Err(e) => {
                (tx2, rx2) = mpsc::channel();
                let _ = tx2.send(Msg::Done(Box::new(Err(ModelError::Thread(e.to_string())))));
                rx2
            }
        };
        Loading {
            stage: format!("opening {spec}"),
            spec,
            started: Instant::now(),
            rx,
        }
    }

    /// Takes the thread's messages; returns the result once it is done.
    pub fn poll(&mut self) -> Option<Result<Model, ModelError>> {
        loop {
            match self.rx.try_recv() {
                Ok(Msg::Stage(s)) => self.stage = s,
                Ok(Msg::Done(r)) => return Some(*r),
                Err(TryRecvError::Empty) => return None,
                Err(TryRecvError::Disconnected) => {
                    return Some(Err(ModelError::Thread("no result".into())));
                }
            }
        }
    }

    /// Blocks until the model is loaded (for tests).
    pub fn wait(self) -> Result<Model, ModelError> {
        for m in self.rx.iter() {
            if let Msg::Done(r) = m {
                return *r;
            }
        }
        Err(ModelError::Thread("no result".into()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reports_each_preparation_stage() {
        let l = Loading::start("builtin:torus".into(), None, || {});
        let mut stages = Vec::new();
        let model = loop {
            match l.rx.recv().unwrap() {
                Msg::Stage(s) => stages.push(s),
                Msg::Done(r) => break r.unwrap(),
            }
        };
        assert_eq!(model.name, "torus");
        // Reading, then every preparation stage in order, numbered.
        assert!(stages[0].starts_with("reading builtin:torus"), "{stages:?}");
        assert_eq!(stages.len(), 1 + PrepareStage::ALL.len(), "{stages:?}");
        for (i, st) in PrepareStage::ALL.iter().enumerate() {
            let want = format!("{} ({}/{})", st.name(), i + 1, PrepareStage::ALL.len());
            assert!(
                stages[1 + i].ends_with(&want),
                "{} vs {want}",
                stages[1 + i]
            );
        }
    }

    #[test]
    fn loads_builtin_in_background_and_reports_errors() {
        let m = Loading::start("builtin:sphere".into(), None, || {})
            .wait()
            .unwrap();
        assert_eq!(m.name, "sphere");
        assert_eq!(m.surf.face_count(), 81_920);
        assert!(m.gpu.is_none());
        let e = Loading::start("builtin:nope".into(), None, || {}).wait();
        assert!(matches!(
            e,
            Err(ModelError::Load(LoadError::UnknownBuiltin { .. }))
        ));
        let e = Loading::start("/no/such/file.ply".into(), None, || {}).wait();
        let msg = e.err().unwrap().to_string();
        assert!(msg.contains("/no/such/file.ply"), "{msg}");
    }
}
