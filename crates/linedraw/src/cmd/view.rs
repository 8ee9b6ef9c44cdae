//! `linedraw view`: the interactive viewer.

use crate::args::*;
use anyhow::Result;

/// Runs the viewer (on the main thread: see `main`).
pub(crate) fn view(a: ViewArgs) -> Result<()> {
    use linedraw_viewer::{Backend as B, ViewerOptions};
    linedraw_viewer::run(ViewerOptions {
        model: a.model,
        backend: match a.backend {
            Backend::Auto => B::Auto,
            Backend::Gpu => B::Gpu,
            Backend::Cpu => B::Cpu,
        },
        screenshot: a.screenshot,
        frames: a.frames,
        size: Some(a.size),
    })?;
    Ok(())
}
