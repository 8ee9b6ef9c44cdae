//! `linedraw bench`: preparation and per-frame timings, and the paper's Table 1 on the GPU.

use crate::args::*;
use crate::backend::*;
use crate::model::*;
use crate::output::*;
use crate::settings::*;
use anyhow::{Context, Result, bail};
use glam::Vec3;
use linedraw_core::extract::{ExtractParams, Extractor};
use linedraw_core::raster::DrawOptions;
use linedraw_core::view::camera::{Camera, Projection, fit_fov_y_deg};
use linedraw_core::view::{FieldParams, ViewFields};
use linedraw_core::{Light, LineSet, LineType, Surface, View, io};
use serde_json::json;
use std::fmt::Write as _;
use std::time::Instant;

pub(crate) fn bench(a: BenchArgs) -> Result<()> {
    if a.frames == Some(0) {
        bail!("--frames must be at least 1");
    }
    if a.table1 {
        return table1(&a);
    }
    let frames = a.frames.unwrap_or(200);
    let model = a
        .model
        .as_deref()
        .context("bench needs a model (or --table1)")?;
    let m = load_model(model)?;
    let s = &m.surf;
    let c = s.bsphere().center;
    let eye0 = default_eye(s) - c;
    let fp = FieldParams::default();
    let ep = ExtractParams {
        lines: LineSet::DEFAULT.without(LineType::Boundary),
        ..ExtractParams::default()
    };
    let mut fields = ViewFields::default();
    let mut ex = Extractor::new();
    let mut gpu = gpu_extractor(a.backend.backend, s)?;
    let (mut tf, mut te, mut nseg) = (Vec::new(), Vec::new(), Vec::new());
    // One untimed frame first: it sizes the reusable buffers.
    for i in 0..=frames {
        let rot = glam::Quat::from_rotation_y((0.5 * i as f32).to_radians());
        let vp = linedraw_core::Viewpoint::Eye(c + rot * eye0);
        let view = View::of(s, vp);
        let (f, e, n) = match &mut gpu {
            // GPU: the passes' own times from timestamp queries where the device has them,
            // else the whole submission (both passes and the counter read) as "extraction".
            Some(g) => {
                let t0 = Instant::now();
                g.run(&view, fp, &ep)?;
                let n = g.segment_count()?;
                let wall = t0.elapsed();
                match g.pass_timings()? {
                    Some(t) => (ms(t.fields), ms(t.extract), n as usize),
                    None => (0.0, ms(wall), n as usize),
                }
            }
            None => {
                let t0 = Instant::now();
                fields.compute(s, &view, fp);
                let t1 = Instant::now();
                ex.extract(s, &fields, &ep);
                let t2 = Instant::now();
                (ms(t1 - t0), ms(t2 - t1), ex.len())
            }
        };
        if i > 0 {
            tf.push(f);
            te.push(e);
            nseg.push(n as f64);
        }
    }
    let (f, e) = (median(&mut tf), median(&mut te));
    let segs = median(&mut nseg);
    let text = match a.format {
        InfoFormat::Json => {
            let doc = json!({
                "model": model,
                "vertices": s.vertex_count(),
                "faces": s.face_count(),
                "threads": rayon::current_num_threads(),
                "backend": backend_name(&gpu),
                "frames": frames,
                "load_ms": ms(m.load_time),
                "prepare_ms": ms(m.prepare_time),
                "load_prepare_ms": ms(m.load_time + m.prepare_time),
                "fields_ms_median": f,
                "extract_ms_median": e,
                "frame_ms_median": f + e,
                "segments_median": segs,
            });
            serde_json::to_string_pretty(&doc)? + "\n"
        }
        InfoFormat::Text => format!(
            "model       {} ({} vertices, {} faces), {} threads, backend {}\nload        {:.2} ms\nprepare     {:.2} ms (topology {:.1}, normals {:.1}, curvature {:.1}, dcurv {:.1}, sphere {:.1})\nper frame   fields {:.3} ms + extraction {:.3} ms = {:.3} ms (median of {} views, {} segments)\n",
            model,
            s.vertex_count(),
            s.face_count(),
            rayon::current_num_threads(),
            backend_name(&gpu),
            ms(m.load_time),
            ms(m.prepare_time),
            ms(s.timings().topology),
            ms(s.timings().normals),
            ms(s.timings().curvature),
            ms(s.timings().dcurv),
            ms(s.timings().bsphere),
            f,
            e,
            f + e,
            frames,
            segs
        ),
    };
    write_output(None, text.as_bytes())
}

/// One row of the paper's Table 1: a shared mesh, Loop levels, the paper's figures.
pub(crate) struct Table1Row {
    name: &'static str,
    file: &'static str,
    levels: u32,
    /// The paper's face count and frames per second (GeForce 8800 GTS, 1440x900).
    paper: Option<(u32, f64)>,
}

/// The rows: the paper's bunny, dragon and brain sizes, and ~1M faces between them.
pub(crate) const TABLE1: [Table1Row; 4] = [
    Table1Row {
        name: "bunny",
        file: "stanford-bunny.ply",
        levels: 0,
        paper: Some((69_451, 113.0)),
    },
    Table1Row {
        name: "dragon",
        file: "stanford-dragon.ply",
        levels: 0,
        paper: Some((197_664, 86.9)),
    },
    Table1Row {
        name: "igea x4",
        file: "igea.ply",
        levels: 1,
        paper: None,
    },
    Table1Row {
        name: "brain x64",
        file: "brain.ply",
        levels: 3,
        paper: Some((2_353_128, 6.68)),
    },
];

/// `bench --table1 --large`'s row after [`TABLE1`]'s: the bunny after four Loop levels, the
/// scale of issue #13 (17,779,456 faces).
pub(crate) const TABLE1_LARGE: Table1Row = Table1Row {
    name: "bunny x256",
    file: "stanford-bunny.ply",
    levels: 4,
    paper: None,
};

/// `bench --table1`: every row of [`TABLE1`] (and [`TABLE1_LARGE`] with `--large`) rendered
/// offscreen on the GPU.
pub(crate) fn table1(a: &BenchArgs) -> Result<()> {
    use linedraw_gpu::render::GpuRenderer;
    use linedraw_gpu::{GpuContext, GpuExtractor, GpuSurface};
    if a.backend.backend == Backend::Cpu {
        bail!("--table1 measures the GPU path: use --backend gpu (or auto)");
    }
    let ctx = GpuContext::new().context("--table1 needs a GPU adapter")?;
    let compute_ctx = GpuContext::new()?;
    let software = ctx.adapter_info.device_type == linedraw_gpu::wgpu::DeviceType::Cpu;
    let frames = a.frames.unwrap_or(if software { 3 } else { 20 });
    let warmup = 2;
    let (w, h) = (a.size.0.max(1), a.size.1.max(1));
    let dir = linedraw_models::models_dir()
        .context("the shared models are not found (set LINEDRAW_MODELS to their directory)")?;
    let fp = FieldParams::default();
    let ep = ExtractParams::default();
    let opts = DrawOptions::default();
    let mut rows = Vec::new();
    // The paper's lines: occluding and suggestive contours.
    let ep = ExtractParams {
        lines: LineSet::DEFAULT.without(LineType::Boundary),
        ..ep
    };
    let large = a.large.then_some(&TABLE1_LARGE);
    for row in TABLE1.iter().chain(large) {
        let path = dir.join(row.file);
        let mesh = io::load(&path).with_context(|| format!("{}", path.display()))?;
        let mesh = linedraw_core::mesh::subdivide::loop_subdivide_n(&mesh, row.levels);
        let surf = Surface::prepare(mesh);
        let gs = GpuSurface::upload(&ctx, &surf)?;
        let ranges = gs.range_count();
        let mut ex = GpuExtractor::new(&ctx, gs)?;
        let mut r = GpuRenderer::new(&ctx, w, h)?;
        let mut cex = GpuExtractor::new(&compute_ctx, GpuSurface::upload(&compute_ctx, &surf)?)?;
        let c = surf.bsphere().center;
        let eye0 = default_eye(&surf) - c;
        let mut cam = Camera {
            eye: c + eye0,
            target: c,
            up: Vec3::Y,
            projection: Projection::Perspective {
                fov_y_deg: fit_fov_y_deg(w, h),
            },
            width: w,
            height: h,
        };
        let (mut tf, mut te, mut td, mut tl, mut tw, mut ns) =
            (vec![], vec![], vec![], vec![], vec![], vec![]);
        let regrows0 = ex.regrows;
        for i in 0..warmup + frames {
            let rot = glam::Quat::from_rotation_y((0.5 * i as f32).to_radians());
            cam.eye = c + rot * eye0;
            // One frame: fields, extraction, depth pass, line pass, then the counter
            // read-back, which waits for the frame (and grows a buffer it overflowed).
            let t0 = Instant::now();
            let view = View::from_camera(&cam, c, Light::HEADLIGHT);
            r.draw(&mut ex, &cam, &view, fp, &ep, &opts)?;
            ex.ensure_capacity()?;
            let wall = t0.elapsed();
            if i < warmup {
                continue;
            }
            tw.push(ms(wall));
            ns.push(ex.last_segment_count() as f64);
            if let Some(d) = r.pass_timings()? {
                td.push(ms(d.depth));
                tl.push(ms(d.lines));
            }
            // The compute passes' timestamps from the same view on a device that never
            // renders (untimed): once a device has drawn, lavapipe (llvmpipe) records later
            // timestamps with its deferred rasterisation, so compute passes read as ~0 ms.
            cex.run(&view, fp, &ep)?;
            cex.ensure_capacity()?;
            if let Some(e) = cex.pass_timings()? {
                tf.push(ms(e.fields));
                te.push(ms(e.extract));
            }
        }
        let mean_frame = tw.iter().sum::<f64>() / tw.len() as f64;
        let med = |v: &mut Vec<f64>| (!v.is_empty()).then(|| median(v));
        rows.push(json!({
            "model": row.name,
            "file": row.file,
            "loop_levels": row.levels,
            "faces": surf.face_count(),
            "face_ranges": ranges,
            "segments_median": median(&mut ns),
            "fields_ms": med(&mut tf),
            "extract_ms": med(&mut te),
            "depth_ms": med(&mut td),
            "lines_ms": med(&mut tl),
            "frame_ms": mean_frame,
            "fps": 1000.0 / mean_frame,
            "regrows_timed": ex.regrows - regrows0,
            "paper_faces": row.paper.map(|p| p.0),
            "paper_fps": row.paper.map(|p| p.1),
        }));
    }
    let adapter = format!(
        "{} ({:?}, {:?})",
        ctx.adapter_info.name, ctx.adapter_info.backend, ctx.adapter_info.device_type
    );
    let text = match a.format {
        InfoFormat::Json => {
            serde_json::to_string_pretty(&json!({
                "adapter": adapter,
                "width": w,
                "height": h,
                "frames": frames,
                "warmup_frames": warmup,
                "rows": rows,
            }))? + "\n"
        }
        InfoFormat::Text => {
            let mut t = String::new();
            let _ = writeln!(
                t,
                "Table 1 (Zhao et al. 2009) on {adapter}, {w}x{h}, {frames} frames a row after {warmup} warm-up, camera turning 0.5 deg a frame"
            );
            let _ = writeln!(
                t,
                "{:<10} {:>8} {:>6} {:>8} {:>10} {:>10} {:>9} {:>9} {:>9} {:>8} {:>10}",
                "model",
                "faces",
                "ranges",
                "segments",
                "fields_ms",
                "extract_ms",
                "depth_ms",
                "lines_ms",
                "frame_ms",
                "fps",
                "paper_fps"
            );
            let num = |v: &serde_json::Value, p: usize| {
                v.as_f64()
                    .map_or_else(|| "-".to_string(), |x| format!("{x:.p$}"))
            };
            for r in &rows {
                let _ = writeln!(
                    t,
                    "{:<10} {:>8} {:>6} {:>8} {:>10} {:>10} {:>9} {:>9} {:>9} {:>8} {:>10}",
                    r["model"].as_str().unwrap_or(""),
                    r["faces"].as_u64().unwrap_or(0),
                    r["face_ranges"].as_u64().unwrap_or(0),
                    num(&r["segments_median"], 0),
                    num(&r["fields_ms"], 3),
                    num(&r["extract_ms"], 3),
                    num(&r["depth_ms"], 3),
                    num(&r["lines_ms"], 3),
                    num(&r["frame_ms"], 2),
                    num(&r["fps"], 2),
                    num(&r["paper_fps"], 2),
                );
            }
            let _ = writeln!(
                t,
                "ranges: the face ranges the mesh is split into to fit the device's storage-binding limit; pass times: GPU timestamps, medians (fields and extraction: the same views on a second device that only computes); frame_ms: wall time of a whole frame, waited for (mean); paper: GeForce 8800 GTS, 1440x900"
            );
            let _ = writeln!(
                t,
                "dragon: the shared 100,000-face decimation (the paper's has 197,664 faces); {}",
                if a.large {
                    "igea x4, brain x64, bunny x256: Loop subdivision by 1, 3 and 4 levels"
                } else {
                    "igea x4, brain x64: Loop subdivision by 1 and 3 levels"
                },
            );
            t
        }
    };
    write_output(None, text.as_bytes())
}
