//! The backend of the per-view work: the GPU where asked for and available, else the CPU.

use crate::args::*;
use anyhow::{Context, Result};
use linedraw_core::extract::{ExtractParams, extract_view};
use linedraw_core::view::FieldParams;
use linedraw_core::{Surface, View};

/// The per-view work on the GPU, where the backend asks for it and an adapter exists.
pub(crate) fn gpu_extractor(
    b: Backend,
    surf: &Surface,
) -> Result<Option<linedraw_gpu::GpuExtractor>> {
    use linedraw_gpu::{GpuContext, GpuExtractor, GpuSurface};
    let start = || -> Result<GpuExtractor, linedraw_gpu::GpuError> {
        let ctx = GpuContext::new()?;
        let gs = GpuSurface::upload(&ctx, surf)?;
        GpuExtractor::new(&ctx, gs)
    };
    match b {
        Backend::Cpu => Ok(None),
        Backend::Gpu => Ok(Some(start().context("--backend gpu")?)),
        Backend::Auto => match start() {
            Ok(g) => Ok(Some(g)),
            Err(e) => {
                eprintln!("linedraw: no usable GPU ({e}); using the CPU");
                Ok(None)
            }
        },
    }
}

/// Fields and extraction for one view on the chosen backend, in the GPU path's order (face,
/// then line type), which the CPU output is sorted into too, so both backends print alike.
/// The global types (intersection lines, exterior silhouette) are computed on the CPU after
/// either backend's per-face extraction.
pub(crate) fn extract_on(
    gpu: &mut Option<linedraw_gpu::GpuExtractor>,
    surf: &Surface,
    view: &View,
    fp: FieldParams,
    ep: &ExtractParams,
) -> Result<Vec<linedraw_core::Segment>> {
    let mut segs = match gpu {
        Some(g) => {
            let mut segs = g.extract(view, fp, &ep.per_face())?;
            linedraw_core::extract::global::add_global_lines(
                surf,
                view.viewpoint,
                ep.lines,
                ep.crease_threshold(),
                &mut segs,
            );
            segs
        }
        None => extract_view(surf, view, fp, ep),
    };
    linedraw_gpu::sort_segments(&mut segs);
    Ok(segs)
}

/// The backend a run used, for reports.
pub(crate) fn backend_name(gpu: &Option<linedraw_gpu::GpuExtractor>) -> String {
    match gpu {
        Some(g) => format!("gpu ({})", g.context().adapter_info.name),
        None => "cpu".to_string(),
    }
}
