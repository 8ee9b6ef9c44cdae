//! `linedraw render`: one drawing to SVG, PDF or PNG.

use crate::args::*;
use crate::backend::*;
use crate::model::*;
use crate::output::*;
use crate::settings::*;
use anyhow::{Result, bail};
use linedraw_core::export::{ExportError, Visibility, export_image};
use linedraw_core::{Surface, View, io, memory};
use std::path::{Path, PathBuf};

pub(crate) fn render(a: RenderArgs) -> Result<()> {
    let spec = a.model.as_deref().unwrap_or(io::DEFAULT_MODEL);
    // The format first (the default output, `MODEL.svg`, is SVG): exact visibility needs room
    // for its hierarchy, checked before the work starts.
    let format = match (a.format, &a.output) {
        (Some(f), _) => f,
        (None, None) => ImageFormat::Svg,
        (None, Some(output)) => match output
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .as_deref()
        {
            Some("png") => ImageFormat::Png,
            Some("svg") => ImageFormat::Svg,
            Some("pdf") => ImageFormat::Pdf,
            _ if output == Path::new("-") => ImageFormat::Svg,
            _ => bail!(
                "{}: cannot tell the output format from the extension (use .svg, .pdf or .png, or --format)",
                output.display()
            ),
        },
    };
    let v = &a.style.vector;
    let vs = vector_settings(v)?;
    let exact = format != ImageFormat::Png && vs.visibility == Visibility::Exact;
    if exact {
        check_visibility_memory(spec, None)?;
    }
    let m = load_model(spec)?;
    if exact {
        check_visibility_memory(spec, Some(&m.surf))?;
    }
    let cam = camera(&a.camera, &m.surf, a.size)?;
    let (fp, ep, light) = line_params(&a.lines)?;
    let view = View::from_camera(&cam, m.surf.bsphere().center, light);
    let mut gpu = gpu_extractor(a.backend.backend, &m.surf)?;
    let segs = extract_on(&mut gpu, &m.surf, &view, fp, &ep)?;
    let output = a
        .output
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("{}.svg", m.name)));
    let opts = draw_options(a.style.hidden, a.style.shading, a.style.width)?;
    let bytes = match (format, gpu.as_mut()) {
        // On the GPU: depth pre-pass, then the segments straight from GPU memory as instanced
        // quads by an indirect draw, read back once for the file. The global types
        // (intersections, silhouette) are not in GPU memory: with them, the CPU draws.
        (ImageFormat::Png, Some(g))
            if !v.qi && (ep.lines.bits() & linedraw_core::extract::global::GLOBAL.bits()) == 0 =>
        {
            let (w, h) = linedraw_core::raster::image_size(&cam);
            let mut r = linedraw_gpu::render::GpuRenderer::new(g.context(), w, h)?;
            let rgb = r.render(g, &cam, &view, fp, &ep, &opts)?;
            linedraw_core::raster::encode_png(&rgb, w, h)
        }
        _ => {
            let out = export_image(&m.surf, &segs, &cam, &opts, &vs, format.into()).map_err(
                |e| match e {
                    ExportError::QiNeedsExact => anyhow::anyhow!(
                        "--qi needs exact visibility (vector output with --visibility exact)"
                    ),
                    e => e.into(),
                },
            )?;
            if let Some(report) = out.plotter_report {
                eprintln!("{report}");
            }
            out.bytes
        }
    };
    write_output(Some(&output), &bytes)?;
    if output != Path::new("-") {
        eprintln!(
            "wrote {} ({} segments, {}x{})",
            output.display(),
            segs.len(),
            cam.width,
            cam.height
        );
    }
    Ok(())
}

/// Refuses exact visibility on `spec` where its hierarchy would not fit
/// ([`memory::check_visibility`]): before loading, from the counts of the file's header
/// (`prepared` None), and once the surface (`prepared`) is held.
fn check_visibility_memory(spec: &str, prepared: Option<&Surface>) -> Result<()> {
    let path = Path::new(spec);
    if let Some(s) = prepared {
        memory::check_visibility(path, s.vertex_count(), s.face_count(), true)?;
    } else if let Some((v, f)) = io::header_fits(path)? {
        // The loader's own check first (in `header_fits`), so that a mesh that cannot even be
        // prepared is told so.
        memory::check_visibility(path, v, f, false)?;
    }
    Ok(())
}
