//! The subcommands.

use crate::args::*;
use anyhow::{Context, Result, bail};
use glam::Vec3;
use linedraw_core::export::{ExportError, VectorSettings, Visibility, export_image};
use linedraw_core::extract::features::FeatureParams;
use linedraw_core::extract::{ExtractParams, Extractor, extract_view};
use linedraw_core::params::RTSC_EYE_DISTANCE_RADII;
use linedraw_core::raster::{DrawOptions, HiddenLines, Shading, SurfaceRef};
use linedraw_core::view::camera::{Camera, Projection, fit_fov_y_deg};
use linedraw_core::view::{FieldParams, ViewFields};
use linedraw_core::{Light, LineSet, LineType, Mesh, ParamError, Surface, View, io, mesh::shapes};
use serde_json::json;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Runs one subcommand.
pub fn run(cmd: Command) -> Result<()> {
    match cmd {
        Command::Render(a) => render(a),
        Command::Lines(a) => lines(a),
        Command::Curvature(a) => curvature(a),
        Command::Info(a) => info(a),
        Command::Bench(a) => bench(a),
        Command::Coherence(a) => coherence(a),
        Command::Subdivide(a) => subdivide(a),
        Command::View(a) => view(a),
    }
}

/// Runs the viewer (on the main thread: see `main`).
pub fn view(a: ViewArgs) -> Result<()> {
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

/// A loaded and prepared model.
struct Model {
    name: String,
    surf: Surface,
    load_time: Duration,
    prepare_time: Duration,
}

/// Loads a mesh file or a built-in shape.
fn load_mesh(spec: &str) -> Result<(String, Mesh)> {
    if let Some(name) = spec.strip_prefix("builtin:") {
        let Some(mesh) = shapes::builtin(name) else {
            bail!("unknown built-in shape '{name}' (expected blob, sphere or torus)");
        };
        return Ok((name.to_string(), mesh));
    }
    let path = Path::new(spec);
    let mesh = io::load(path)?;
    let stem = path
        .file_stem()
        .map_or_else(|| "model".into(), |s| s.to_string_lossy().into_owned());
    Ok((stem, mesh))
}

/// Loads and prepares, with a spinner on a terminal for large models.
fn load_model(spec: &str) -> Result<Model> {
    let t0 = Instant::now();
    let (name, mesh) = load_mesh(spec)?;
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
    })
}

/// The field and extraction parameters and the light of the command line, validated by the
/// core's rule ([`linedraw_core::params::validate`], which the viewer shares).
fn line_params(a: &LineArgs) -> Result<(FieldParams, ExtractParams, Light)> {
    let fp = FieldParams {
        sug_thresh: a.sug_thresh,
        td: a.td,
        lod: a.lod,
        feature_size: a.feature_size,
    };
    let ep = ExtractParams {
        lines: a.lines.iter().copied().collect(),
        fade: a.fade,
        theta_c_deg: a.theta_c,
        features: FeatureParams {
            rv_thresh: a.rv_thresh,
            ar_thresh: a.ar_thresh,
            ph_thresh: a.ph_thresh,
            sh_thresh: a.sh_thresh,
            niso: a.niso,
            ntopo: a.ntopo,
            topo_offset: a.topo_offset,
        },
        crease_angle_deg: a.crease_angle,
    };
    linedraw_core::params::validate(&fp, &ep, a.light).map_err(flag_error)?;
    let light = Light {
        dir: a.light,
        frame: match a.light_frame {
            LightFrame::Camera => linedraw_core::LightFrame::Camera,
            LightFrame::World => linedraw_core::LightFrame::World,
        },
    };
    Ok((fp, ep, light))
}

/// A parameter error with the parameter named as its flag (`sug_thresh` → `--sug-thresh`).
fn flag_error(e: ParamError) -> anyhow::Error {
    match e {
        ParamError::OutOfRange {
            name,
            expected,
            value,
        } => anyhow::anyhow!(
            "--{} must be {expected}, got {value}",
            name.replace('_', "-")
        ),
    }
}

/// The camera of the `lines` command: from `eye` at the bounding-sphere centre with +y up.
fn lines_camera(surf: &Surface, eye: Vec3) -> Camera {
    Camera {
        eye,
        target: surf.bsphere.center,
        up: Vec3::Y,
        projection: Projection::Perspective { fov_y_deg: 60.0 },
        width: 1,
        height: 1,
    }
}

/// The per-view work on the GPU, where the backend asks for it and an adapter exists.
fn gpu_extractor(b: Backend, surf: &Surface) -> Result<Option<linedraw_gpu::GpuExtractor>> {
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
fn extract_on(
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

/// rtsc's default eye: [`RTSC_EYE_DISTANCE_RADII`] bounding radii from the centre along +z.
fn default_eye(surf: &Surface) -> Vec3 {
    surf.bsphere.center + Vec3::new(0.0, 0.0, RTSC_EYE_DISTANCE_RADII * surf.bsphere.radius)
}

fn camera(a: &CameraArgs, surf: &Surface, (width, height): (u32, u32)) -> Result<Camera> {
    let eye = a.eye.unwrap_or_else(|| default_eye(surf));
    let target = a.target.unwrap_or(surf.bsphere.center);
    if eye.distance(target) <= 0.0 {
        bail!("--eye and --target are the same point");
    }
    if a.up.cross(target - eye).length_squared() == 0.0 {
        bail!("--up is parallel to the viewing direction");
    }
    let fov = a.fov.unwrap_or_else(|| fit_fov_y_deg(width, height));
    if !(fov > 0.0 && fov < 180.0) {
        bail!("--fov must be between 0 and 180 degrees, got {fov}");
    }
    let projection = if a.ortho {
        Projection::Orthographic {
            height: 2.0 * eye.distance(target) * (0.5 * fov.to_radians()).tan(),
        }
    } else {
        Projection::Perspective { fov_y_deg: fov }
    };
    Ok(Camera {
        eye,
        target,
        up: a.up,
        projection,
        width,
        height,
    })
}

/// Writes to a file atomically, or to stdout for `-` (or no path).
fn write_output(path: Option<&Path>, bytes: &[u8]) -> Result<()> {
    match path {
        Some(p) if p != Path::new("-") => Ok(linedraw_core::output::write_atomic(p, bytes)?),
        _ => {
            let mut out = std::io::stdout().lock();
            out.write_all(bytes)
                .and_then(|()| out.flush())
                .context("writing to stdout")
        }
    }
}

fn render(a: RenderArgs) -> Result<()> {
    let spec = a.model.as_deref().unwrap_or("builtin:blob");
    let m = load_model(spec)?;
    let cam = camera(&a.camera, &m.surf, a.size)?;
    let (fp, ep, light) = line_params(&a.lines)?;
    let view = View::from_camera(&cam, m.surf.bsphere.center, light);
    let mut gpu = gpu_extractor(a.backend.backend, &m.surf)?;
    let segs = extract_on(&mut gpu, &m.surf, &view, fp, &ep)?;
    let output = a
        .output
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("{}.svg", m.name)));
    let format = match a.format {
        Some(f) => f,
        None => match output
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
    let mut opts = DrawOptions {
        hidden: match a.hidden {
            Hidden::None => HiddenLines::None,
            Hidden::Dashed => HiddenLines::Dashed,
            Hidden::Show => HiddenLines::Show,
        },
        shading: match a.shading {
            ShadingArg::None => Shading::None,
            ShadingArg::Gray => Shading::Gray,
            ShadingArg::Toon => Shading::Toon,
            ShadingArg::Gooch => Shading::Gooch,
        },
        ..DrawOptions::default()
    };
    if let Some(w) = a.width {
        if !(w.is_finite() && w > 0.0 && w < 1000.0) {
            bail!("--width must be a positive number of pixels, got {w}");
        }
        let scale = w / opts.style.for_kind(LineType::Contour).width_px;
        for s in &mut opts.style.lines {
            s.width_px *= scale;
        }
    }
    let v = &a.vector;
    for (name, x) in [
        ("--merge-tol", v.merge_tol),
        ("--min-length", v.min_length),
        ("--simplify", v.simplify),
        ("--margin", v.margin),
    ] {
        if !(x.is_finite() && x >= 0.0) {
            bail!("{name} must be a non-negative number, got {x}");
        }
    }
    if let Some(mm) = v.width_mm
        && !(mm.is_finite() && mm > 0.0)
    {
        bail!("--width-mm must be a positive number, got {mm}");
    }
    let vs = vector_settings(v);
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

/// The vector settings of the command line (validated by the caller).
fn vector_settings(v: &VectorArgs) -> VectorSettings {
    VectorSettings {
        visibility: match v.visibility {
            VisibilityArg::Exact => Visibility::Exact,
            VisibilityArg::Depth => Visibility::Depth,
        },
        qi: v.qi,
        taper: v.taper,
        fill: v.fill,
        width_mm: v.width_mm,
        page_mm: v.page,
        margin_mm: v.margin,
        plotter: v.plotter,
        merge_tol_px: v.merge_tol,
        min_length_px: v.min_length,
        simplify_px: v.simplify,
    }
}

fn lines(a: LinesArgs) -> Result<()> {
    let m = load_model(&a.model)?;
    let eye = a.eye.unwrap_or_else(|| default_eye(&m.surf));
    let (fp, ep, light) = line_params(&a.lines)?;
    let view = View::from_camera(&lines_camera(&m.surf, eye), m.surf.bsphere.center, light);
    let mut gpu = gpu_extractor(a.backend.backend, &m.surf)?;
    let segs = extract_on(&mut gpu, &m.surf, &view, fp, &ep)?;
    let text = match a.format {
        TextFormat::Tsv => {
            let mut s = String::with_capacity(64 * segs.len() + 256);
            let _ = writeln!(s, "# linedraw lines {}", a.model);
            let _ = writeln!(s, "# eye {} {} {}", eye.x, eye.y, eye.z);
            let _ = writeln!(
                s,
                "# feature_size {}",
                fp.feature_size.unwrap_or(m.surf.feature_size)
            );
            let _ = writeln!(s, "# segments {}", segs.len());
            let _ = writeln!(s, "# type x0 y0 z0 x1 y1 z1 alpha0 alpha1");
            for g in &segs {
                let [p, q] = g.p;
                let _ = writeln!(
                    s,
                    "{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}",
                    g.kind.short_name(),
                    p.x,
                    p.y,
                    p.z,
                    q.x,
                    q.y,
                    q.z,
                    g.alpha[0],
                    g.alpha[1]
                );
            }
            s
        }
        TextFormat::Json => {
            let rows: Vec<_> = segs
                .iter()
                .map(|g| {
                    let edge = |e: u32| {
                        if e == linedraw_core::NO_EDGE {
                            serde_json::Value::Null
                        } else {
                            e.into()
                        }
                    };
                    json!({
                        "type": g.kind.short_name(),
                        "face": g.face,
                        "p0": g.p[0].to_array(),
                        "p1": g.p[1].to_array(),
                        "alpha": g.alpha,
                        "edges": [edge(g.edge[0]), edge(g.edge[1])],
                    })
                })
                .collect();
            let doc = json!({
                "model": a.model,
                "eye": eye.to_array(),
                "feature_size": fp.feature_size.unwrap_or(m.surf.feature_size),
                "segments": rows,
            });
            serde_json::to_string(&doc)? + "\n"
        }
    };
    write_output(a.output.as_deref(), text.as_bytes())
}

fn curvature(a: CurvatureArgs) -> Result<()> {
    let m = load_model(&a.model)?;
    let s = &m.surf;
    let c = &s.curvature;
    let mut out = String::with_capacity(200 * s.vertex_count() + 128);
    out.push_str(
        "index\tx\ty\tz\tnx\tny\tnz\tcurv1\tcurv2\tp1x\tp1y\tp1z\tp2x\tp2y\tp2z\td0\td1\td2\td3\n",
    );
    for i in 0..s.vertex_count() {
        let (p, n, d1, d2, d) = (
            s.positions[i],
            s.normals[i],
            c.pdir1[i],
            c.pdir2[i],
            s.dcurv[i],
        );
        let _ = writeln!(
            out,
            "{i}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}",
            p.x,
            p.y,
            p.z,
            n.x,
            n.y,
            n.z,
            c.curv1[i],
            c.curv2[i],
            d1.x,
            d1.y,
            d1.z,
            d2.x,
            d2.y,
            d2.z,
            d[0],
            d[1],
            d[2],
            d[3]
        );
    }
    write_output(a.output.as_deref(), out.as_bytes())
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

fn info(a: InfoArgs) -> Result<()> {
    let m = load_model(&a.model)?;
    let s = &m.surf;
    let t = &s.topology;
    let (lo, hi) = s.positions.iter().fold(
        (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
        |(lo, hi), &p| (lo.min(p), hi.max(p)),
    );
    // Face groups (materials) and the edges between them.
    let groups = s.groups.as_ref().map_or(0, |g| {
        g.iter().collect::<std::collections::BTreeSet<_>>().len()
    });
    let material_edges: u32 = s
        .edge_lines()
        .material_sides
        .iter()
        .map(|b| b.count_ones())
        .sum();
    let text = match a.format {
        InfoFormat::Json => {
            let doc = json!({
                "model": a.model,
                "vertices": s.vertex_count(),
                "faces": s.face_count(),
                "unreferenced_vertices": t.unreferenced_vertices,
                "edges": t.edges.len(),
                "boundary_edges": t.boundary_edges,
                "nonmanifold_edges": t.nonmanifold_edges,
                "components": t.components,
                "face_groups": groups,
                "material_edges": material_edges,
                "bounding_box": { "min": lo.to_array(), "max": hi.to_array() },
                "bounding_sphere": { "center": s.bsphere.center.to_array(), "radius": s.bsphere.radius },
                "feature_size": s.feature_size,
                "load_ms": ms(m.load_time),
                "prepare_ms": ms(m.prepare_time),
                "threads": rayon::current_num_threads(),
            });
            serde_json::to_string_pretty(&doc)? + "\n"
        }
        InfoFormat::Text => {
            let c = s.bsphere.center;
            format!(
                "model                 {}\nvertices              {}\nfaces                 {}\nunreferenced vertices {}\nedges                 {}\nboundary edges        {}\nnon-manifold edges    {}\ncomponents            {}\nface groups           {}\nmaterial edges        {}\nbounding box          ({}, {}, {}) to ({}, {}, {})\nbounding sphere       centre ({}, {}, {}) radius {}\nfeature size          {}\nload                  {:.2} ms\nprepare               {:.2} ms on {} threads\n",
                a.model,
                s.vertex_count(),
                s.face_count(),
                t.unreferenced_vertices,
                t.edges.len(),
                t.boundary_edges,
                t.nonmanifold_edges,
                t.components,
                groups,
                material_edges,
                lo.x,
                lo.y,
                lo.z,
                hi.x,
                hi.y,
                hi.z,
                c.x,
                c.y,
                c.z,
                s.bsphere.radius,
                s.feature_size,
                ms(m.load_time),
                ms(m.prepare_time),
                rayon::current_num_threads(),
            )
        }
    };
    write_output(None, text.as_bytes())
}

/// The backend a run used, for reports.
fn backend_name(gpu: &Option<linedraw_gpu::GpuExtractor>) -> String {
    match gpu {
        Some(g) => format!("gpu ({})", g.context().adapter_info.name),
        None => "cpu".to_string(),
    }
}

fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

fn bench(a: BenchArgs) -> Result<()> {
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
    let c = s.bsphere.center;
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
        let view = View::from_viewpoint(vp, c, RTSC_EYE_DISTANCE_RADII * s.bsphere.radius);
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
            ms(s.timings.topology),
            ms(s.timings.normals),
            ms(s.timings.curvature),
            ms(s.timings.dcurv),
            ms(s.timings.bsphere),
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
struct Table1Row {
    name: &'static str,
    file: &'static str,
    levels: u32,
    /// The paper's face count and frames per second (GeForce 8800 GTS, 1440x900).
    paper: Option<(u32, f64)>,
}

/// The rows: the paper's bunny, dragon and brain sizes, and ~1M faces between them.
const TABLE1: [Table1Row; 4] = [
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

/// `bench --table1`: every row of [`TABLE1`] rendered offscreen on the GPU.
fn table1(a: &BenchArgs) -> Result<()> {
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
    for row in &TABLE1 {
        let path = dir.join(row.file);
        let mesh = io::load(&path).with_context(|| format!("{}", path.display()))?;
        let mesh = linedraw_core::mesh::subdivide::loop_subdivide_n(&mesh, row.levels);
        let surf = Surface::prepare(mesh);
        let gs = GpuSurface::upload(&ctx, &surf)?;
        let ranges = gs.range_count();
        let mut ex = GpuExtractor::new(&ctx, gs)?;
        let mut r = GpuRenderer::new(&ctx, w, h)?;
        let mut cex = GpuExtractor::new(&compute_ctx, GpuSurface::upload(&compute_ctx, &surf)?)?;
        let c = surf.bsphere.center;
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
                "{:<10} {:>8} {:>8} {:>10} {:>10} {:>9} {:>9} {:>9} {:>8} {:>10}",
                "model",
                "faces",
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
                    "{:<10} {:>8} {:>8} {:>10} {:>10} {:>9} {:>9} {:>9} {:>8} {:>10}",
                    r["model"].as_str().unwrap_or(""),
                    r["faces"].as_u64().unwrap_or(0),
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
                "pass times: GPU timestamps, medians (fields and extraction: the same views on a second device that only computes); frame_ms: wall time of a whole frame, waited for (mean); paper: GeForce 8800 GTS, 1440x900"
            );
            let _ = writeln!(
                t,
                "dragon: the shared 100,000-face decimation (the paper's has 197,664 faces); igea x4, brain x64: Loop subdivision by 1 and 3 levels"
            );
            t
        }
    };
    write_output(None, text.as_bytes())
}

/// One configuration of the coherence comparison.
struct CoherenceConfig {
    name: &'static str,
    fade: f32,
    lod: bool,
}

fn coherence(a: CoherenceArgs) -> Result<()> {
    use crate::coherence::{FrameChange, LineSamples};
    use linedraw_core::raster::{DepthBuffer, split_visibility};
    if a.frames < 2 {
        bail!("--frames must be at least 2");
    }
    if !(a.tolerance.is_finite() && a.tolerance > 0.0) {
        bail!("--tolerance must be a positive number of pixels");
    }
    let m = load_model(&a.model)?;
    let s = &m.surf;
    let (c, r) = (s.bsphere.center, s.bsphere.radius);
    let (w, h) = a.size;
    let fov = fit_fov_y_deg(w, h);
    let sref = SurfaceRef {
        positions: &s.positions,
        normals: &s.normals,
        faces: &s.faces,
    };
    let configs = [
        CoherenceConfig {
            name: "plain",
            fade: 0.0,
            lod: false,
        },
        CoherenceConfig {
            name: "fade",
            fade: 0.03,
            lod: false,
        },
        CoherenceConfig {
            name: "fade+lod",
            fade: 0.03,
            lod: true,
        },
    ];
    let mut table: Vec<Vec<FrameChange>> = Vec::new();
    let mut depth = DepthBuffer::new(w, h);
    let mut pieces = Vec::new();
    for cfg in &configs {
        let mut prev: Option<LineSamples> = None;
        let mut rows = Vec::with_capacity(a.frames);
        for i in 0..a.frames {
            let phase = i as f32 / a.frames as f32 * std::f32::consts::TAU;
            let dist = r * (6.0 - 2.0 * phase.cos());
            let rot = glam::Quat::from_rotation_y((a.step * i as f32).to_radians());
            let eye = c + rot * Vec3::new(0.0, 0.0, dist);
            let cam = Camera {
                eye,
                target: c,
                up: Vec3::Y,
                projection: Projection::Perspective { fov_y_deg: fov },
                width: w,
                height: h,
            };
            let fp = FieldParams {
                lod: cfg.lod,
                ..FieldParams::default()
            };
            let ep = ExtractParams {
                fade: cfg.fade,
                ..ExtractParams::default()
            };
            let segs = extract_view(s, &View::from_camera(&cam, c, Light::HEADLIGHT), fp, &ep);
            let proj = cam.projector();
            depth.clear();
            depth.rasterize(&sref, &proj);
            split_visibility(&segs, &proj, &depth, &mut pieces);
            let cur = LineSamples::new(&pieces, &proj, 1.0);
            if let Some(p) = &prev {
                rows.push(cur.change_from(p, &proj, a.tolerance));
            }
            prev = Some(cur);
        }
        table.push(rows);
    }
    let summary = |rows: &[FrameChange]| {
        let n = rows.len().max(1) as f32;
        let app = rows.iter().map(|r| r.appeared).sum::<f32>() / n;
        let dis = rows.iter().map(|r| r.disappeared).sum::<f32>() / n;
        let tot = rows.iter().map(|r| r.total).sum::<f32>() / n;
        (app, dis, tot, 100.0 * (app + dis) / tot.max(1e-9))
    };
    let text = match a.format {
        InfoFormat::Json => {
            let doc = json!({
                "model": a.model,
                "frames": a.frames,
                "step_deg": a.step,
                "tolerance_px": a.tolerance,
                "configs": configs.iter().zip(&table).map(|(cfg, rows)| {
                    let (app, dis, tot, pct) = summary(rows);
                    json!({
                        "name": cfg.name,
                        "appeared_px_mean": app,
                        "disappeared_px_mean": dis,
                        "visible_px_mean": tot,
                        "changed_percent": pct,
                        "frames": if a.per_frame { rows.iter().map(|r| json!([r.appeared, r.disappeared, r.total])).collect::<Vec<_>>() } else { Vec::new() },
                    })
                }).collect::<Vec<_>>(),
            });
            serde_json::to_string_pretty(&doc)? + "\n"
        }
        InfoFormat::Text => {
            let mut t = String::new();
            let _ = writeln!(
                t,
                "# {} frames of {}x{}, orbit {}°/frame, distance 4r..8r, tolerance {} px; lengths in opacity-weighted pixels per frame",
                a.frames, w, h, a.step, a.tolerance
            );
            if a.per_frame {
                let _ = write!(t, "frame");
                for cfg in &configs {
                    let _ = write!(t, "\t{0}_appeared\t{0}_disappeared\t{0}_visible", cfg.name);
                }
                let _ = writeln!(t);
                for i in 0..a.frames - 1 {
                    let _ = write!(t, "{}", i + 1);
                    for rows in &table {
                        let r = rows[i];
                        let _ = write!(
                            t,
                            "\t{:.1}\t{:.1}\t{:.1}",
                            r.appeared, r.disappeared, r.total
                        );
                    }
                    let _ = writeln!(t);
                }
            }
            let _ = writeln!(
                t,
                "{:<10} {:>10} {:>12} {:>10} {:>9}",
                "config", "appeared", "disappeared", "visible", "changed"
            );
            for (cfg, rows) in configs.iter().zip(&table) {
                let (app, dis, tot, pct) = summary(rows);
                let _ = writeln!(
                    t,
                    "{:<10} {:>10.1} {:>12.1} {:>10.1} {:>8.2}%",
                    cfg.name, app, dis, tot, pct
                );
            }
            t
        }
    };
    write_output(None, text.as_bytes())
}

fn subdivide(a: SubdivideArgs) -> Result<()> {
    let (_, mesh) = load_mesh(&a.model)?;
    let faces = mesh.face_count() as u64 * 4u64.pow(a.levels);
    if faces > 200_000_000 {
        bail!(
            "{} levels would make {faces} faces; at most 200 million",
            a.levels
        );
    }
    let out = linedraw_core::mesh::subdivide::loop_subdivide_n(&mesh, a.levels);
    write_output(Some(&a.output), &io::write_ply(&out))?;
    if a.output != Path::new("-") {
        eprintln!(
            "wrote {} ({} vertices, {} faces)",
            a.output.display(),
            out.vertex_count(),
            out.face_count()
        );
    }
    Ok(())
}
