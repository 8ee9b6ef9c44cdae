//! The GPU path against the CPU reference (`linedraw_core::extract::extract_view`): same
//! segments per type, same fields. Skips (passing) where no adapter exists.

use glam::Vec3;
use linedraw_core::extract::extract_view;
use linedraw_core::lines::{LineType, Segment};
use linedraw_core::{ExtractParams, FieldParams, Surface, ViewFields, Viewpoint, io, mesh::shapes};
use linedraw_core::{Light, View};
mod common;
use common::{context, exact_context};
use linedraw_gpu::{GpuContext, GpuExtractor, GpuSurface, sort_segments};
use std::time::Instant;

fn model(name: &str) -> Option<Surface> {
    let p = linedraw_models::model_path(name)?;
    Some(Surface::prepare(io::load(&p).expect("model loads")))
}

/// rtsc's default eye (bounding-sphere centre + 5r along z) and an oblique one.
fn eyes(s: &Surface) -> [Viewpoint; 2] {
    let (c, r) = (s.bsphere().center, s.bsphere().radius);
    [
        Viewpoint::Eye(c + Vec3::new(0.0, 0.0, 5.0 * r)),
        Viewpoint::Eye(c + 5.0 * r * Vec3::new(0.7, 0.45, -0.55).normalize()),
    ]
}

/// Parameter sets: defaults; θc = 30°; t_d > 0; both.
fn param_sets() -> [(FieldParams, ExtractParams); 4] {
    let td = FieldParams {
        sug_thresh: 0.01,
        td: TD,
        ..FieldParams::default()
    };
    let theta = ExtractParams {
        theta_c_deg: 30.0,
        ..Default::default()
    };
    [
        (FieldParams::default(), ExtractParams::default()),
        (FieldParams::default(), theta),
        (td, ExtractParams::default()),
        (td, theta),
    ]
}

/// The t_d of the tests: cuts suggestive contours partway on the test shapes.
const TD: f32 = 0.005;

/// Compares GPU and CPU segments for one view; returns (max end error / r, max alpha error).
fn compare(
    name: &str,
    ex: &mut GpuExtractor,
    surf: &Surface,
    vp: Viewpoint,
    fp: FieldParams,
    ep: &ExtractParams,
) -> (f32, f32) {
    let t = Instant::now();
    let mut cpu = extract_view(surf, &View::of(surf, vp), fp, ep);
    let cpu_time = t.elapsed();
    sort_segments(&mut cpu);
    let t = Instant::now();
    let gpu = ex
        .extract(&View::of(surf, vp), fp, ep)
        .expect("GPU extraction");
    let gpu_time = t.elapsed();
    let count = |v: &[Segment], k: LineType| v.iter().filter(|s| s.kind == k).count();
    let counts: Vec<(usize, usize)> = LineType::ALL
        .iter()
        .map(|&k| (count(&cpu, k), count(&gpu, k)))
        .collect();
    let trimmed = gpu
        .iter()
        .flat_map(|s| s.edge)
        .filter(|&e| e == linedraw_core::NO_EDGE)
        .count();
    let r = surf.bsphere().radius;
    let (mut dp, mut da) = (0f32, 0f32);
    if cpu.len() == gpu.len() {
        for (a, b) in cpu.iter().zip(&gpu) {
            assert_eq!((a.face, a.kind), (b.face, b.kind), "{name}: order differs");
            assert_eq!(a.edge, b.edge, "{name}: edges differ at face {}", a.face);
            for j in 0..2 {
                dp = dp.max((a.p[j] - b.p[j]).abs().max_element() / r);
                da = da.max((a.alpha[j] - b.alpha[j]).abs());
            }
        }
    }
    eprintln!(
        "{name}: counts (cpu, gpu) c {:?} sc {:?} bdy {:?}; max |dp|/r {dp:.2e}, max |dalpha| \
         {da:.2e}; {trimmed} trimmed ends; cpu {cpu_time:.2?}, gpu+readback {gpu_time:.2?}; passes {:?}",
        counts[0],
        counts[1],
        counts[2],
        ex.pass_timings().ok().flatten()
    );
    for (k, (c, g)) in LineType::ALL.iter().zip(&counts) {
        assert_eq!(c, g, "{name}: {} counts differ", k.short_name());
    }
    assert!(dp <= 1e-5, "{name}: end error {dp:e} × r");
    assert!(da <= 1e-4, "{name}: alpha error {da:e}");
    (dp, da)
}

/// The fields buffer against `ViewFields` for a sample of vertices.
fn compare_fields(
    name: &str,
    ex: &mut GpuExtractor,
    surf: &Surface,
    vp: Viewpoint,
    fp: FieldParams,
) {
    ex.run(&View::of(surf, vp), fp, &ExtractParams::default())
        .expect("run");
    let gpu = ex.read_fields().expect("read fields");
    let mut cpu = ViewFields::default();
    cpu.compute(surf, &View::of(surf, vp), fp);
    assert_eq!(gpu.len(), cpu.values.len());
    // Each component's scale: its largest magnitude, for values that are near zero.
    let mut scale = [0f32; 4];
    for v in &cpu.values {
        for k in 0..4 {
            if v[k].is_finite() {
                scale[k] = scale[k].max(v[k].abs());
            }
        }
    }
    let step = (gpu.len() / 2000).max(1);
    let mut worst = 0f32;
    let mut exact = 0usize;
    let mut n = 0usize;
    let mut nan = 0usize;
    for i in (0..gpu.len()).step_by(step) {
        n += 1;
        let bits = |v: [f32; 4]| v.map(f32::to_bits);
        exact += (bits(gpu[i]) == bits(cpu.values[i])) as usize;
        nan += cpu.values[i].iter().any(|x| x.is_nan()) as usize;
        for k in 0..4 {
            let (g, c) = (gpu[i][k], cpu.values[i][k]);
            if c.is_nan() {
                assert!(g.is_nan(), "{name}: vertex {i} field {k}: gpu {g}, cpu NaN");
                continue;
            }
            let rel = (g - c).abs() / c.abs().max(1e-3 * scale[k]).max(f32::MIN_POSITIVE);
            worst = worst.max(rel);
            assert!(
                rel <= 1e-5,
                "{name}: vertex {i} field {k}: gpu {g}, cpu {c}"
            );
        }
    }
    eprintln!(
        "{name}: fields of {n} vertices: {exact} bit-identical ({nan} with NaN on both), \
         worst relative {worst:.2e}"
    );
}

fn check_surface(name: &str, ctx: &GpuContext, surf: &Surface, views: &[Viewpoint]) {
    let t = Instant::now();
    let gs = GpuSurface::upload(ctx, surf).expect("upload");
    let mut ex = GpuExtractor::new(ctx, gs).expect("pipelines");
    eprintln!(
        "{name}: {} vertices, {} faces; upload+pipelines {:.2?}",
        surf.vertex_count(),
        surf.face_count(),
        t.elapsed()
    );
    for (i, &vp) in views.iter().enumerate() {
        for (j, (fp, ep)) in param_sets().iter().enumerate() {
            compare(
                &format!("{name} view {i} params {j}"),
                &mut ex,
                surf,
                vp,
                *fp,
                ep,
            );
        }
        compare_fields(
            &format!("{name} view {i}"),
            &mut ex,
            surf,
            vp,
            FieldParams::default(),
        );
    }
}

#[test]
fn icosphere_matches_cpu() {
    let Some(ctx) = context() else { return };
    let s = Surface::prepare(shapes::icosphere(1.0, 5));
    check_surface(
        "icosphere",
        &ctx,
        &s,
        &[Viewpoint::Eye(Vec3::new(0.0, 0.0, 4.0))],
    );
}

#[test]
fn torus_matches_cpu() {
    let Some(ctx) = context() else { return };
    let s = Surface::prepare(shapes::torus(2.0, 0.6, 200, 60));
    let gs = GpuSurface::upload(&ctx, &s).expect("upload");
    let mut ex = GpuExtractor::new(&ctx, gs).expect("pipelines");
    let vp = Viewpoint::Eye(Vec3::new(0.0, -7.0, 5.0));
    let fp = FieldParams {
        sug_thresh: 0.0,
        td: 0.0,
        ..FieldParams::default()
    };
    compare("torus", &mut ex, &s, vp, fp, &ExtractParams::default());
    let ep = ExtractParams {
        theta_c_deg: 30.0,
        ..Default::default()
    };
    compare(
        "torus θc",
        &mut ex,
        &s,
        vp,
        FieldParams {
            sug_thresh: 0.0,
            td: 0.0005,
            ..FieldParams::default()
        },
        &ep,
    );
    // An orthographic view too.
    let dir = Viewpoint::Direction(Vec3::new(0.0, -7.0, 5.0).normalize());
    compare(
        "torus ortho",
        &mut ex,
        &s,
        dir,
        fp,
        &ExtractParams::default(),
    );
    compare_fields("torus", &mut ex, &s, vp, fp);
}

#[test]
fn blob_matches_cpu() {
    let Some(ctx) = context() else { return };
    let s = Surface::prepare(shapes::builtin_blob());
    let views = eyes(&s);
    check_surface("blob", &ctx, &s, &views);
}

#[test]
fn bunny_matches_cpu() {
    let Some(ctx) = context() else { return };
    let Some(s) = model("stanford-bunny.ply") else {
        return;
    };
    let views = eyes(&s);
    check_surface("bunny", &ctx, &s, &views);
}

#[test]
fn igea_matches_cpu() {
    let Some(ctx) = context() else { return };
    let Some(s) = model("igea.ply") else { return };
    let views = eyes(&s);
    check_surface("igea", &ctx, &s, &views);
}

/// The 2D dispatch: at most 7 workgroups along x, so both passes index rows along y.
#[test]
fn dispatch_2d_matches_1d() {
    let Some(ctx) = context() else { return };
    let s = Surface::prepare(shapes::builtin_blob());
    let vp = eyes(&s)[0];
    let (fp, ep) = param_sets()[0];
    let mut one = GpuExtractor::new(&ctx, GpuSurface::upload(&ctx, &s).unwrap()).unwrap();
    let mut two =
        GpuExtractor::with_max_workgroups_x(&ctx, GpuSurface::upload(&ctx, &s).unwrap(), 7)
            .unwrap();
    let a = one.extract(&View::of(&s, vp), fp, &ep).unwrap();
    let b = two.extract(&View::of(&s, vp), fp, &ep).unwrap();
    assert!(!a.is_empty());
    assert_eq!(a, b);
    assert_eq!(one.read_fields().unwrap(), two.read_fields().unwrap());
    compare("blob 2D dispatch", &mut two, &s, vp, fp, &ep);
    assert_eq!(two.segment_count().unwrap() as usize, b.len());
}

/// Meshes past the storage-binding limit: a forced 192 KiB limit splits the bunny (and the
/// blob) into dozens of face ranges, each with its own vertex copies and segment buffer, and
/// segment buffers that start at 16 segments must grow; the segments are still the CPU's,
/// and the fields of every vertex a face uses are too.
#[test]
fn split_ranges_match_cpu() {
    use linedraw_gpu::UploadOptions;
    let Some(ctx) = exact_context() else { return };
    let mut shapes = vec![("blob", Surface::prepare(shapes::builtin_blob()))];
    if let Some(s) = model("stanford-bunny.ply") {
        shapes.push(("bunny", s));
    }
    let opts = UploadOptions {
        max_binding_bytes: Some(192 * 1024),
        initial_segments: Some(16),
    };
    for (name, s) in &shapes {
        let gs = GpuSurface::upload_with(&ctx, s, opts).expect("upload");
        let ranges = gs.range_count();
        // Every face's worst case (3 segments + boundary sides) fits a 192 KiB buffer.
        let worst: usize = s
            .topology()
            .boundary_sides
            .iter()
            .map(|b| 3 + b.count_ones() as usize)
            .sum();
        assert!(
            ranges >= worst * 48 / (192 * 1024),
            "{name}: {ranges} ranges for {worst} worst-case segments"
        );
        assert!(ranges >= 2, "{name}: not split");
        assert!(gs.binding_limit() == 192 * 1024);
        let mut ex = GpuExtractor::with_max_workgroups_x(&ctx, gs, 3).expect("pipelines");
        for (i, &vp) in eyes(s).iter().enumerate() {
            for (j, (fp, ep)) in param_sets().iter().enumerate() {
                compare(
                    &format!("{name} split into {ranges} view {i} params {j}"),
                    &mut ex,
                    s,
                    vp,
                    *fp,
                    ep,
                );
            }
        }
        assert!(ex.regrows > 0, "{name}: no segment buffer grew");
        eprintln!(
            "{name}: {ranges} ranges, {} regrows, capacity now {}",
            ex.regrows,
            ex.surface().segment_capacity()
        );
        // Fields: every vertex some face uses, against the CPU's, bit for bit.
        let vp = eyes(s)[1];
        ex.run(
            &View::of(s, vp),
            FieldParams::default(),
            &ExtractParams::default(),
        )
        .unwrap();
        let gpu = ex.read_fields().unwrap();
        let mut cpu = ViewFields::default();
        cpu.compute(s, &View::of(s, vp), FieldParams::default());
        let mut used = vec![false; s.vertex_count()];
        for t in s.faces() {
            for &v in t {
                used[v as usize] = true;
            }
        }
        let bits = |v: [f32; 4]| v.map(f32::to_bits);
        for v in 0..s.vertex_count() {
            if used[v] {
                assert_eq!(bits(gpu[v]), bits(cpu.values[v]), "{name}: vertex {v}");
            } else {
                assert!(gpu[v][0].is_nan(), "{name}: unused vertex {v} has fields");
            }
        }
    }
}

/// The append counter is checked: a view whose segments overflow a range's buffer is never
/// returned partial. `read_segments` after a run that overflowed reports the overflow (the
/// buffer has grown meanwhile), and the next run holds every segment.
#[test]
fn overflow_is_reported_then_grown() {
    use linedraw_gpu::{GpuError, UploadOptions};
    let Some(ctx) = context() else { return };
    let s = Surface::prepare(shapes::builtin_blob());
    let opts = UploadOptions {
        max_binding_bytes: None,
        initial_segments: Some(8),
    };
    let mut ex = GpuExtractor::new(&ctx, GpuSurface::upload_with(&ctx, &s, opts).unwrap()).unwrap();
    assert_eq!(ex.surface().segment_capacity(), 8);
    let vp = eyes(&s)[0];
    let (fp, ep) = param_sets()[0];
    let cpu = extract_view(&s, &View::of(&s, vp), fp, &ep).len();
    assert!(cpu > 8);
    ex.run(&View::of(&s, vp), fp, &ep).unwrap();
    match ex.read_segments() {
        Err(GpuError::SegmentOverflow { count, capacity }) => {
            assert_eq!(count as usize, cpu);
            assert_eq!(capacity, 8);
        }
        other => panic!("expected an overflow, got {:?}", other.map(|v| v.len())),
    }
    assert!(ex.surface().segment_capacity() as usize >= cpu);
    ex.run(&View::of(&s, vp), fp, &ep).unwrap();
    assert_eq!(ex.read_segments().unwrap().len(), cpu);
    assert_eq!(ex.extract(&View::of(&s, vp), fp, &ep).unwrap().len(), cpu);
}

/// A destroyed device: extraction, read-back, upload and rendering return
/// `GpuError::DeviceLost` (the test would hang, not fail, if a wait did not notice).
#[test]
fn destroyed_device_is_an_error_not_a_hang() {
    use linedraw_gpu::GpuError;
    use linedraw_gpu::render::GpuRenderer;
    let Some(ctx) = context() else { return };
    let s = Surface::prepare(shapes::icosphere(1.0, 3));
    let mut ex = GpuExtractor::new(&ctx, GpuSurface::upload(&ctx, &s).unwrap()).unwrap();
    let vp = Viewpoint::Eye(Vec3::new(0.0, 0.0, 4.0));
    let (fp, ep) = param_sets()[0];
    assert!(!ex.extract(&View::of(&s, vp), fp, &ep).unwrap().is_empty());
    let mut r = GpuRenderer::new(&ctx, 64, 48).unwrap();
    // Work in flight when the device goes.
    ex.run(&View::of(&s, vp), fp, &ep).unwrap();
    ctx.destroy();
    assert!(ctx.is_lost());
    let lost = |what: &str, e: Result<(), GpuError>| match e {
        Err(GpuError::DeviceLost(m)) => eprintln!("{what}: device lost ({m})"),
        other => panic!("{what}: expected DeviceLost, got {other:?}"),
    };
    lost("read_segments", ex.read_segments().map(drop));
    lost("extract", ex.extract(&View::of(&s, vp), fp, &ep).map(drop));
    lost("segment_count", ex.segment_count().map(drop));
    lost("upload", GpuSurface::upload(&ctx, &s).map(drop));
    let cam = linedraw_core::Camera::rtsc_default(Vec3::ZERO, 1.0, 64, 48);
    lost(
        "render",
        r.render(
            &mut ex,
            &cam,
            &View::from_camera(&cam, s.bsphere().center, Light::HEADLIGHT),
            fp,
            &ep,
            &Default::default(),
        )
        .map(drop),
    );
}

/// The same when the device is destroyed behind the context's back (`wgpu::Device::destroy`):
/// the device-lost callback sets the flag that every wait checks.
#[test]
fn device_lost_callback_is_noticed() {
    use linedraw_gpu::GpuError;
    let Some(ctx) = context() else { return };
    let s = Surface::prepare(shapes::icosphere(1.0, 3));
    let mut ex = GpuExtractor::new(&ctx, GpuSurface::upload(&ctx, &s).unwrap()).unwrap();
    let vp = Viewpoint::Eye(Vec3::new(0.0, 0.0, 4.0));
    let (fp, ep) = param_sets()[0];
    ctx.device.destroy();
    match ex.extract(&View::of(&s, vp), fp, &ep) {
        Err(GpuError::DeviceLost(m)) => eprintln!("device lost ({m})"),
        other => panic!("expected DeviceLost, got {:?}", other.map(|v| v.len())),
    }
    assert!(ctx.is_lost());
}

/// Line types the shaders do not extract are an error, not a drawing missing them.
#[test]
fn unsupported_line_types_are_refused() {
    use linedraw_core::LineSet;
    use linedraw_gpu::{GPU_LINE_TYPES, GpuError};
    let Some(ctx) = context() else { return };
    let s = Surface::prepare(shapes::icosphere(1.0, 2));
    let mut ex = GpuExtractor::new(&ctx, GpuSurface::upload(&ctx, &s).unwrap()).unwrap();
    let vp = Viewpoint::Eye(Vec3::new(0.0, 0.0, 4.0));
    let other = LineType::ALL
        .into_iter()
        .find(|&k| !GPU_LINE_TYPES.contains(k))
        .expect("a type the GPU lacks");
    let ep = ExtractParams {
        lines: LineSet::DEFAULT.with(other),
        ..Default::default()
    };
    match ex.extract(&View::of(&s, vp), FieldParams::default(), &ep) {
        Err(GpuError::UnsupportedLines(name)) => assert_eq!(name, other.long_name()),
        r => panic!("expected UnsupportedLines, got {:?}", r.map(|v| v.len())),
    }
    // The supported ones still work on the same extractor.
    assert!(
        !ex.extract(
            &View::of(&s, vp),
            FieldParams::default(),
            &ExtractParams::default()
        )
        .unwrap()
        .is_empty()
    );
}

/// A binding limit that cannot hold even one face's worst case is refused up front.
#[test]
fn impossible_binding_limit_is_too_large() {
    use linedraw_gpu::{GpuError, UploadOptions};
    let Some(ctx) = context() else { return };
    let s = Surface::prepare(shapes::icosphere(1.0, 1));
    let opts = UploadOptions {
        max_binding_bytes: Some(200),
        initial_segments: None,
    };
    match GpuSurface::upload_with(&ctx, &s, opts) {
        Err(GpuError::TooLarge { limit, .. }) => assert_eq!(limit, 200),
        r => panic!("expected TooLarge, got {:?}", r.map(|g| g.range_count())),
    }
}
